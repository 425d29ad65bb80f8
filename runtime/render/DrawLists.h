// DrawLists: which draws a pass issues and in what order. Per view: frustum-culled,
// opaque and alpha-masked draws front to back (so the depth pre-pass rejects hidden
// pixels early), blended ones back to front (so blending composes). Per frame: the sun
// shadow's static and dynamic casters. Contract: pure CPU logic on the render thread;
// the lists point into the caller's DrawItem vectors, which must outlive them and not
// reallocate until the lists are rebuilt. The vectors are reused, so nothing is
// allocated once they have grown.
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
    std::vector<const DrawItem*> opaque;   // front to back
    std::vector<const DrawItem*> masked;   // front to back
    std::vector<const DrawItem*> blended;  // back to front
    void clear();
};

// Draws of `lists` (the scene's static draws, then this frame's dynamic ones) that view
// `view` shows: inside its frustum and not hidden in it (hidden_in_views bit).
void buildViewDraws(std::span<const std::vector<DrawItem>* const> lists, uint32_t view,
                    const glm::mat4& view_proj, const glm::vec3& eye, ViewDrawLists& out);

// The lists' draw and triangle counts (FrameTimings: what a view costs to rasterize).
void countViewDraws(const ViewDrawLists& lists, FrameTimings::ViewDraws& out);

}  // namespace lantern::render
