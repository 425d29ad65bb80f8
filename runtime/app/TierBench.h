// `lantern bench --tiers [--json] [--sizes WxH,...]`: the tier ladder on this machine — per tier
// this device and build can draw, the host frame time and GPU time per pass for 1 and 4
// views at each size (640x360 and 1280x720 unless told; 1920x1080 on a GPU), measured like `bench
// --render` (runRenderCase); tiers that are not possible are listed with the reason. Then
// the reference of the direct light at 160x90 (session/ReferenceRender, from the cache: "ms" a
// warm draw's wall time, "load_ms" the first one's, "cached" whether that was a cache hit) and each
// drawn tier's "relmse" against it (image/HdrImage.h's relMSE of one frame's HDR target, exposed,
// epsilon in the output). Main thread; one session::RenderSession per size.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/RenderOptions.h"
#include "session/RenderSession.h"

namespace lantern::app {

struct RenderCase {
    uint32_t views;
    Size size;
};

// Median host and GPU frame (and per-pass) times of `frames` frames after `warmup`.
nlohmann::json runRenderCase(session::RenderSession& session, const RenderCase& c, uint32_t frames,
                             uint32_t warmup);

int benchTiers(const session::RenderSessionDesc& session, uint32_t frames,
               const std::vector<Size>& sizes, bool as_json);

}  // namespace lantern::app
