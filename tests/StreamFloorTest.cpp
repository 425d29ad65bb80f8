#include <doctest/doctest.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "StreamTestUtil.h"
#include "stream/StreamFloor.h"

using namespace lantern::stream;
using lantern::test::photoLikeFrame;

TEST_CASE("StreamFloor: every field reported, PSNR rises with quality, slicing costs little") {
    std::vector<std::vector<uint8_t>> pixels;
    std::vector<RgbaFrameView> frames;
    for (uint32_t phase = 0; phase < 3; ++phase) pixels.push_back(photoLikeFrame(640, 360, phase));
    pixels.push_back(photoLikeFrame(1280, 720, 0, 12));  // strong grain: rows need tiles
    for (size_t i = 0; i < pixels.size(); ++i) {
        const uint32_t width = i < 3 ? 640 : 1280;
        const uint32_t height = i < 3 ? 360 : 720;
        frames.push_back({pixels[i].data(), width, height, size_t{width} * 4});
    }
    const std::vector<int> qualities{50, 75, 90};
    lantern::Result<nlohmann::json> measured = measureStreamFloor(frames, qualities);
    REQUIRE_MESSAGE(measured.ok(), (measured.ok() ? "" : measured.error()));
    const nlohmann::json& report = *measured;
    MESSAGE(report.dump(1));
    CHECK(report.at("kind") == "stream_floor");
    CHECK(report.at("slice_budget") == kDefaultSliceBudget);
    const nlohmann::json& results = report.at("results");
    REQUIRE(results.is_array());
    REQUIRE(results.size() == 6);  // 2 sizes x 3 qualities

    std::map<std::pair<int, int>, const nlohmann::json*> by_key;  // (width, quality)
    for (const nlohmann::json& row : results) {
        for (const char* field : {"width",
                                  "height",
                                  "quality",
                                  "frames",
                                  "encode_ms_p50",
                                  "encode_ms_p95",
                                  "whole_encode_ms_p50",
                                  "whole_encode_ms_p95",
                                  "decode_ms_p50",
                                  "decode_ms_p95",
                                  "floor_ms_p50",
                                  "floor_ms_p95",
                                  "sliced_bytes_mean",
                                  "whole_bytes_mean",
                                  "tables_bytes",
                                  "bytes_ratio",
                                  "tiles_mean",
                                  "tiles_max",
                                  "tiled_rows_mean",
                                  "over_budget_tiles",
                                  "psnr_db_mean",
                                  "psnr_db_min"}) {
            CHECK_MESSAGE(row.contains(field), field);
        }
        CHECK(row.at("encode_ms_p50").get<double>() > 0.0);
        CHECK(row.at("decode_ms_p50").get<double>() > 0.0);
        CHECK(row.at("encode_ms_p95") >= row.at("encode_ms_p50"));
        CHECK(row.at("floor_ms_p50").get<double>() >= row.at("encode_ms_p50").get<double>());
        CHECK(row.at("over_budget_tiles") == 0);
        CHECK(row.at("psnr_db_min").get<double>() <= row.at("psnr_db_mean").get<double>());
        by_key[{row.at("width").get<int>(), row.at("quality").get<int>()}] = &row;
    }
    REQUIRE(by_key.size() == 6);
    CHECK(by_key[{640, 50}]->at("frames") == 3);
    CHECK(by_key[{1280, 50}]->at("frames") == 1);
    for (int width : {640, 1280}) {
        const double q50 = by_key[{width, 50}]->at("psnr_db_mean").get<double>();
        const double q75 = by_key[{width, 75}]->at("psnr_db_mean").get<double>();
        const double q90 = by_key[{width, 90}]->at("psnr_db_mean").get<double>();
        CHECK(q50 < q75);
        CHECK(q75 < q90);
        CHECK(q50 >= 28.0);
    }
    CHECK(by_key[{640, 75}]->at("bytes_ratio").get<double>() <= 1.15);
    CHECK(by_key[{1280, 90}]->at("tiled_rows_mean").get<double>() > 0.0);
    CHECK(by_key[{1280, 90}]->at("tiles_mean").get<double>() >
          by_key[{1280, 50}]->at("tiles_mean").get<double>());
}

TEST_CASE("StreamFloor: no frames, no qualities or a bad quality is an error") {
    const std::vector<uint8_t> pixels = photoLikeFrame(64, 32, 0);
    const std::vector<RgbaFrameView> frames{{pixels.data(), 64, 32, 64 * 4}};
    const std::vector<int> good{75};
    const std::vector<int> bad{75, 95};
    CHECK_FALSE(measureStreamFloor({}, good).ok());
    CHECK_FALSE(measureStreamFloor(frames, {}).ok());
    CHECK_FALSE(measureStreamFloor(frames, bad).ok());
    const std::vector<RgbaFrameView> broken{{pixels.data(), 64, 32, 16}};  // pitch < width*4
    CHECK_FALSE(measureStreamFloor(broken, good).ok());
    CHECK(measureStreamFloor(frames, good).ok());
}
