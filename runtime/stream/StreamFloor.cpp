#include "stream/StreamFloor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "stream/JpegSliceDecoder.h"
#include "stream/JpegSlicer.h"

namespace lantern::stream {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Nearest-rank percentile (p in 0..1) of a non-empty sample.
double percentile(std::vector<double> values, double p) {
    std::sort(values.begin(), values.end());
    const auto rank = size_t(std::ceil(p * double(values.size())));
    return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

// RGB only: the decoder writes alpha as 255 whatever the source held.
double psnrDb(const RgbaFrameView& source, const std::vector<uint8_t>& decoded) {
    double sum = 0.0;
    const size_t pitch = size_t{source.width} * 4;
    for (uint32_t y = 0; y < source.height; ++y) {
        const uint8_t* a = source.pixels + y * source.row_pitch;
        const uint8_t* b = decoded.data() + y * pitch;
        for (size_t i = 0; i < pitch; ++i) {
            if (i % 4 == 3) continue;
            const double d = double(a[i]) - double(b[i]);
            sum += d * d;
        }
    }
    const double mse = sum / (double(source.width) * source.height * 3.0);
    return mse == 0.0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

struct Sample {
    double encode_ms = 0.0;
    double whole_ms = 0.0;
    double decode_ms = 0.0;
    size_t sliced_bytes = 0;
    size_t whole_bytes = 0;
    uint32_t tiles = 0;
    uint32_t tiled_rows = 0;
    uint32_t over_budget = 0;
    double psnr_db = 0.0;
};

std::string where(const RgbaFrameView& frame, int quality) {
    return std::to_string(frame.width) + "x" + std::to_string(frame.height) + " q" +
           std::to_string(quality);
}

Result<Sample> measureOne(JpegSlicer& slicer, JpegSliceDecoder& decoder, const RgbaFrameView& frame,
                          const SliceConfig& config, std::vector<uint8_t>& decoded) {
    Sample sample;
    Clock::time_point start = Clock::now();
    Result<SlicedFrame> sliced = slicer.encode(frame, config);
    sample.encode_ms = msSince(start);
    if (!sliced)
        return makeError("stream floor " + where(frame, config.quality) + ": " + sliced.error());
    decoded.assign(size_t{frame.width} * frame.height * 4, 0);
    const RgbaFrameBuffer target{decoded.data(), frame.width, frame.height,
                                 size_t{frame.width} * 4};
    start = Clock::now();
    for (const JpegSlice& slice : sliced->slices) {
        Result<void> done = decoder.decodeSlice(
            config.quality, {slice.x, slice.y, slice.width, slice.height}, slice.bytes, target);
        if (!done)
            return makeError("stream floor " + where(frame, config.quality) + ": " + done.error());
    }
    sample.decode_ms = msSince(start);
    sample.sliced_bytes = sliced->total_bytes;
    sample.tiles = uint32_t(sliced->slices.size());
    sample.tiled_rows = sliced->tiled_rows;
    sample.over_budget = sliced->over_budget_slices;
    start = Clock::now();
    Result<std::span<const uint8_t>> whole = slicer.encodeWhole(frame, config);
    sample.whole_ms = msSince(start);
    if (!whole)
        return makeError("stream floor " + where(frame, config.quality) + ": " + whole.error());
    sample.whole_bytes = whole->size();
    sample.psnr_db = psnrDb(frame, decoded);
    return sample;
}

nlohmann::json summarize(const RgbaFrameView& frame, int quality, size_t tables_bytes,
                         const std::vector<Sample>& samples) {
    std::vector<double> encode, whole, decode, floor;
    double sliced_bytes = 0.0, whole_bytes = 0.0, tiles = 0.0, tiled_rows = 0.0, psnr = 0.0;
    double psnr_min = 1e9;
    uint32_t tiles_max = 0, over = 0;
    for (const Sample& s : samples) {
        encode.push_back(s.encode_ms);
        whole.push_back(s.whole_ms);
        decode.push_back(s.decode_ms);
        floor.push_back(s.encode_ms + s.decode_ms);
        sliced_bytes += double(s.sliced_bytes);
        whole_bytes += double(s.whole_bytes);
        tiles += s.tiles;
        tiled_rows += s.tiled_rows;
        tiles_max = std::max(tiles_max, s.tiles);
        over += s.over_budget;
        psnr += s.psnr_db;
        psnr_min = std::min(psnr_min, s.psnr_db);
    }
    const double n = double(samples.size());
    return {{"width", frame.width},
            {"height", frame.height},
            {"quality", quality},
            {"frames", samples.size()},
            {"encode_ms_p50", percentile(encode, 0.5)},
            {"encode_ms_p95", percentile(encode, 0.95)},
            {"whole_encode_ms_p50", percentile(whole, 0.5)},
            {"whole_encode_ms_p95", percentile(whole, 0.95)},
            {"decode_ms_p50", percentile(decode, 0.5)},
            {"decode_ms_p95", percentile(decode, 0.95)},
            {"floor_ms_p50", percentile(floor, 0.5)},
            {"floor_ms_p95", percentile(floor, 0.95)},
            {"sliced_bytes_mean", sliced_bytes / n},
            {"whole_bytes_mean", whole_bytes / n},
            {"tables_bytes", tables_bytes},
            {"bytes_ratio", sliced_bytes / whole_bytes},
            {"tiles_mean", tiles / n},
            {"tiles_max", tiles_max},
            {"tiled_rows_mean", tiled_rows / n},
            {"over_budget_tiles", over},
            {"psnr_db_mean", psnr / n},
            {"psnr_db_min", psnr_min}};
}

}  // namespace

Result<nlohmann::json> measureStreamFloor(std::span<const RgbaFrameView> frames,
                                          std::span<const int> qualities) {
    if (frames.empty() || qualities.empty())
        return makeError("stream floor: no frames or qualities");
    for (int quality : qualities) {
        if (quality < kMinQuality || quality > kMaxQuality)
            return makeError("stream floor: quality " + std::to_string(quality) + " out of range");
    }
    // Groups of one size, in order of first appearance.
    std::vector<std::vector<RgbaFrameView>> groups;
    for (const RgbaFrameView& frame : frames) {
        auto same = std::find_if(groups.begin(), groups.end(), [&](const auto& group) {
            return group[0].width == frame.width && group[0].height == frame.height;
        });
        if (same == groups.end())
            groups.push_back({frame});
        else
            same->push_back(frame);
    }
    JpegSlicer slicer;
    JpegSliceDecoder decoder;
    std::vector<uint8_t> decoded;
    nlohmann::json results = nlohmann::json::array();
    for (const std::vector<RgbaFrameView>& group : groups) {
        for (int quality : qualities) {
            SliceConfig config;
            config.quality = quality;
            const JpegTables* tables = slicer.tables(quality);
            if (tables == nullptr)
                return makeError("stream floor: no tables for q" + std::to_string(quality));
            if (Result<void> set = decoder.setTables(quality, tables->bytes); !set)
                return makeError(set.error());
            // Untimed warm-up: tables, buffers and the band prediction of this size.
            if (Result<Sample> warm = measureOne(slicer, decoder, group[0], config, decoded); !warm)
                return makeError(warm.error());
            std::vector<Sample> samples;
            for (const RgbaFrameView& frame : group) {
                Result<Sample> sample = measureOne(slicer, decoder, frame, config, decoded);
                if (!sample) return makeError(sample.error());
                samples.push_back(*sample);
            }
            results.push_back(summarize(group[0], quality, tables->bytes.size(), samples));
        }
    }
    return nlohmann::json{{"kind", "stream_floor"},
                          {"subsampling", "4:2:0"},
                          {"slice_budget", kDefaultSliceBudget},
                          {"results", std::move(results)}};
}

}  // namespace lantern::stream
