// Split-screen layout: where each local player's view goes in the window.
// 1 player: the whole window; 2: side by side; 3-4: quadrants (the fourth stays
// black with 3 players). Pure function, any thread.
#pragma once

#include <cstdint>
#include <vector>

namespace lantern::session {

// A window or view size in pixels.
struct Size {
    uint32_t width = 0;
    uint32_t height = 0;
};

struct ViewRect {
    int32_t x = 0;
    int32_t y = 0;
    uint32_t width = 0;
    uint32_t height = 0;
};

std::vector<ViewRect> splitLayout(uint32_t players, uint32_t width, uint32_t height);

}  // namespace lantern::session
