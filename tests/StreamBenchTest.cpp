// `lantern bench --stream` end to end: real arena frames for the floor, a real host and
// thin peer process pair for the pipeline, and a JSON document that says both.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "GpuTestUtil.h"

using namespace lantern;
using nlohmann::json;

namespace {

json runStreamBench(const std::filesystem::path& dir) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const auto out = dir / "bench.json";
    // stdout to a file: with --json it must hold only the document (stderr, progress,
    // goes to run.output). Validation off: this is a timing run, and with the layers on
    // lavapipe's host draws a 1280x720 view so slowly that a 3 s peer may see none.
    // In a subshell, because runProgram appends its own 2>&1 to the whole command.
    const auto run = test::runProgram("(env -u LANTERN_VALIDATION " + test::lanternProgram() +
                                      " bench --stream --json --seconds 3 --out " +
                                      (dir / "run").string() + " 2>&1 >" + out.string() + ")");
    INFO(run.output);
    REQUIRE(run.exit_code == 0);
    std::ifstream in(out);
    return json::parse(in, nullptr, false);
}

}  // namespace

// Real processes with timing assertions: ctest runs these alone (tests/README.md).
TEST_SUITE_BEGIN("multiprocess");

TEST_CASE("lantern bench --stream --json measures floor, pipeline and their ratio") {
    const json doc =
        runStreamBench(std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "bench-stream");
    REQUIRE(doc.is_object());
    CHECK(doc["kind"] == "bench_stream");
    CHECK(doc["device"].is_string());
    CHECK(doc["notes"].is_string());
    CHECK(doc["goal_met"].is_boolean());

    // Floor: every quality at both sizes, PSNR rising with quality.
    std::map<std::pair<uint32_t, uint32_t>, std::map<int, double>> psnr;
    for (const json& row : doc["floor"]) {
        CHECK(row["floor_ms_p50"].get<double>() > 0.0);
        CHECK(row["floor_ms_p95"].get<double>() >= row["floor_ms_p50"].get<double>());
        CHECK(row["sliced_bytes_mean"].get<double>() > 0.0);
        CHECK(row["bytes_ratio"].get<double>() > 0.5);
        psnr[{row["width"].get<uint32_t>(), row["height"].get<uint32_t>()}]
            [row["quality"].get<int>()] = row["psnr_db_mean"].get<double>();
    }
    for (const auto& size : {std::pair<uint32_t, uint32_t>{640, 360}, {1280, 720}}) {
        const auto& by_quality = psnr[size];
        for (int q : {40, 50, 60, 75, 90}) CHECK(by_quality.count(q) == 1);
        double last = 0.0;
        for (const auto& [q, db] : by_quality) {  // std::map: ascending quality
            CHECK_MESSAGE(db > last, "q", q);
            last = db;
        }
    }

    // Pipeline: both sizes streamed and shown, each parallel (what ships) and serial (one
    // encoder worker and one decode thread a frame) side by side, overhead measured and
    // split into parts.
    REQUIRE(doc["pipeline"].size() == 4);
    for (const json& p : doc["pipeline"]) {
        INFO(p.dump());
        CHECK(p.value("frames_shown", 0) > 0);
        CHECK(p.value("frames_shown_at_size", 0) > 0);
        CHECK(p.value("overhead_ms_p50", 0.0) > 0.0);
        CHECK(p.value("overhead_ms_p95", 0.0) >= p.value("overhead_ms_p50", 0.0));
        CHECK(p["parts_ms"].contains("decode_ms"));
        CHECK(p["parts_ms"].contains("host_encode_ms"));
        CHECK(p.value("jpeg_bytes_per_frame_p50", 0.0) > 0.0);
        CHECK(!p["qualities_shown"].empty());
    }
    const char* const modes[] = {"parallel", "serial", "parallel", "serial"};
    for (size_t i = 0; i < 4; ++i) {
        CHECK(doc["pipeline"][i]["width"] == (i < 2 ? 640 : 1280));
        CHECK(doc["pipeline"][i]["mode"] == modes[i]);
    }

    // Ratio: one row per pipeline run, against a floor row of that size.
    REQUIRE(doc["ratio"].size() == 4);
    for (size_t i = 0; i < 4; ++i) {
        const json& r = doc["ratio"][i];
        INFO(r.dump());
        CHECK(r["mode"] == modes[i]);
        for (const char* key : {"ratio_p50", "ratio_p95", "bytes_ratio", "floor_ms_p50",
                                "overhead_ms_p50", "quality"})
            CHECK(r.contains(key));
        CHECK(r["ratio_p50"].get<double>() > 0.0);
        CHECK(r["goal_met"].is_boolean());
        CHECK(r["bytes_goal_met"].is_boolean());
    }
}

TEST_SUITE_END();
