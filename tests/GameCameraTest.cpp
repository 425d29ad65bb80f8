#include <doctest/doctest.h>

#include "GameTestUtil.h"
#include "game/CameraRig.h"
#include "game/Random.h"

using namespace lantern::game;
using namespace lantern::game::test;

namespace {

glm::vec3 head(glm::vec3 feet) {
    return feet + glm::vec3(0, kEyeHeight, 0);
}

// The eye is off every solid and the floor, inside the courtyard, and nothing solid
// stands between it and the head.
void checkEye(const CollisionWorld& world, const ViewCamera& view, glm::vec3 feet) {
    CHECK_FALSE(world.sphereOverlaps(view.eye, kCameraRadius * 0.75f));
    CHECK(view.eye.y > world.groundHeight({view.eye.x, view.eye.z}) + 0.1f);
    CHECK(std::abs(view.eye.x) < world.halfSize());
    CHECK(std::abs(view.eye.z) < world.halfSize());
    CHECK(world.castSphere(head(feet), view.eye, 0.05f) > 0.99f);
}

}  // namespace

TEST_CASE("GameCamera: in the open the follow camera sits behind and above the head") {
    Simulation sim(testConfig(0), testLayout());
    const PlayerId id = sim.joinPlayer("a");
    REQUIRE(sim.placePlayer(id, {0, 0, 3}, 0.0f));
    const ViewCamera view = sim.describe(1.0f).cameras.at(0);
    CHECK(view.player == id);
    CHECK_FALSE(view.first_person);
    CHECK(view.eye.z > 3.0f + 3.0f);  // behind: the player faces -Z
    CHECK(view.eye.y > kEyeHeight);
    CHECK(glm::dot(view.target - view.eye, forwardFromYaw(0.0f)) > 0.0f);
}

TEST_CASE("GameCamera: backing into a wall pulls the camera in, never through") {
    Simulation sim(testConfig(0), testLayout());
    Driver drive{sim, sim.joinPlayer("a")};
    REQUIRE(sim.placePlayer(drive.id, {6, 0, 0}, yawFacing(-1, 0)));  // back to the east wall
    for (int t = 0; t < 90; ++t) {
        drive.hold(walk(-1.0f), 1);
        for (float alpha : {0.0f, 0.5f, 1.0f}) {
            const FrameDescription frame = sim.describe(alpha);
            checkEye(sim.world(), frame.cameras.at(0), drive.feet());
        }
    }
    const ViewCamera view = sim.describe(1.0f).cameras.at(0);
    CHECK(drive.feet().x > 9.0f);  // pressed against the wall
    CHECK(view.eye.x < 9.5f - kCameraRadius);
    CHECK(glm::length(view.eye - head(drive.feet())) < 1.5f);
}

TEST_CASE("GameCamera: anywhere in the arena, at any view angle, the eye is clear") {
    const ArenaLayout layout = makeArenaLayout(5);
    const CollisionWorld world(layout);
    Rng rng(77);
    int checked = 0;
    while (checked < 400) {
        const float h = layout.half_size - 0.4f;
        const glm::vec3 feet{rng.range(-h, h), 0.0f, rng.range(-h, h)};
        if (world.capsuleOverlaps(feet, 0.36f, 1.8f) || world.inPool({feet.x, feet.z})) continue;
        const float yaw = rng.range(-kPi, kPi), pitch = rng.range(-1.45f, 1.45f);
        checkEye(world, cameraFor(world, feet, yaw, pitch, CameraMode::ThirdPerson), feet);
        ++checked;
    }
}

TEST_CASE("GameCamera: first person looks from the eyes, interact toggles it") {
    Simulation sim(testConfig(0), testLayout());
    Driver drive{sim, sim.joinPlayer("a")};
    REQUIRE(sim.placePlayer(drive.id, {1, 0, 1}, 0.0f));
    PlayerInput press;
    press.interact = true;
    drive.hold(press, 1);
    ViewCamera view = sim.describe(1.0f).cameras.at(0);
    CHECK(view.first_person);
    CHECK(view.eye.x == doctest::Approx(1.0f));
    CHECK(view.eye.y == doctest::Approx(kEyeHeight));
    CHECK(view.target.z < view.eye.z);
    drive.hold(press, 5);  // still held: no toggle
    CHECK(sim.describe(1.0f).cameras.at(0).first_person);
    drive.hold(PlayerInput{}, 1);
    drive.hold(press, 1);  // a second press
    CHECK_FALSE(sim.describe(1.0f).cameras.at(0).first_person);
}
