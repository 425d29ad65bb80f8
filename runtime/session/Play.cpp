// Pieces both `lantern play` loops (offline and session) and `lantern host` share.
#include "session/Play.h"

#include <cstdio>

#include "image/Image.h"

namespace lantern::session {

game::PlayerInput toPlayerInput(const platform::InputState& s) {
    game::PlayerInput in;
    in.sequence = s.sequence;
    in.move_x = s.move_x;
    in.move_y = s.move_y;
    in.look_x = s.look_x;
    in.look_y = s.look_y;
    in.jump = s.jump || s.jump_pressed_since_take;
    in.boost = s.boost;
    in.interact = s.interact || s.interact_pressed_since_take;
    return in;
}

int writeScreenshot(const PlayOptions& o, const render::CompletedFrame& last,
                    std::span<const ViewRect> rects) {
    if (o.screenshot.empty()) return 0;
    const Image8 image = composeViews(last, rects, o.size.width, o.size.height);
    if (auto r = writePng(o.screenshot, image); !r) {
        std::fprintf(stderr, "lantern play: %s\n", r.error().c_str());
        return 1;
    }
    std::printf("wrote %s (%ux%u)\n", o.screenshot.c_str(), o.size.width, o.size.height);
    return 0;
}

void keepFrame(render::CompletedFrame& last, const render::CompletedFrame& frame,
               std::vector<std::vector<uint8_t>>& storage) {
    last.frame = frame.frame;
    last.timings = frame.timings;
    last.images = frame.images;
    storage.resize(frame.images.size());
    for (size_t i = 0; i < frame.images.size(); ++i) {
        const auto& v = frame.images[i];
        storage[i].assign(v.rgba, v.rgba + size_t(v.width) * v.height * 4);
        last.images[i].rgba = storage[i].data();
    }
}

}  // namespace lantern::session
