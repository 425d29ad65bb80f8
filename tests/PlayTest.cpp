// Local split-screen play on the real device: the game host's multi-view frame, its
// split-screen golden image, and the arena content it plays in.
#include <doctest/doctest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "GpuTestUtil.h"
#include "image/ImageCompare.h"
#include "session/GameHost.h"

using namespace lantern;

namespace {

session::GameHostDesc hostDesc(uint32_t players, uint32_t width, uint32_t height) {
    session::GameHostDesc desc;
    desc.local_players = players;
    desc.max_view_width = width;
    desc.max_view_height = height;
    desc.bots = true;
    desc.bot_seed = 1;
    desc.content_dir = test::defaultScene().parent_path();
    desc.device.validation = true;
    desc.device.quiet = true;
    return desc;
}

struct PlayResult {
    Image8 image;
    uint32_t validation_messages = 0;
    uint64_t hash = 0;
};

PlayResult playHeadless(uint32_t players, uint32_t width, uint32_t height, uint32_t frames) {
    auto host = session::GameHost::create(hostDesc(players, width, height));
    REQUIRE_MESSAGE(host.ok(), (host.ok() ? "" : host.error()));
    const auto rects = session::splitLayout(players, width, height);
    PlayResult result;
    auto keep = [&](const render::CompletedFrame& f) {
        result.image = session::composeViews(f, rects, width, height);
    };
    for (uint32_t i = 0; i < frames; ++i) (*host)->frame(1.0 / 60.0, rects, nullptr, keep);
    (*host)->session().renderer().flush(keep);
    result.validation_messages = (*host)->session().device().validationMessageCount();
    result.hash = (*host)->simulation().stateHash();
    return result;
}

}  // namespace

TEST_CASE("split layout: 1 full, 2 side by side, 3-4 quadrants") {
    auto one = session::splitLayout(1, 640, 360);
    REQUIRE(one.size() == 1);
    CHECK(one[0].width == 640);
    auto two = session::splitLayout(2, 640, 360);
    REQUIRE(two.size() == 2);
    CHECK(two[1].x == 320);
    CHECK(two[1].height == 360);
    auto three = session::splitLayout(3, 641, 361);
    REQUIRE(three.size() == 3);
    CHECK(three[2].y == 180);
    auto four = session::splitLayout(4, 641, 361);
    CHECK(four[3].x + int32_t(four[3].width) == 641);
    CHECK(four[3].y + int32_t(four[3].height) == 361);
}

TEST_CASE("golden: two local players in split-screen, headless, fixed seed") {
    const PlayResult played = playHeadless(2, 320, 180, 20);
    CHECK(played.validation_messages == 0);
    const auto golden = std::filesystem::path(LANTERN_SOURCE_DIR) / "tests/golden/SplitScreen2.png";
    const auto out = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output/golden";
    auto result = checkGolden(played.image, golden, out, {1.0, 0.003, 8});
    CHECK_MESSAGE(result.ok(), (result.ok() ? "" : result.error()));
    // The two halves are different players' cameras.
    Image8 left, right;
    left.width = right.width = 160;
    left.height = right.height = 180;
    for (uint32_t y = 0; y < 180; ++y) {
        const uint8_t* row = &played.image.rgba[size_t(y) * 320 * 4];
        left.rgba.insert(left.rgba.end(), row, row + 160 * 4);
        right.rgba.insert(right.rgba.end(), row + 160 * 4, row + 320 * 4);
    }
    CHECK(compareImages(left, right, 8).share_over > 0.2);
}

TEST_CASE("the same seed plays the same game and draws the same picture") {
    const PlayResult a = playHeadless(1, 96, 64, 12);
    const PlayResult b = playHeadless(1, 96, 64, 12);
    CHECK(a.hash == b.hash);
    CHECK(compareImages(a.image, b.image, 0).max_diff == 0);
}

TEST_CASE("lantern play --headless writes a split-screen screenshot of 4 players") {
    const auto shot = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "play4.png";
    std::filesystem::create_directories(shot.parent_path());
    std::filesystem::remove(shot);
    const auto run = test::runProgram(test::lanternProgram() +
                                      " play --local-players 4 --headless --bot --frames 6 "
                                      "--size 192x108 --validation --screenshot " +
                                      shot.string());
    CHECK_MESSAGE(run.exit_code == 0, run.output);
    CHECK(run.output.find("P4") != std::string::npos);  // a HUD line per player
    auto image = readPng(shot);
    REQUIRE(image.ok());
    CHECK(image->width == 192);
    CHECK(image->height == 108);
}

TEST_CASE("lantern play refuses bad flags with a message") {
    auto many = test::runProgram(test::lanternProgram() + " play --local-players 5 --headless");
    CHECK(many.exit_code == 2);
    CHECK(many.output.find("--local-players 5") != std::string::npos);
}

TEST_CASE("lantern play without a display says to use --headless") {
    auto run =
        test::runProgram("SDL_VIDEODRIVER=dummy " + test::lanternProgram() + " play --frames 2");
    CHECK(run.exit_code == 1);
    CHECK(run.output.find("run with --headless") != std::string::npos);
}

TEST_CASE("lantern play --telemetry-dir writes a record per frame and per view that report reads") {
    const auto dir = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "play-telemetry";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const auto run = test::runProgram(test::lanternProgram() +
                                      " play --local-players 2 --headless --bot --frames 10 "
                                      "--size 96x64 --telemetry-dir " +
                                      dir.string());
    REQUIRE_MESSAGE(run.exit_code == 0, run.output);
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
    REQUIRE(files.size() == 1);
    CHECK(files[0].filename().string().rfind("telemetry-", 0) == 0);
    std::ifstream in(files[0]);
    std::string line;
    int frames = 0, views = 0;
    while (std::getline(in, line)) {
        const auto record = nlohmann::json::parse(line);
        CHECK(record.contains("t_us"));
        CHECK(record["role"] == "local");
        if (record["kind"] == "host_frame") ++frames;
        if (record["kind"] == "host_view_frame") {
            ++views;
            CHECK(record["gpu_forward_ms"].get<double>() > 0.0);
        }
    }
    CHECK(frames == 10);
    CHECK(views == 20);  // every frame completes, the last two at the end of the run
    const auto report = test::runProgram(test::lanternProgram() + " report " + files[0].string());
    CHECK_MESSAGE(report.exit_code == 0, report.output);
    CHECK(report.output.find("gpu_forward_ms") != std::string::npos);
}
