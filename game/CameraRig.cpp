#include "CameraRig.h"

#include <algorithm>

#include "Collision.h"

namespace lantern::game {
namespace {

constexpr float kFirstPersonFov = 75.0f;
constexpr float kThirdPersonFov = 65.0f;
constexpr float kShoulderOffset = 0.3f;
constexpr float kLift = 0.35f;          // the camera sits a little above the head
constexpr float kSkinDistance = 0.05f;  // kept between the camera sphere and a hit

}  // namespace

ViewCamera cameraFor(const CollisionWorld& world, glm::vec3 feet, float yaw, float pitch,
                     CameraMode mode) {
    ViewCamera view;
    const glm::vec3 head = feet + glm::vec3(0.0f, kEyeHeight, 0.0f);
    const glm::vec3 look = forwardFromYawPitch(yaw, pitch);
    if (mode == CameraMode::FirstPerson) {
        view.eye = head;
        view.target = head + look;
        view.vertical_fov_degrees = kFirstPersonFov;
        view.first_person = true;
        return view;
    }
    // The boom starts at the head, which is inside the avatar's capsule and so outside
    // every solid; from there it can only be pulled in, never pushed through a wall.
    const glm::vec3 pivot = head + kShoulderOffset * rightFromYaw(yaw);
    const float pivot_clear = world.castSphere(head, pivot, kCameraRadius);
    const glm::vec3 start = head + (pivot - head) * pivot_clear;
    const glm::vec3 desired = start - look * kFollowDistance + glm::vec3(0.0f, kLift, 0.0f);
    const float length = glm::length(desired - start);
    const float t = world.castSphere(start, desired, kCameraRadius);
    const float pulled = std::max(0.0f, t * length - kSkinDistance);
    view.eye = length > 0.0f ? start + (desired - start) * (pulled / length) : start;
    view.target = start + look * 2.0f;
    view.vertical_fov_degrees = kThirdPersonFov;
    return view;
}

}  // namespace lantern::game
