#include <algorithm>
#include <cmath>

#include "Collision.h"
#include "Player.h"

namespace lantern::game {
namespace {

constexpr float kWalkSpeed = 4.5f;
constexpr float kBoostSpeed = 7.5f;
constexpr float kWaterSlowdown = 0.55f;
constexpr float kGroundAccel = 40.0f;  // m/s^2 towards the wished velocity
constexpr float kAirAccel = 8.0f;
constexpr float kGravity = 20.0f;   // stronger than 9.81: jumps feel snappy, not floaty
constexpr float kJumpSpeed = 7.0f;  // clears a 1.2 m crate
constexpr float kWaterJumpSpeed = 6.0f;
constexpr float kMaxFallSpeed = 20.0f;
constexpr float kPitchLimit = 1.45f;
constexpr float kMaxLookPerInput = 3.14159265f;
constexpr uint8_t kJumpBufferTicks = 6;  // a press just before landing still jumps

float sanitize(float v, float limit) {
    if (!std::isfinite(v)) return 0.0f;
    return std::clamp(v, -limit, limit);
}

// Yaw kept in (-pi, pi] so it never grows without bound in a long session.
float wrapAngle(float a) {
    constexpr float kPi = 3.14159265358979f, kTwoPi = 2.0f * kPi;
    a = std::fmod(a, kTwoPi);
    if (a > kPi) a -= kTwoPi;
    if (a <= -kPi) a += kTwoPi;
    return a;
}

}  // namespace

void initPlayerBodies(Player& player) {
    player.avatar.shape = {CollisionShape::Kind::Capsule, 0.35f, 1.8f};
    player.avatar.mesh = MeshKind::Avatar;
    player.lantern.shape = {CollisionShape::Kind::Sphere, 0.12f, 0.0f};
    player.lantern.mesh = MeshKind::Lantern;
    // A candle lantern behind glass: warm, bright enough to light a few metres of
    // courtyard at night.
    player.lantern.light = {{1.0f, 0.72f, 0.38f}, 25.0f, 10.0f};
}

void placeLantern(Player& player) {
    auto hand = [](glm::vec3 feet, float yaw) {
        return feet + 0.38f * rightFromYaw(yaw) + 0.22f * forwardFromYaw(yaw) +
               glm::vec3(0.0f, 1.05f, 0.0f);
    };
    Entity& l = player.lantern;
    const Entity& a = player.avatar;
    l.position = hand(a.position, a.yaw);
    l.prev_position = hand(a.prev_position, a.prev_yaw);
    l.yaw = a.yaw;
    l.prev_yaw = a.prev_yaw;
    l.velocity = a.velocity;
}

void applyPendingInputs(Player& player) {
    std::vector<PlayerInput>& queue = player.pending;
    // Stable, so of two samples with one sequence the first received is applied. Samples
    // mostly arrive in order, and then the sort (and its buffer) is skipped.
    auto by_sequence = [](const PlayerInput& x, const PlayerInput& y) {
        return x.sequence < y.sequence;
    };
    if (!std::is_sorted(queue.begin(), queue.end(), by_sequence)) {
        std::stable_sort(queue.begin(), queue.end(), by_sequence);
    }
    for (const PlayerInput& in : queue) {
        if (in.sequence <= player.last_sequence) {
            ++player.dropped_inputs;
            continue;
        }
        player.avatar.yaw = wrapAngle(player.avatar.yaw - sanitize(in.look_x, kMaxLookPerInput));
        player.avatar.pitch = std::clamp(
            player.avatar.pitch + sanitize(in.look_y, kMaxLookPerInput), -kPitchLimit, kPitchLimit);
        // Edges are found sample by sample, so a press and release inside one tick acts.
        if (in.jump && !player.held.jump) player.jump_buffer = kJumpBufferTicks;
        if (in.interact && !player.held.interact) {
            player.camera = player.camera == CameraMode::ThirdPerson ? CameraMode::FirstPerson
                                                                     : CameraMode::ThirdPerson;
        }
        player.held = {sanitize(in.move_x, 1.0f), sanitize(in.move_y, 1.0f), in.jump, in.boost,
                       in.interact};
        player.last_sequence = in.sequence;
    }
    queue.clear();
}

void movePlayer(Player& player, const CollisionWorld& world, float dt) {
    Entity& body = player.avatar;
    const float yaw = body.yaw;
    glm::vec3 wish =
        forwardFromYaw(yaw) * player.held.move_y + rightFromYaw(yaw) * player.held.move_x;
    if (glm::dot(wish, wish) > 1.0f) wish = glm::normalize(wish);
    float speed = player.held.boost ? kBoostSpeed : kWalkSpeed;
    if (player.in_water) speed *= kWaterSlowdown;
    const glm::vec2 target = glm::vec2(wish.x, wish.z) * speed;
    glm::vec2 horizontal{body.velocity.x, body.velocity.z};
    glm::vec2 change = target - horizontal;
    const float max_change = (player.grounded ? kGroundAccel : kAirAccel) * dt;
    const float change_len = glm::length(change);
    if (change_len > max_change) change *= max_change / change_len;
    horizontal += change;
    body.velocity.x = horizontal.x;
    body.velocity.z = horizontal.y;

    if (player.jump_buffer > 0) {
        if (player.grounded) {
            body.velocity.y = player.in_water ? kWaterJumpSpeed : kJumpSpeed;
            player.jump_buffer = 0;
        } else {
            --player.jump_buffer;
        }
    }
    body.velocity.y = std::max(body.velocity.y - kGravity * dt, -kMaxFallSpeed);
    body.position += body.velocity * dt;
    const CapsuleMove move =
        world.resolveCapsule(body.position, body.velocity, body.shape.radius, body.shape.height);
    player.grounded = move.grounded;
    player.in_water = move.in_water;
}

}  // namespace lantern::game
