// ShadowRegions: where this frame's moving shadow casters touch the sun's shadow map.
// The static casters are drawn once into a cached map; each frame only the texel
// rectangles the dynamic casters covered last frame or cover now are restored from that
// cache and the dynamic casters drawn over them, so the map equals one drawn from
// scratch while a frame costs a few small copies instead of the whole courtyard.
// Contract: pure CPU logic, render thread; values only.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace lantern::render {

struct TexelRect {
    int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // half-open: [x0, x1) x [y0, y1)
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    bool overlaps(const TexelRect& o) const {
        return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
    }
    bool operator==(const TexelRect&) const = default;
};

// The texels of a `size`-square map that a world box may cover under `view_proj`
// (the map's viewport maps NDC -1..1 onto 0..size in x and y), grown by `margin`
// texels and clamped to the map. Empty when the box is outside.
TexelRect projectBox(const glm::mat4& view_proj, const glm::vec3& box_min, const glm::vec3& box_max,
                     uint32_t size, int32_t margin);

// Merges `rects` in place until no two overlap (overlapping ones become their bounding
// box), so they can be one copy's regions. Empty rects are removed.
void mergeOverlapping(std::vector<TexelRect>& rects);

TexelRect boundingRect(const std::vector<TexelRect>& rects);

}  // namespace lantern::render
