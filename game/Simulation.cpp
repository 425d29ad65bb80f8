#include "Simulation.h"

#include <algorithm>
#include <cmath>

#include "Random.h"

namespace lantern::game {
namespace {

constexpr float kPickupSlack = 0.2f;  // fireflies are small; a near miss still counts
constexpr float kRespawnAway = 5.0f;  // a collected firefly reappears at least this far off

// Cut at a byte limit without splitting a UTF-8 sequence.
std::string cutName(std::string_view name) {
    if (name.size() <= kMaxPlayerName) return std::string(name);
    size_t end = kMaxPlayerName;
    while (end > 0 && (static_cast<unsigned char>(name[end]) & 0xC0u) == 0x80u) --end;
    return std::string(name.substr(0, end));
}

// One lookup for the const and the mutable accessor.
template <typename Players>
auto* findIn(Players& players, PlayerId id) {
    auto it =
        std::find_if(players.begin(), players.end(), [&](const Player& p) { return p.id == id; });
    return it == players.end() ? nullptr : &*it;
}

// Squared distance from a point to a vertical capsule's axis segment.
float distance2ToCapsuleAxis(const Entity& body, glm::vec3 point) {
    const float r = body.shape.radius;
    const float lo = body.position.y + r;
    const float hi = body.position.y + std::max(body.shape.height - r, r);
    const glm::vec3 d =
        point - glm::vec3(body.position.x, std::clamp(point.y, lo, hi), body.position.z);
    return glm::dot(d, d);
}

}  // namespace

Simulation::Simulation(const GameConfig& config) {
    init(config, std::nullopt);
}

Simulation::Simulation(const GameConfig& config, ArenaLayout layout) {
    init(config, std::move(layout));
}

void Simulation::init(const GameConfig& config, std::optional<ArenaLayout> layout) {
    m_custom_layout = layout.has_value();
    m_state.config = config;
    m_state.config.arena_scale = std::clamp(config.arena_scale, 1u, kMaxArenaScale);
    m_state.config.firefly_count = std::min(config.firefly_count, kMaxFireflies);
    m_state.rng_state = mixSeed(config.seed, 0x51A7E);
    m_state.round.ticks_left = m_state.config.round_ticks;
    m_state.round.running = m_state.config.round_ticks > 0;
    if (layout) {
        m_layout = std::move(*layout);
        m_world = std::make_unique<CollisionWorld>(m_layout);
    } else {
        buildArena();
    }
    scatterAllFireflies();
    refreshDerived();
}

void Simulation::scatterAllFireflies() {
    m_state.fireflies.resize(m_state.config.firefly_count);
    m_paths.resize(m_state.fireflies.size());
    for (size_t i = 0; i < m_state.fireflies.size(); ++i) {
        scatterFirefly(m_state.fireflies[i], glm::vec3(0.0f), false);
        m_paths[i] = fireflyPath(m_state.fireflies[i].seed);
    }
}

void Simulation::buildArena() {
    m_layout = makeArenaLayout(m_state.config.seed, m_state.config.arena_scale);
    m_world = std::make_unique<CollisionWorld>(m_layout);
}

PlayerId Simulation::joinPlayer(std::string_view name) {
    if (m_state.players.size() >= kMaxPlayers) return kNoPlayer;
    uint32_t slot = 0;
    while (std::any_of(m_state.players.begin(), m_state.players.end(),
                       [&](const Player& p) { return p.slot == slot; })) {
        ++slot;
    }
    Player player;
    player.id = m_state.next_player_id++;
    player.slot = slot;
    player.name = cutName(name);
    initPlayerBodies(player);
    spawnPlayer(player);
    m_state.players.push_back(std::move(player));
    return m_state.players.back().id;
}

bool Simulation::leavePlayer(PlayerId id) {
    auto it = std::find_if(m_state.players.begin(), m_state.players.end(),
                           [&](const Player& p) { return p.id == id; });
    if (it == m_state.players.end()) return false;
    m_state.players.erase(it);
    return true;
}

bool Simulation::submitInput(PlayerId id, const PlayerInput& input) {
    Player* player = findMutable(id);
    if (!player) return false;
    if (player->pending.size() >= kMaxPendingInputs) {
        ++player->dropped_inputs;
        return false;
    }
    player->pending.push_back(input);
    return true;
}

void Simulation::spawnPlayer(Player& player) const {
    const auto& spawns = m_layout.spawn_points;
    const glm::vec3 at = spawns.empty() ? glm::vec3(0.0f) : spawns[player.slot % spawns.size()];
    Entity& body = player.avatar;
    body.position = at;
    body.velocity = glm::vec3(0.0f);
    body.yaw = std::atan2(at.x, at.z);  // facing the middle of the courtyard
    body.pitch = 0.0f;
    body.settle();
    player.grounded = true;
    player.in_water = false;
    player.jump_buffer = 0;
    placeLantern(player);
}

void Simulation::tick() {
    for (Player& player : m_state.players) {
        player.avatar.beginTick();
        applyPendingInputs(player);
        movePlayer(player, *m_world, kTickSeconds);
        placeLantern(player);
    }
    ++m_state.tick;
    moveFireflies();
    if (m_state.round.running) collectFireflies();
    advanceRound();
}

void Simulation::scatterFirefly(Firefly& fly, glm::vec3 avoid, bool avoid_point) {
    Rng rng(m_state.rng_state);
    const glm::vec3 margin{kFireflyWander, 0.5f, kFireflyWander};
    const glm::vec3 lo = glm::min(m_layout.firefly_min + margin, m_layout.firefly_max - margin);
    const glm::vec3 hi = glm::max(m_layout.firefly_min + margin, m_layout.firefly_max - margin);
    glm::vec3 anchor{0.0f};
    // A few tries for a centre off the solids and away from the collector; the last
    // try is kept whatever it is, so this always ends.
    for (int attempt = 0; attempt < 8; ++attempt) {
        anchor = {rng.range(lo.x, hi.x), rng.range(lo.y, hi.y), rng.range(lo.z, hi.z)};
        const bool near = avoid_point && glm::length(glm::vec2(anchor.x - avoid.x,
                                                               anchor.z - avoid.z)) < kRespawnAway;
        if (!near && !m_world->sphereOverlaps(anchor, 0.5f)) break;
    }
    fly.anchor = anchor;
    fly.seed = static_cast<uint32_t>(rng.next());
    fly.body.shape = {CollisionShape::Kind::Sphere, kFireflyRadius, 0.0f};
    fly.body.mesh = MeshKind::Firefly;
    m_state.rng_state = rng.state();
}

void Simulation::moveFireflies() {
    for (size_t i = 0; i < m_state.fireflies.size(); ++i) {
        Firefly& fly = m_state.fireflies[i];
        fly.just_respawned = false;
        fly.body.beginTick();
        fly.body.position = fireflyPosition(fly, m_paths[i], m_state.tick, m_layout.firefly_min,
                                            m_layout.firefly_max);
    }
}

void Simulation::collectFireflies() {
    for (size_t i = 0; i < m_state.fireflies.size(); ++i) {
        Firefly& fly = m_state.fireflies[i];
        for (Player& player : m_state.players) {
            const float reach = player.avatar.shape.radius + kFireflyRadius + kPickupSlack;
            if (distance2ToCapsuleAxis(player.avatar, fly.body.position) >= reach * reach) {
                continue;
            }
            ++player.score;
            scatterFirefly(fly, player.avatar.position, true);
            m_paths[i] = fireflyPath(fly.seed);
            fly.body.position = fireflyPosition(fly, m_paths[i], m_state.tick, m_layout.firefly_min,
                                                m_layout.firefly_max);
            fly.body.settle();
            fly.just_respawned = true;
            break;
        }
    }
}

void Simulation::advanceRound() {
    RoundState& round = m_state.round;
    if (round.running) {
        if (round.ticks_left > 0) --round.ticks_left;
        if (round.ticks_left == 0) {
            round.running = false;
            round.intermission_left = m_state.config.intermission_ticks;
        }
    } else if (m_state.config.intermission_ticks > 0 && m_state.config.round_ticks > 0) {
        if (round.intermission_left > 0) --round.intermission_left;
        if (round.intermission_left == 0) startRound();
    }
}

void Simulation::startRound() {
    RoundState& round = m_state.round;
    ++round.number;
    round.ticks_left = m_state.config.round_ticks;
    round.running = round.ticks_left > 0;
    round.intermission_left = 0;
    for (Player& player : m_state.players) {
        player.score = 0;
        spawnPlayer(player);
    }
}

Status Simulation::restoreSnapshot(std::span<const uint8_t> bytes) {
    SimulationState restored;
    if (Status status = decodeSnapshot(bytes, restored); !status) return status;
    const bool same_arena = restored.config.seed == m_state.config.seed &&
                            restored.config.arena_scale == m_state.config.arena_scale;
    m_state = std::move(restored);
    if (!same_arena && !m_custom_layout) buildArena();
    for (Player& player : m_state.players) initPlayerBodies(player);
    m_paths.resize(m_state.fireflies.size());
    for (size_t i = 0; i < m_state.fireflies.size(); ++i) {
        m_paths[i] = fireflyPath(m_state.fireflies[i].seed);
    }
    refreshDerived();
    return {};
}

// Everything a snapshot leaves out because it follows from what it keeps.
void Simulation::refreshDerived() {
    for (Player& player : m_state.players) placeLantern(player);
    for (size_t i = 0; i < m_state.fireflies.size(); ++i) {
        Firefly& fly = m_state.fireflies[i];
        fly.body.shape = {CollisionShape::Kind::Sphere, kFireflyRadius, 0.0f};
        fly.body.mesh = MeshKind::Firefly;
        const uint64_t t = m_state.tick;
        fly.body.position =
            fireflyPosition(fly, m_paths[i], t, m_layout.firefly_min, m_layout.firefly_max);
        fly.body.prev_position = (fly.just_respawned || t == 0)
                                     ? fly.body.position
                                     : fireflyPosition(fly, m_paths[i], t - 1, m_layout.firefly_min,
                                                       m_layout.firefly_max);
    }
}

Player* Simulation::findMutable(PlayerId id) {
    return findIn(m_state.players, id);
}

const Player* Simulation::findPlayer(PlayerId id) const {
    return findIn(m_state.players, id);
}

uint32_t Simulation::lastAppliedSequence(PlayerId id) const {
    const Player* p = findPlayer(id);
    return p ? p->last_sequence : 0;
}

std::optional<glm::vec3> Simulation::nearestFirefly(glm::vec3 from) const {
    std::optional<glm::vec3> best;
    float best_d2 = 0.0f;
    for (const Firefly& fly : m_state.fireflies) {
        const glm::vec3 d = fly.body.position - from;
        const float d2 = glm::dot(d, d);
        if (!best || d2 < best_d2) best = fly.body.position, best_d2 = d2;
    }
    return best;
}

void Simulation::setCameraMode(PlayerId id, CameraMode mode) {
    if (Player* p = findMutable(id)) p->camera = mode;
}

bool Simulation::placePlayer(PlayerId id, glm::vec3 feet, float yaw, float pitch) {
    Player* p = findMutable(id);
    if (!p) return false;
    p->avatar.position = feet;
    p->avatar.velocity = glm::vec3(0.0f);
    p->avatar.yaw = yaw;
    p->avatar.pitch = pitch;
    p->avatar.settle();
    placeLantern(*p);
    return true;
}

bool Simulation::setScore(PlayerId id, uint32_t score) {
    Player* p = findMutable(id);
    if (!p) return false;
    p->score = score;
    return true;
}

}  // namespace lantern::game
