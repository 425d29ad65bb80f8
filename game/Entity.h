// Entity: the plain data every simulated thing is made of (players' avatars and
// lanterns, fireflies). Contract: value types, no behaviour beyond tiny helpers, owned
// by the Simulation's state and copied freely; no thread affinity.
// Conventions: metres and seconds, +Y up, yaw in radians about +Y (right-handed, so a
// positive yaw turns left; yaw 0 faces -Z), pitch in radians, positive looks up.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace lantern::game {

// What the renderer draws for an instance; the numbering is part of FrameDescription.
enum class MeshKind : uint32_t { Avatar = 0, Firefly = 1, Lantern = 2 };

struct CollisionShape {
    enum class Kind : uint8_t { Sphere = 0, Capsule = 1 };
    Kind kind = Kind::Capsule;
    float radius = 0.35f;
    float height = 1.8f;  // capsules: feet to the top of the head; spheres ignore it
};

struct LightEmission {
    glm::vec3 colour{1.0f};
    float intensity_cd = 0.0f;  // candela; zero means the entity casts no light
    float range = 0.0f;         // metres, where the renderer may cut the light off
};

struct Entity {
    glm::vec3 position{0.0f};  // capsules: the feet; spheres: the centre
    glm::vec3 velocity{0.0f};
    float yaw = 0.0f;
    float pitch = 0.0f;
    // The pose at the start of the tick, so describe() can interpolate by alpha.
    glm::vec3 prev_position{0.0f};
    float prev_yaw = 0.0f;
    float prev_pitch = 0.0f;
    CollisionShape shape;
    MeshKind mesh = MeshKind::Avatar;
    LightEmission light;

    void beginTick() {
        prev_position = position;
        prev_yaw = yaw;
        prev_pitch = pitch;
    }
    // Teleports (spawn, respawn, restore) must not streak across the screen.
    void settle() { beginTick(); }
};

inline glm::vec3 forwardFromYaw(float yaw) {
    return {-std::sin(yaw), 0.0f, -std::cos(yaw)};
}
inline glm::vec3 rightFromYaw(float yaw) {
    return {std::cos(yaw), 0.0f, -std::sin(yaw)};
}
inline glm::vec3 forwardFromYawPitch(float yaw, float pitch) {
    const float c = std::cos(pitch);
    return {-std::sin(yaw) * c, std::sin(pitch), -std::cos(yaw) * c};
}

}  // namespace lantern::game
