// DrawLists: which draws a pass issues and in what order. Per view: frustum-culled,
// opaque and alpha-masked draws front to back (so early depth rejects hidden pixels),
// blended ones back to front (so blending composes), each at the level of detail the
// view needs (a draw with a coarse level and a few pixels wide is drawn with it: a CPU
// rasterizer pays per triangle, and 240 fireflies of 256 triangles were more than the
// whole arena). Contract: pure CPU logic on the render thread; the lists hold copies of
// the caller's DrawItems (the level chosen), so they outlive them. The vectors are
// reused, so nothing is allocated once they have grown.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "render/FrameTimings.h"
#include "render/SceneGpu.h"

namespace lantern::render {

// Six planes of a Vulkan clip space (depth 0..1), normals pointing inside.
struct Frustum {
    glm::vec4 planes[6];
    static Frustum fromViewProj(const glm::mat4& view_proj);
    // Conservative: false only when the box is wholly outside one plane.
    bool intersects(const glm::vec3& box_min, const glm::vec3& box_max) const;
};

struct ViewDrawLists {
    std::vector<DrawItem> opaque;   // front to back
    std::vector<DrawItem> masked;   // front to back
    std::vector<DrawItem> blended;  // back to front
    uint32_t coarse = 0;            // draws given their coarse level (DrawItem::lod_*)
    void clear();
};

// A draw whose bounding sphere covers less than this radius on screen, in pixels, is
// drawn at its coarse level: an 8-sided sphere is within 0.08 of its radius of a round one.
constexpr float kLodRadiusPixels = 4.0f;

// Draws of `lists` (the scene's static draws, then this frame's dynamic ones) that view
// `view` shows: inside its frustum and not hidden in it (hidden_in_views bit).
// `pixels_per_unit`: the screen size in pixels of 1 m seen 1 m away (half the view's
// height times the projection's y scale); 0 keeps every draw at full detail.
void buildViewDraws(std::span<const std::vector<DrawItem>* const> lists, uint32_t view,
                    const glm::mat4& view_proj, const glm::vec3& eye, float pixels_per_unit,
                    ViewDrawLists& out);

// The lists' draw and triangle counts (FrameTimings: what a view costs to rasterize).
void countViewDraws(const ViewDrawLists& lists, FrameTimings::ViewDraws& out);

}  // namespace lantern::render
