// Simulation::describe(): the render-facing half of the simulation, kept apart from
// the rules so that the tick stays readable.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

#include "CameraRig.h"
#include "Simulation.h"

namespace lantern::game {
namespace {

constexpr glm::vec3 kFireflyColour{0.75f, 1.0f, 0.35f};
constexpr float kFireflyMinCd = 0.3f;
constexpr float kFireflyMaxCd = 1.0f;
constexpr float kFireflyRange = 2.5f;
constexpr glm::vec4 kLanternGlass{1.0f, 0.85f, 0.6f, 1.0f};

// Eight colours far apart in hue, so split-screen players tell each other apart.
constexpr glm::vec3 kPlayerColours[] = {
    {0.90f, 0.25f, 0.20f}, {0.20f, 0.50f, 0.95f}, {0.25f, 0.80f, 0.30f}, {0.95f, 0.80f, 0.15f},
    {0.70f, 0.30f, 0.85f}, {0.15f, 0.80f, 0.80f}, {0.95f, 0.50f, 0.15f}, {0.85f, 0.85f, 0.85f},
};

float lerpAngle(float from, float to, float t) {
    constexpr float kPi = 3.14159265358979f;
    float d = std::fmod(to - from + kPi, 2.0f * kPi);
    if (d < 0.0f) d += 2.0f * kPi;
    return from + (d - kPi) * t;
}

struct Pose {
    glm::vec3 position;
    float yaw, pitch;
};

uint32_t playerKey(PlayerId id, uint32_t round, bool lantern) {
    return (id & 0x0fffffffu) << 3 | (round & 3u) << 1 | (lantern ? 1u : 0u);
}

uint32_t fireflyKey(size_t index, uint32_t seed) {
    return 0x80000000u | uint32_t(index & 0x7ffu) << 20 | (seed & 0xfffffu);
}

Pose interpolate(const Entity& e, float alpha) {
    return {glm::mix(e.prev_position, e.position, alpha), lerpAngle(e.prev_yaw, e.yaw, alpha),
            e.prev_pitch + (e.pitch - e.prev_pitch) * alpha};
}

glm::mat4 placeAt(glm::vec3 position, float yaw) {
    return glm::rotate(glm::translate(glm::mat4(1.0f), position), yaw, glm::vec3(0, 1, 0));
}

void formatHud(HudLine& line, const Player& player, const RoundState& round) {
    line.player = player.id;
    line.score = player.score;
    line.seconds_left = (round.ticks_left + kTickRate - 1) / kTickRate;
    line.round_over = !round.running;
    char text[64];
    if (line.round_over) {
        std::snprintf(text, sizeof text, "P%u  %u pts   round over", player.slot + 1, player.score);
    } else {
        std::snprintf(text, sizeof text, "P%u  %u pts   %u:%02u", player.slot + 1, player.score,
                      line.seconds_left / 60, line.seconds_left % 60);
    }
    line.text.assign(text);
}

}  // namespace

FrameDescription Simulation::describe(float alpha) const {
    FrameDescription out;
    describe(alpha, out);
    return out;
}

void Simulation::describe(float alpha, FrameDescription& out) const {
    alpha = std::isfinite(alpha) ? std::clamp(alpha, 0.0f, 1.0f) : 1.0f;
    out.tick = m_state.tick;
    out.alpha = alpha;
    out.round = m_state.round.number;
    out.instances.clear();
    out.lights.clear();
    out.cameras.clear();
    out.hud.resize(m_state.players.size());
    for (size_t i = 0; i < m_state.players.size(); ++i) {
        const Player& player = m_state.players[i];
        const Pose body = interpolate(player.avatar, alpha);
        const glm::vec3 colour = kPlayerColours[player.slot % std::size(kPlayerColours)];
        out.instances.push_back({MeshKind::Avatar, player.id, placeAt(body.position, body.yaw),
                                 glm::vec4(colour, 1), playerKey(player.id, out.round, false)});
        const Pose lamp = interpolate(player.lantern, alpha);
        out.instances.push_back({MeshKind::Lantern, player.id, placeAt(lamp.position, lamp.yaw),
                                 kLanternGlass, playerKey(player.id, out.round, true)});
        const LightEmission& light = player.lantern.light;
        out.lights.push_back(
            {lamp.position, light.colour, light.intensity_cd, light.range, player.id});
        ViewCamera view = cameraFor(*m_world, body.position, body.yaw, body.pitch, player.camera);
        view.player = player.id;
        view.input_sequence = player.last_sequence;
        out.cameras.push_back(view);
        formatHud(out.hud[i], player, m_state.round);
    }
    const uint64_t t = m_state.tick;
    for (size_t i = 0; i < m_state.fireflies.size(); ++i) {
        const Firefly& fly = m_state.fireflies[i];
        const glm::vec3 p = glm::mix(fly.body.prev_position, fly.body.position, alpha);
        const float now = fireflyGlow(m_paths[i], t);
        const float glow = t == 0 ? now : glm::mix(fireflyGlow(m_paths[i], t - 1), now, alpha);
        const glm::mat4 transform =
            glm::scale(glm::translate(glm::mat4(1.0f), p), glm::vec3(kFireflyRadius));
        out.instances.push_back({MeshKind::Firefly, kNoPlayer, transform,
                                 glm::vec4(kFireflyColour * (0.4f + 1.6f * glow), 1),
                                 fireflyKey(i, fly.seed)});
        out.lights.push_back({p, kFireflyColour,
                              kFireflyMinCd + (kFireflyMaxCd - kFireflyMinCd) * glow, kFireflyRange,
                              kNoPlayer});
    }
}

}  // namespace lantern::game
