#include <doctest/doctest.h>

#include "GameTestUtil.h"

using namespace lantern::game;
using namespace lantern::game::test;

namespace {

struct Fixture {
    Simulation sim{testConfig(0), testLayout()};
    Driver drive{sim, sim.joinPlayer("walker")};

    void place(glm::vec3 feet, float yaw) { REQUIRE(sim.placePlayer(drive.id, feet, yaw)); }
    // The capsule never ends up inside a solid (a hair of tolerance for the contact).
    bool clear() const {
        const Entity& body = drive.player().avatar;
        return !sim.world().capsuleOverlaps(body.position, body.shape.radius - 0.01f,
                                            body.shape.height);
    }
};

}  // namespace

TEST_CASE("GameMovement: forward, strafe and boost move along the view") {
    Fixture f;
    f.place({0, 0, 2}, 0.0f);  // facing -Z
    f.drive.hold(walk(1.0f), 60);
    CHECK(f.drive.feet().z < 2.0f - 3.5f);
    CHECK(std::abs(f.drive.feet().x) < 1e-3f);
    CHECK(f.drive.feet().y == doctest::Approx(0.0f));
    CHECK(f.drive.player().grounded);

    f.place({-2, 0, 0}, 0.0f);
    f.drive.hold(walk(0.0f, 1.0f), 30);  // strafe right: +X when facing -Z
    CHECK(f.drive.feet().x > -1.0f);
    CHECK(std::abs(f.drive.feet().z) < 1e-3f);

    f.place({2, 0, 2}, kPi);  // facing +Z, open floor ahead
    f.drive.hold(walk(1.0f), 30);
    const float walked = f.drive.feet().z - 2.0f;
    f.place({2, 0, 2}, kPi);
    PlayerInput run = walk(1.0f);
    run.boost = true;
    f.drive.hold(run, 30);
    CHECK(f.drive.feet().z - 2.0f > 1.3f * walked);
}

TEST_CASE("GameMovement: turning right from -Z faces +X, pitch is clamped") {
    Fixture f;
    f.place({0, 0, 0}, 0.0f);
    PlayerInput turn;
    turn.look_x = kPi / 2.0f;
    turn.look_y = 10.0f;  // far past straight up
    f.drive.hold(turn, 1);
    const glm::vec3 fwd = forwardFromYaw(f.drive.player().avatar.yaw);
    CHECK(fwd.x == doctest::Approx(1.0f).epsilon(1e-4));
    CHECK(f.drive.player().avatar.pitch < 1.5f);
}

TEST_CASE("GameMovement: walking into a wall stops at the wall") {
    Fixture f;
    f.place({7, 0, 0}, yawFacing(1, 0));
    for (int t = 0; t < 120; ++t) {
        f.drive.hold(walk(1.0f), 1);
        CHECK(f.clear());
    }
    CHECK(f.drive.feet().x <= 9.5f - 0.35f + 1e-3f);
    CHECK(f.drive.feet().x > 9.0f);
    CHECK(std::abs(f.drive.player().avatar.velocity.x) < 0.1f);
}

TEST_CASE("GameMovement: walking into a wall at an angle slides along it") {
    Fixture f;
    f.place({7, 0, 0}, yawFacing(1, 1));
    f.drive.hold(walk(1.0f), 90);
    CHECK(f.drive.feet().x <= 9.5f - 0.35f + 1e-3f);
    CHECK(f.drive.feet().z > 3.0f);  // kept moving along the wall
    CHECK(f.clear());
}

TEST_CASE("GameMovement: pillars and turned crates stop the player") {
    Fixture f;
    f.place({0, 0, 0}, 0.0f);  // the pillar (r 0.5) is straight ahead at z = -5
    for (int t = 0; t < 120; ++t) {
        f.drive.hold(walk(1.0f), 1);
        CHECK(f.clear());
    }
    CHECK(f.drive.feet().z >= -5.0f + 0.85f - 1e-3f);

    f.place({5.1f, 0, 2}, kPi);  // towards the corner of the turned crate at (5, 5)
    for (int t = 0; t < 120; ++t) {
        f.drive.hold(walk(1.0f), 1);
        CHECK(f.clear());
    }
    const glm::vec3 p = f.drive.feet();
    CHECK(glm::length(glm::vec2(p.x - 5.0f, p.z - 5.0f)) > 0.5f + 0.3f);
}

TEST_CASE("GameMovement: a jump lands on top of a crate, a lintel is walked under") {
    Fixture f;
    f.place({-5, 0, -3.85f}, 0.0f);  // a quarter metre in front of the crate at z = -5
    PlayerInput jump = walk(1.0f);
    jump.jump = true;
    f.drive.hold(jump, 1);
    f.drive.hold(walk(1.0f), 18);
    f.drive.hold(walk(0.0f), 60);
    CHECK(f.drive.player().grounded);
    CHECK(f.drive.feet().y == doctest::Approx(1.0f).epsilon(0.02));
    CHECK(f.clear());

    f.place({5, 0, -2}, 0.0f);
    f.drive.hold(walk(1.0f), 90);  // under the lintel at z = -5 (bottom at 2.75 m)
    CHECK(f.drive.feet().z < -7.0f);
    CHECK(f.drive.feet().y == doctest::Approx(0.0f));
}

TEST_CASE("GameMovement: the pool is walked into, slows, and is left by jumping") {
    Fixture f;
    f.place({-5, 0, 1.0f}, kPi);  // the pool spans z 3.5 .. 6.5 ahead
    f.drive.hold(walk(1.0f), 60);
    const Player& p = f.drive.player();
    CHECK(p.avatar.position.y == doctest::Approx(-0.6f));
    CHECK(p.in_water);
    CHECK(p.avatar.position.z <= 6.5f - 0.35f + 1e-3f);  // the far rim holds
    // Slower in water: compare a second of walking in and out of it.
    f.place({-5, -0.6f, 3.9f}, kPi / 2.0f);  // facing -X, inside the pool
    f.drive.hold(walk(0.0f), 10);
    f.drive.hold(walk(1.0f), 20);
    const float wet = -5.0f - f.drive.feet().x;
    f.place({5, 0, 0}, kPi / 2.0f);
    f.drive.hold(walk(1.0f), 20);
    const float dry = 5.0f - f.drive.feet().x;
    CHECK(wet < 0.7f * dry);
    // Out over the far rim with a jump.
    f.place({-5, -0.6f, 6.0f}, kPi);
    PlayerInput jump = walk(1.0f);
    jump.jump = true;
    f.drive.hold(jump, 1);
    f.drive.hold(walk(1.0f), 40);
    CHECK(f.drive.feet().z > 6.5f + 0.35f);
    CHECK(f.drive.feet().y == doctest::Approx(0.0f));
    CHECK_FALSE(f.drive.player().in_water);
}
