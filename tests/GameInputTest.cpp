#include <doctest/doctest.h>

#include <limits>

#include "GameTestUtil.h"

using namespace lantern::game;
using namespace lantern::game::test;

namespace {

PlayerInput sample(uint32_t sequence, float look_x = 0.0f, float move_y = 0.0f, bool jump = false) {
    PlayerInput in;
    in.sequence = sequence;
    in.look_x = look_x;
    in.move_y = move_y;
    in.jump = jump;
    return in;
}

}  // namespace

TEST_CASE("GameInput: a press and release inside one tick still jumps") {
    Simulation sim(testConfig(0), testLayout());
    const PlayerId id = sim.joinPlayer("a");
    REQUIRE(sim.submitInput(id, sample(1, 0, 0, true)));
    REQUIRE(sim.submitInput(id, sample(2, 0, 0, false)));
    sim.tick();
    const Player& p = *sim.findPlayer(id);
    CHECK(p.avatar.velocity.y > 0.0f);
    CHECK(p.held.jump == false);  // the latest state is "released"
    CHECK(p.last_sequence == 2);
    float top = 0.0f;
    for (int t = 0; t < 60; ++t) {
        sim.tick();
        top = std::max(top, p.avatar.position.y);
    }
    CHECK(top > 0.8f);
    CHECK(p.grounded);
}

TEST_CASE("GameInput: holding jump jumps once, not again on landing") {
    Simulation sim(testConfig(0), testLayout());
    Driver d{sim, sim.joinPlayer("a")};
    PlayerInput hold_jump;
    hold_jump.jump = true;
    d.hold(hold_jump, 50);  // up and down again
    d.hold(hold_jump, 30);
    CHECK(d.feet().y == doctest::Approx(0.0f));
    CHECK(d.player().grounded);
}

TEST_CASE("GameInput: out-of-order samples are applied in sequence order") {
    Simulation sim(testConfig(0), testLayout());
    const PlayerId id = sim.joinPlayer("a");
    const float yaw0 = sim.findPlayer(id)->avatar.yaw;
    REQUIRE(sim.submitInput(id, sample(3, 0.1f, 1.0f)));
    REQUIRE(sim.submitInput(id, sample(1, 0.2f, -1.0f)));
    REQUIRE(sim.submitInput(id, sample(2, 0.3f, -1.0f)));
    sim.tick();
    const Player& p = *sim.findPlayer(id);
    CHECK(p.last_sequence == 3);
    CHECK(p.avatar.yaw == doctest::Approx(yaw0 - 0.6f).epsilon(1e-4));  // all three looks
    CHECK(p.held.move_y == 1.0f);  // held state is the newest sequence, not the last received
    CHECK(sim.lastAppliedSequence(id) == 3);
}

TEST_CASE("GameInput: duplicate and stale sequences are dropped") {
    Simulation sim(testConfig(0), testLayout());
    const PlayerId id = sim.joinPlayer("a");
    const Player& p = *sim.findPlayer(id);
    const float yaw0 = p.avatar.yaw;
    REQUIRE(sim.submitInput(id, sample(4, 0.1f)));
    REQUIRE(sim.submitInput(id, sample(4, 0.1f)));  // resent against loss
    sim.tick();
    CHECK(p.avatar.yaw == doctest::Approx(yaw0 - 0.1f).epsilon(1e-4));
    CHECK(p.dropped_inputs == 1);
    REQUIRE(sim.submitInput(id, sample(2, 0.5f, 1.0f, true)));  // older than 4
    REQUIRE(sim.submitInput(id, sample(4, 0.5f, 1.0f, true)));  // equal to 4
    sim.tick();
    CHECK(p.avatar.yaw == doctest::Approx(yaw0 - 0.1f).epsilon(1e-4));
    CHECK(p.held.move_y == 0.0f);
    CHECK(p.avatar.velocity.y <= 0.0f);
    CHECK(p.last_sequence == 4);
    CHECK(p.dropped_inputs == 3);
    CHECK(sim.describe(1.0f).cameras.at(0).input_sequence == 4);
}

TEST_CASE("GameInput: input for one player never moves another") {
    Simulation sim(testConfig(0), testLayout());
    Driver a{sim, sim.joinPlayer("a")};
    const PlayerId b = sim.joinPlayer("b");
    const Entity before = sim.findPlayer(b)->avatar;
    PlayerInput in = walk(1.0f, 0.5f);
    in.look_x = 0.05f;
    in.jump = true;
    a.hold(in, 60);
    const Entity& after = sim.findPlayer(b)->avatar;
    CHECK(after.position == before.position);
    CHECK(after.yaw == before.yaw);
    CHECK(sim.findPlayer(b)->last_sequence == 0);
    CHECK(glm::length(a.feet() - sim.findPlayer(a.id)->avatar.prev_position) > 0.0f);
    CHECK_FALSE(sim.submitInput(9999, in));
}

TEST_CASE("GameInput: bad values are tamed and the queue is bounded") {
    Simulation sim(testConfig(0), testLayout());
    const PlayerId id = sim.joinPlayer("a");
    PlayerInput bad;
    bad.sequence = 1;
    bad.move_x = std::numeric_limits<float>::quiet_NaN();
    bad.move_y = 1e30f;
    bad.look_x = std::numeric_limits<float>::infinity();
    REQUIRE(sim.submitInput(id, bad));
    for (int t = 0; t < 10; ++t) sim.tick();
    const Player& p = *sim.findPlayer(id);
    CHECK(std::isfinite(p.avatar.position.x));
    CHECK(std::isfinite(p.avatar.yaw));
    CHECK(p.held.move_y == 1.0f);
    int accepted = 0;
    for (uint32_t s = 2; s < 2 + 2 * kMaxPendingInputs; ++s)
        accepted += sim.submitInput(id, sample(s));
    CHECK(accepted == static_cast<int>(kMaxPendingInputs));
    sim.tick();
    CHECK(p.last_sequence == 1 + kMaxPendingInputs);
}
