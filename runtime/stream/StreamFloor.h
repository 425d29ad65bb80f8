// StreamFloor: what slicing and decoding alone cost, before any network: per view size
// and quality, encode and decode time, bytes sliced versus one whole JPEG, slices per
// frame and the picture's PSNR. The data behind `lantern bench --stream` (DESIGN §5:
// "the bench reports bytes per frame sliced versus one whole JPEG").
// Contract: a pure function of its input frames; owns nothing beyond the call; runs on
// the calling thread with its own JpegSlicer and JpegSliceDecoder (times are one core's).
#pragma once

#include <span>

#include <nlohmann/json.hpp>

#include "core/Result.h"
#include "stream/JpegTypes.h"

namespace lantern::stream {

// For every frame and quality (4:2:0, default slice budget): slices it with
// JpegSlicer::encode, encodes it whole with encodeWhole, decodes every slice.
// Frames of one size form one group; the first frame of each group is encoded once
// untimed first, so table building and first-use allocation are not measured.
// Returns {"kind": "stream_floor", "slice_budget", "results": [ one object per
// (width, height, quality) with frames, encode_ms_p50/p95, whole_encode_ms_p50/p95,
// decode_ms_p50/p95, floor_ms_p50/p95 (encode + decode of the same frame),
// sliced_bytes_mean, whole_bytes_mean, tables_bytes, bytes_ratio (sliced / whole),
// tiles_mean, tiles_max, tiled_rows_mean, over_budget_tiles, psnr_db_mean, psnr_db_min
// ]}. Errors: no frames or qualities, a quality out of range, an encode or decode
// failure (named by size and quality).
Result<nlohmann::json> measureStreamFloor(std::span<const RgbaFrameView> frames,
                                          std::span<const int> qualities);

}  // namespace lantern::stream
