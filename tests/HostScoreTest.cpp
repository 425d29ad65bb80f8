// The host score (session/HostScore.h): quantised so that noise rarely reorders peers,
// an override that says what it is, and a cache per device + driver + build that a start
// reads instead of measuring again.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>

#include "GpuTestUtil.h"
#include "session/HostScore.h"
#include "session/TierCalibration.h"
#include "tier/Calibration.h"

using namespace lantern;

TEST_CASE("host score: 8 steps per doubling of the frame rate, 0 only for nothing") {
    // 1 + 4 steps (the tier calibration's scale, raster: rung 0).
    CHECK(session::quantiseScore(20.0) == 1 + 4 * 45);  // 50 fps
    CHECK(session::quantiseScore(10.0) == 1 + 4 * 53);  // twice the rate: 8 steps more
    CHECK(session::quantiseScore(2.8) == 1 + 4 * 67);   // an H100's game frame
    CHECK(session::quantiseScore(526.0) == 1 + 4 * 7);  // lavapipe on a busy 2-core machine
    // A step is 9 % of frame time: ±4 % noise around a step's middle stays on it.
    CHECK(session::quantiseScore(21.16) == 1 + 4 * 44);
    CHECK(session::quantiseScore(21.16 * 1.04) == 1 + 4 * 44);
    CHECK(session::quantiseScore(21.16 / 1.04) == 1 + 4 * 44);
    CHECK(session::quantiseScore(5000.0) == 1);  // rendered, however slowly: can host
    CHECK(session::quantiseScore(0.0) == 0);
    CHECK(session::quantiseScore(-1.0) == 0);
}

TEST_CASE("host score: an override says it is one and touches no device") {
    session::HostScoreDesc d;
    d.override_score = 300;
    const session::HostScore s = session::hostScore(d);
    CHECK(s.score == 300);
    CHECK(s.source == "override");
    CHECK(s.reason.find("--score-override 300") != std::string::npos);
}

TEST_CASE("host score: a cached score is read back instead of measured") {
    const auto dir = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "host-score";
    std::filesystem::remove_all(dir);
    session::HostScoreDesc d;
    d.content_dir = test::defaultScene().parent_path();
    d.device.quiet = true;
    d.cache_dir = dir;
    d.measure_if_missing = false;
    const session::HostScore missing = session::hostScore(d);
    REQUIRE_MESSAGE(!missing.key.empty(), missing.reason);
    CHECK(missing.score == 0);
    CHECK(missing.reason.find("not measured yet") != std::string::npos);
    CHECK(missing.cache_file.parent_path() == dir);
    CHECK(missing.cache_file.filename().string().find(missing.key) != std::string::npos);
    // What a measurement would have written (the schema and this key), read back.
    std::filesystem::create_directories(dir);
    std::ofstream(missing.cache_file)
        << "{\"schema\": \"lantern.host_score/2\", \"key\": \"" << missing.key
        << "\", \"score\": 57, \"frame_ms\": 12.5, \"tier\": \"raster\"}\n";
    const session::HostScore cached = session::hostScore(d);
    CHECK(cached.source == "cache");
    CHECK(cached.score == 57);
    CHECK(cached.frame_ms == doctest::Approx(12.5));
    // Another key's file (another build or driver) is not this machine's score.
    std::ofstream(missing.cache_file)
        << "{\"schema\": \"lantern.host_score/2\", \"key\": \"0000000000000000\", \"score\": 9}\n";
    CHECK(session::hostScore(d).score == 0);
}

TEST_CASE("host score: the cache lives in the user's cache directory") {
    const char* old = std::getenv("XDG_CACHE_HOME");
    const std::string saved = old ? old : "";
    setenv("XDG_CACHE_HOME", "/tmp/lantern-xdg-test", 1);
    CHECK(session::hostScoreCacheDir() == std::filesystem::path("/tmp/lantern-xdg-test/lantern"));
    unsetenv("XDG_CACHE_HOME");
    if (const char* home = std::getenv("HOME"))
        CHECK(session::hostScoreCacheDir() == std::filesystem::path(home) / ".cache" / "lantern");
    if (old) setenv("XDG_CACHE_HOME", saved.c_str(), 1);
}

TEST_CASE("host score: from this device's cached tier calibration where there is one") {
    const auto dir = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "host-score-cal";
    std::filesystem::remove_all(dir);
    vk::DeviceDesc probe;
    probe.quiet = true;  // no rays: the key names ray path none, as the score's device has
    auto device = vk::Device::create(probe);
    REQUIRE_MESSAGE(device.ok(), (device.ok() ? "" : device.error()));
    tier::Calibration c;
    c.key = session::calibrationKey((*device)->info());
    c.key.build += " rays=none";
    c.frames = 5;
    // raster: 10 ms for 1 view of 640x360 and 5 ms for 2 of 320x180 → 2 views of 640x360
    // predicted 20 ms.
    c.samples = {{tier::Tier::Raster, 1, 640, 360, 10.0}, {tier::Tier::Raster, 2, 320, 180, 5.0}};
    REQUIRE(tier::CalibrationCache(dir).store(c).ok());
    device->reset();
    session::HostScoreDesc d;
    d.content_dir = test::defaultScene().parent_path();
    d.device.quiet = true;
    d.cache_dir = dir;
    d.measure_if_missing = false;  // the cached calibration alone: nothing is measured
    const session::HostScore s = session::hostScore(d);
    CHECK_MESSAGE(s.source == "calibration-cache", s.reason);
    const auto expected = tier::scoreFromCalibration(
        session::tierCapabilities((*vk::Device::create(probe))->info()), c.costs());
    CHECK(s.score == expected.score);
    CHECK(s.score > 0);
    CHECK(s.tier == "raster");
    CHECK(s.reason.find("tier calibration: raster") == 0);
    CHECK(s.cache_file.parent_path() == dir);
    std::filesystem::remove_all(dir);
}
