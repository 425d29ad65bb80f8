#include "session/InputWire.h"

#include <algorithm>
#include <cmath>

#include "net/Wire.h"

namespace lantern::session {

namespace {

float wireLook(float v) {
    return std::isfinite(v) ? std::clamp(v, -net::kMaxLookDelta, net::kMaxLookDelta) : 0.0f;
}

}  // namespace

net::InputSample toWireSample(const game::PlayerInput& in) {
    net::InputSample s;
    s.move_x = net::moveToWire(in.move_x);
    s.move_y = net::moveToWire(in.move_y);
    s.look_x = wireLook(in.look_x);
    s.look_y = wireLook(in.look_y);
    s.buttons = uint8_t((in.jump ? net::kButtonJump : 0) | (in.boost ? net::kButtonBoost : 0) |
                        (in.interact ? net::kButtonInteract : 0));
    return s;
}

game::PlayerInput fromWireSample(uint32_t sequence, const net::InputSample& s) {
    game::PlayerInput in;
    in.sequence = sequence;
    in.move_x = net::moveFromWire(s.move_x);
    in.move_y = net::moveFromWire(s.move_y);
    in.look_x = s.look_x;
    in.look_y = s.look_y;
    in.jump = (s.buttons & net::kButtonJump) != 0;
    in.boost = (s.buttons & net::kButtonBoost) != 0;
    in.interact = (s.buttons & net::kButtonInteract) != 0;
    return in;
}

}  // namespace lantern::session
