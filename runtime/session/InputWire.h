// The one mapping between the game's PlayerInput and the wire's InputSample, used by the
// thin peer (to send) and the host (to apply). Pure functions, any thread. game/ and
// net/ know nothing of each other (DESIGN §2), so the bridge lives here in runtime/.
#pragma once

#include "game/Input.h"
#include "net/Messages.h"

namespace lantern::session {

// Moves to fixed point, look deltas clamped to the wire's bound (non-finite → 0).
net::InputSample toWireSample(const game::PlayerInput& input);
game::PlayerInput fromWireSample(uint32_t sequence, const net::InputSample& sample);

}  // namespace lantern::session
