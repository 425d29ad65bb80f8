#include "session/SplitLayout.h"

#include <algorithm>

namespace lantern::session {

std::vector<ViewRect> splitLayout(uint32_t players, uint32_t width, uint32_t height) {
    players = std::clamp(players, 1u, 4u);
    if (players == 1) return {{0, 0, width, height}};
    const uint32_t half_w = width / 2, half_h = height / 2;
    if (players == 2) {
        return {{0, 0, half_w, height}, {int32_t(half_w), 0, width - half_w, height}};
    }
    std::vector<ViewRect> rects = {
        {0, 0, half_w, half_h},
        {int32_t(half_w), 0, width - half_w, half_h},
        {0, int32_t(half_h), half_w, height - half_h},
        {int32_t(half_w), int32_t(half_h), width - half_w, height - half_h}};
    rects.resize(players);
    return rects;
}

}  // namespace lantern::session
