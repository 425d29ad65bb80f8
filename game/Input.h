// PlayerInput: one sample of a player's abstract controls, as a local device or a
// thin peer produced it. Contract: value type; a per-player `sequence` orders them.
// Sequences start at 1 and grow by one per sample; the simulation drops any sample at
// or below the last one it applied (stale or duplicate), so resending the last few
// inputs against packet loss is harmless.
#pragma once

#include <cstdint>

namespace lantern::game {

using PlayerId = uint32_t;
inline constexpr PlayerId kNoPlayer = 0;

struct PlayerInput {
    uint32_t sequence = 0;
    float move_x = 0.0f;    // -1 left .. +1 right (held state: the latest sample wins)
    float move_y = 0.0f;    // -1 back .. +1 forward
    float look_x = 0.0f;    // radians turned right since the previous sample (a delta)
    float look_y = 0.0f;    // radians looked up since the previous sample (a delta)
    bool jump = false;      // a press anywhere in a tick's batch jumps
    bool boost = false;     // held: run faster
    bool interact = false;  // a press toggles first-person / third-person view
};

}  // namespace lantern::game
