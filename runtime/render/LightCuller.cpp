#include "render/LightCuller.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace lantern::render {

namespace {
constexpr uint32_t kTile = LANTERN_TILE_SIZE;
constexpr uint32_t kStride = LANTERN_MAX_LIGHTS_PER_TILE + 1;

struct TileRect {
    uint32_t x0, y0, x1, y1;  // inclusive
};

// Screen tiles a sphere may touch: conservative, from its view-space box corners.
bool sphereTiles(const glm::vec3& center_view, float radius, const glm::mat4& proj, uint32_t width,
                 uint32_t height, TileRect* rect) {
    const uint32_t tx = tilesAcross(width) - 1, ty = tilesDown(height) - 1;
    if (center_view.z - radius > 0.0f) return false;  // entirely behind the camera
    if (center_view.z + radius > -1e-3f) {            // straddles the eye plane
        *rect = {0, 0, tx, ty};
        return true;
    }
    glm::vec2 lo(1e9f), hi(-1e9f);
    for (int i = 0; i < 8; ++i) {
        glm::vec3 corner =
            center_view + radius * glm::vec3((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
        corner.z = std::min(corner.z, -1e-3f);
        glm::vec4 clip = proj * glm::vec4(corner, 1.0f);
        glm::vec2 ndc = glm::vec2(clip) / clip.w;
        lo = glm::min(lo, ndc);
        hi = glm::max(hi, ndc);
    }
    if (hi.x < -1.0f || hi.y < -1.0f || lo.x > 1.0f || lo.y > 1.0f) return false;
    auto toTile = [](float ndc, uint32_t pixels, uint32_t max_tile) {
        float p = (std::clamp(ndc, -1.0f, 1.0f) * 0.5f + 0.5f) * float(pixels);
        return std::min(uint32_t(p) / kTile, max_tile);
    };
    *rect = {toTile(lo.x, width, tx), toTile(lo.y, height, ty), toTile(hi.x, width, tx),
             toTile(hi.y, height, ty)};
    return true;
}

}  // namespace

uint32_t tilesAcross(uint32_t width) {
    return (width + kTile - 1) / kTile;
}
uint32_t tilesDown(uint32_t height) {
    return (height + kTile - 1) / kTile;
}
uint32_t tileWords(uint32_t width, uint32_t height) {
    return tilesAcross(width) * tilesDown(height) * kStride;
}

void cullLights(const std::vector<gpu::LightGpu>& lights, const glm::mat4& view,
                const glm::mat4& proj, uint32_t width, uint32_t height, uint32_t* out) {
    const uint32_t across = tilesAcross(width);
    const uint32_t tile_count = across * tilesDown(height);
    for (uint32_t t = 0; t < tile_count; ++t) out[t * kStride] = 0;
    for (uint32_t i = 0; i < lights.size(); ++i) {
        const glm::vec3 center =
            glm::vec3(view * glm::vec4(glm::vec3(lights[i].position_range), 1.0f));
        TileRect r;
        if (!sphereTiles(center, lights[i].position_range.w, proj, width, height, &r)) continue;
        for (uint32_t y = r.y0; y <= r.y1; ++y) {
            for (uint32_t x = r.x0; x <= r.x1; ++x) {
                uint32_t* tile = out + (y * across + x) * kStride;
                if (tile[0] < LANTERN_MAX_LIGHTS_PER_TILE) tile[1 + tile[0]++] = i;
            }
        }
    }
}

}  // namespace lantern::render
