#include "render/DrawLists.h"

#include <algorithm>

namespace lantern::render {

Frustum Frustum::fromViewProj(const glm::mat4& m) {
    // Rows of the matrix (glm is column-major: m[column][row]).
    auto row = [&](int r) { return glm::vec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
    const glm::vec4 r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
    Frustum f;
    f.planes[0] = r3 + r0;  // left:   -w <= x
    f.planes[1] = r3 - r0;  // right:   x <= w
    f.planes[2] = r3 + r1;  // top/bottom (Vulkan y points down; both sides are kept)
    f.planes[3] = r3 - r1;
    f.planes[4] = r2;       // near: 0 <= z
    f.planes[5] = r3 - r2;  // far:  z <= w
    return f;
}

bool Frustum::intersects(const glm::vec3& lo, const glm::vec3& hi) const {
    for (const glm::vec4& p : planes) {
        // The box corner furthest along the plane's normal.
        const glm::vec3 c(p.x >= 0 ? hi.x : lo.x, p.y >= 0 ? hi.y : lo.y, p.z >= 0 ? hi.z : lo.z);
        if (glm::dot(glm::vec3(p), c) + p.w < 0.0f) return false;
    }
    return true;
}

void ViewDrawLists::clear() {
    opaque.clear();
    masked.clear();
    blended.clear();
    coarse = 0;
}

void buildViewDraws(std::span<const std::vector<DrawItem>* const> lists, uint32_t view,
                    const glm::mat4& view_proj, const glm::vec3& eye, float pixels_per_unit,
                    ViewDrawLists& out) {
    out.clear();
    const Frustum frustum = Frustum::fromViewProj(view_proj);
    for (const std::vector<DrawItem>* list : lists) {
        for (const DrawItem& d : *list) {
            if (((d.hidden_in_views >> view) & 1u) != 0) continue;
            if (!frustum.intersects(d.bounds_min, d.bounds_max)) continue;
            std::vector<DrawItem>& to = d.alpha_mode == AlphaMode::Opaque ? out.opaque
                                        : d.alpha_mode == AlphaMode::Mask ? out.masked
                                                                          : out.blended;
            to.push_back(d);
            if (d.lod_index_count == 0 || pixels_per_unit <= 0.0f) continue;
            // The sphere around the box, seen from its nearest point: never coarse too early.
            const glm::vec3 centre = (d.bounds_min + d.bounds_max) * 0.5f;
            const float radius = 0.5f * glm::length(d.bounds_max - d.bounds_min);
            const float distance = glm::length(centre - eye) - radius;
            if (distance <= 0.0f || radius * pixels_per_unit >= kLodRadiusPixels * distance)
                continue;
            DrawItem& coarse = to.back();
            coarse.first_index = d.lod_first_index;
            coarse.index_count = d.lod_index_count;
            coarse.vertex_offset = d.lod_vertex_offset;
            ++out.coarse;
        }
    }
    // Distance to the box, not its centre: the ground a view stands on is nearest.
    auto distance2 = [&](const DrawItem& d) {
        const glm::vec3 nearest = glm::clamp(eye, d.bounds_min, d.bounds_max);
        return glm::dot(nearest - eye, nearest - eye);
    };
    auto front_to_back = [&](const DrawItem& a, const DrawItem& b) {
        return distance2(a) < distance2(b);
    };
    std::stable_sort(out.opaque.begin(), out.opaque.end(), front_to_back);
    std::stable_sort(out.masked.begin(), out.masked.end(), front_to_back);
    // Back to front by centre, as before: ties keep scene order, so it is stable.
    std::stable_sort(
        out.blended.begin(), out.blended.end(), [&](const DrawItem& a, const DrawItem& b) {
            return glm::distance(a.world_center, eye) > glm::distance(b.world_center, eye);
        });
}

void countViewDraws(const ViewDrawLists& lists, FrameTimings::ViewDraws& out) {
    auto triangles = [](const std::vector<DrawItem>& draws) {
        uint64_t n = 0;
        for (const DrawItem& d : draws) n += d.index_count / 3;
        return n;
    };
    out.opaque = uint32_t(lists.opaque.size());
    out.masked = uint32_t(lists.masked.size());
    out.blended = uint32_t(lists.blended.size());
    out.opaque_triangles = triangles(lists.opaque);
    out.masked_triangles = triangles(lists.masked);
    out.blended_triangles = triangles(lists.blended);
    out.coarse = lists.coarse;
}

}  // namespace lantern::render
