#include "render/ShadowRegions.h"

#include <algorithm>
#include <cmath>

namespace lantern::render {

TexelRect projectBox(const glm::mat4& view_proj, const glm::vec3& lo, const glm::vec3& hi,
                     uint32_t size, int32_t margin) {
    glm::vec2 a(1e30f), b(-1e30f);
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 corner((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
        const glm::vec4 clip = view_proj * glm::vec4(corner, 1.0f);
        const glm::vec2 ndc = glm::vec2(clip) / clip.w;  // orthographic: w = 1
        a = glm::min(a, ndc);
        b = glm::max(b, ndc);
    }
    const float s = float(size);
    auto texel = [&](float ndc) { return (ndc * 0.5f + 0.5f) * s; };
    auto clampTo = [&](float v) { return std::clamp(v, 0.0f, s); };
    TexelRect r;
    r.x0 = int32_t(clampTo(std::floor(texel(a.x)) - float(margin)));
    r.y0 = int32_t(clampTo(std::floor(texel(a.y)) - float(margin)));
    r.x1 = int32_t(clampTo(std::ceil(texel(b.x)) + float(margin)));
    r.y1 = int32_t(clampTo(std::ceil(texel(b.y)) + float(margin)));
    return r;
}

void mergeOverlapping(std::vector<TexelRect>& rects) {
    rects.erase(
        std::remove_if(rects.begin(), rects.end(), [](const TexelRect& r) { return r.empty(); }),
        rects.end());
    for (bool merged = true; merged;) {
        merged = false;
        for (size_t i = 0; i < rects.size() && !merged; ++i) {
            for (size_t j = i + 1; j < rects.size(); ++j) {
                if (!rects[i].overlaps(rects[j])) continue;
                rects[i] = {std::min(rects[i].x0, rects[j].x0), std::min(rects[i].y0, rects[j].y0),
                            std::max(rects[i].x1, rects[j].x1), std::max(rects[i].y1, rects[j].y1)};
                rects.erase(rects.begin() + std::ptrdiff_t(j));
                merged = true;
                break;
            }
        }
    }
}

TexelRect boundingRect(const std::vector<TexelRect>& rects) {
    if (rects.empty()) return {};
    TexelRect r = rects.front();
    for (const TexelRect& o : rects) {
        r = {std::min(r.x0, o.x0), std::min(r.y0, o.y0), std::max(r.x1, o.x1),
             std::max(r.y1, o.y1)};
    }
    return r;
}

}  // namespace lantern::render
