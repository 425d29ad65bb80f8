// FrameTimings: GPU time per pass of one frame, from timestamp queries or, with
// PassTiming::Fences, from fence waits around each pass. Plain data.
#pragma once

#include <cstdint>
#include <vector>

namespace lantern::render {

struct FrameTimings {
    bool valid = false;   // false when the device has no timestamps (and not fenced)
    bool fenced = false;  // PassTiming::Fences: each pass submitted alone and waited for
    double shadow_ms = 0.0;
    double tlas_ms = 0.0;              // rt-shadows: the TLAS build of the frame (0 at raster)
    double clusters_ms = 0.0;          // the compute light-cluster build, all views (0: CPU)
    bool gpu_clusters = false;         // the light clusters were built by compute
    std::vector<double> forward_ms;    // per view: G-buffer + lighting (with sky) + blended
    std::vector<double> gbuffer_ms;    // per view: the G-buffer pass of forward_ms
    std::vector<double> rt_shadow_ms;  // per view: rt-shadows' mask pass of forward_ms
    std::vector<double> restir_ms;     // per view: restir-di's passes of forward_ms (all of them)
    std::vector<double> restir_initial_ms;  // ... of which the initial pass (RIS + temporal)
    std::vector<double> restir_spatial_ms;  // ... and the spatial passes (and the shading)
    std::vector<double> restir_gi_ms;  // per view: restir-gi's passes of forward_ms (all of them)
    std::vector<double> tonemap_ms;    // per view
    std::vector<double> readback_ms;   // per view: image → host buffer copy
    double gpu_total_ms = 0.0;         // first to last timestamp of the frame
    double cpu_record_ms = 0.0;        // render(): CPU time to fill buffers and record
    double cpu_clusters_ms = 0.0;      // ... of which the CPU light-cluster build (all views)
    // Per view: the G-buffer's draws after frustum culling (opaque and alpha-masked) and
    // their triangles; the blended draws drawn over the lit image.
    struct ViewDraws {
        uint32_t opaque = 0, masked = 0, blended = 0;
        uint32_t coarse = 0;  // of them: drawn at their coarse level (DrawLists.h)
        uint64_t opaque_triangles = 0, masked_triangles = 0, blended_triangles = 0;
    };
    std::vector<ViewDraws> view_draws;
    // Clustered lights of the frame (all views): light-cluster pairs listed, the longest
    // list of one cluster, entries dropped because the list buffer was full.
    uint64_t light_entries = 0;
    uint32_t max_lights_per_cluster = 0;
    uint64_t light_entries_dropped = 0;
};

}  // namespace lantern::render
