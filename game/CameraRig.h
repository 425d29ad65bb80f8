// CameraRig: a player's view from their avatar's pose: first-person at the eyes, or a
// third-person follow camera over the shoulder that is pulled in towards the head
// when a wall, pillar or the floor is in the way, so it never sees through a solid.
// Contract: a pure function of its arguments; no state, any thread.
#pragma once

#include <glm/glm.hpp>

#include "FrameDescription.h"
#include "Player.h"

namespace lantern::game {

class CollisionWorld;

inline constexpr float kEyeHeight = 1.62f;
inline constexpr float kFollowDistance = 4.0f;
inline constexpr float kCameraRadius = 0.2f;  // the near plane's half-diagonal, rounded up

ViewCamera cameraFor(const CollisionWorld& world, glm::vec3 feet, float yaw, float pitch,
                     CameraMode mode);

}  // namespace lantern::game
