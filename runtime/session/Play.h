// Shared by the headless and windowed `lantern play` loops. Main thread.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "platform/InputRouter.h"
#include "session/GameHost.h"

namespace lantern::session {

struct PlayOptions {
    GameHostDesc host;
    bool headless = false;
    uint32_t frames = 0;  // 0: until the window closes
    Size size{1280, 720};
    std::string screenshot;
};

game::PlayerInput toPlayerInput(const platform::InputState& state);
// Keeps a copy of a completed frame's pixels beyond the readback ring's lifetime.
void keepFrame(render::CompletedFrame& last, const render::CompletedFrame& frame,
               std::vector<std::vector<uint8_t>>& storage);
int writeScreenshot(const PlayOptions& options, const render::CompletedFrame& last,
                    std::span<const ViewRect> rects);

}  // namespace lantern::session
