// The PlayerInput <-> InputSample bridge shared by thin peer and host.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "session/InputWire.h"

using namespace lantern;

TEST_CASE("input wire: a sample survives the round trip, bounds hold") {
    game::PlayerInput in;
    in.move_x = -0.5f;
    in.move_y = 1.0f;
    in.look_x = 0.25f;
    in.look_y = -0.125f;
    in.jump = true;
    in.interact = true;
    const net::InputSample s = session::toWireSample(in);
    CHECK(s.buttons == (net::kButtonJump | net::kButtonInteract));
    const game::PlayerInput back = session::fromWireSample(9, s);
    CHECK(back.sequence == 9);
    CHECK(back.move_x == doctest::Approx(-0.5f).epsilon(1e-4));
    CHECK(back.move_y == doctest::Approx(1.0f));
    CHECK(back.look_x == 0.25f);
    CHECK(back.look_y == -0.125f);
    CHECK(back.jump);
    CHECK_FALSE(back.boost);
    CHECK(back.interact);
    // A wild device value never leaves as something the host would reject.
    in.look_x = std::numeric_limits<float>::quiet_NaN();
    in.look_y = 100.0f;
    in.move_x = 7.0f;
    const net::InputSample wild = session::toWireSample(in);
    CHECK(wild.look_x == 0.0f);
    CHECK(wild.look_y == net::kMaxLookDelta);
    CHECK(wild.move_x == net::kMoveScale);
}
