// LightClusters: clustered light culling on the CPU (forward+ with depth). A view is cut
// into LANTERN_TILE_SIZE-pixel screen tiles times LANTERN_CLUSTER_SLICES depth slices
// (slice 0 is [0, near), then log-spaced to far, the last one beyond); every point/spot
// light is listed in each cluster its sphere of influence touches (per slice, the tiles of
// the sphere's widest cross-section within that slice whose froxel the sphere reaches:
// a round light skips its rect's corners), so a pixel loops only
// over the lights that can reach its depth — a firefly behind a wall is not paid for by
// the pixels in front of it. Lists have no per-cluster cap: an index buffer shared by all
// views holds them, and only when that runs out are the faintest lights of a cluster
// dropped (counted, never silently).
// Contract: pure functions, render thread; they write into mapped per-frame buffers the
// caller owns. `reference` lists every light in every cluster (the brute-force image the
// culled one is tested against).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "shared/ClusterMath.h"
#include "shared/Gpu.h"

namespace lantern::render {

struct ClusterGrid {
    uint32_t width = 0, height = 0;  // pixels
    uint32_t tiles_x = 0, tiles_y = 0;
    uint32_t clusters() const { return tiles_x * tiles_y * LANTERN_CLUSTER_SLICES; }
};
ClusterGrid clusterGrid(uint32_t width, uint32_t height);
// The depth slice of a view-space distance (metres along -z), as the shader computes it.
uint32_t clusterSlice(float depth);

// Where a frame's cluster data goes: `headers` holds (offset, count) pairs per cluster;
// offsets index `indices`, of `capacity` uints, where lists go from `used` on. Headers and
// lists may share one buffer (the renderer's: headers first, `used` starting past them).
struct ClusterOutput {
    uint32_t* headers = nullptr;
    uint32_t* indices = nullptr;
    uint32_t capacity = 0;
    uint32_t used = 0;     // indices written so far this frame (views append)
    uint64_t dropped = 0;  // light-cluster entries that did not fit
    // Scratch reused from frame to frame (nothing allocated): the mapped buffers are only
    // ever written, since a GPU's host-visible VRAM is uncached for CPU reads.
    std::vector<uint32_t> counts;
    std::vector<uint32_t> starts;
    std::vector<uint32_t> hits;                      // one view's (light, cluster) pairs, by light
    std::vector<uint32_t> hit_ends;                  // per light: its hits end here
    std::vector<gpu::ClusterTileFrame> tile_frames;  // one view's, per tile; empty: not perspective
    // One view's headers and lists, built in cached memory and copied out in one go: the
    // lists are filled in light order, a scattered write per entry, and a GPU's mapped
    // buffer is write-combined (a scattered write there costs a bus transaction each).
    std::vector<uint32_t> staged_headers;
    std::vector<uint32_t> staged_indices;
};

// The clusters of one light in one slice: tiles [x0, x1] x [y0, y1], slice k.
struct ClusterFootprint {
    uint32_t x0 = 1, y0 = 1, x1 = 0, y1 = 0;  // default: empty
};

struct ClusterStats {
    uint32_t lights_listed = 0;  // lights in at least one cluster of the view
    uint32_t entries = 0;        // light-cluster pairs
    uint32_t max_per_cluster = 0;
};

// `order`: indices into `lights`, most important (brightest) first, so a full buffer drops
// the faintest and a cluster's list starts with its brightest; the lists hold indices into
// `lights`, whose order stays the caller's (ReSTIR keeps reservoirs by light index, so a
// light's index must not move with its brightness). Empty: `lights` as given.
// `cap` > 0 keeps at most that many lights a cluster (tests: proof that dropped light is
// noticed); 0 is no cap.
ClusterStats cullLightsClustered(const std::vector<gpu::LightGpu>& lights, const glm::mat4& view,
                                 const glm::mat4& proj, const ClusterGrid& grid,
                                 uint32_t first_cluster, bool reference, uint32_t cap,
                                 ClusterOutput& out, std::span<const uint32_t> order = {});

}  // namespace lantern::render
