// Simulation: the game. A fixed 60 Hz step over players, fireflies and the round;
// players join and leave at any time, their inputs are queued and consumed by the
// next tick in sequence order, and describe() turns the last two ticks into what the
// renderer draws. Contract: owns its state, its arena layout and collision world;
// not thread-safe — one thread (the host's main thread) calls everything, and hands
// the FrameDescription on by value. Time is never read: tick() is one step of
// 1/60 s, and a FixedClock decides how many to run. Deterministic: the same config
// and the same inputs per tick give the same stateHash() on every run of one build.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "ArenaLayout.h"
#include "Collision.h"
#include "FrameDescription.h"
#include "SimulationState.h"
#include "Snapshot.h"

namespace lantern::game {

class Simulation {
public:
    explicit Simulation(const GameConfig& config = {});
    // With an explicit arena instead of makeArenaLayout(seed, scale) (tests, tools). It
    // is kept across restores: a snapshot does not carry the arena.
    Simulation(const GameConfig& config, ArenaLayout layout);

    // A new player with an avatar at a free spawn point, score 0; kNoPlayer when
    // kMaxPlayers are in. Names are cut to kMaxPlayerName bytes. Ids are never reused.
    PlayerId joinPlayer(std::string_view name);
    bool leavePlayer(PlayerId id);

    // Queues one input for the next tick. False (and nothing queued) for an unknown
    // player or a full queue. Stale and duplicate sequences are dropped by the tick.
    bool submitInput(PlayerId id, const PlayerInput& input);

    // One fixed step of kTickSeconds.
    void tick();
    // Scores to zero, the timer to a full round, players back to their spawn points.
    void startRound();

    // alpha in [0, 1]: 0 shows the previous tick, 1 the latest.
    FrameDescription describe(float alpha) const;
    void describe(float alpha, FrameDescription& out) const;

    uint64_t stateHash() const { return hashState(m_state); }
    std::vector<uint8_t> saveSnapshot() const { return encodeSnapshot(m_state); }
    // Replaces the whole game with the snapshot's, or refuses it and changes nothing.
    // Inputs queued before the restore are discarded.
    Status restoreSnapshot(std::span<const uint8_t> bytes);

    const SimulationState& state() const { return m_state; }
    const Player* findPlayer(PlayerId id) const;
    uint32_t lastAppliedSequence(PlayerId id) const;
    const ArenaLayout& layout() const { return m_layout; }
    const CollisionWorld& world() const { return *m_world; }
    uint64_t tickCount() const { return m_state.tick; }

    // For bots and tools: where the nearest firefly is now.
    std::optional<glm::vec3> nearestFirefly(glm::vec3 from) const;
    void setCameraMode(PlayerId id, CameraMode mode);
    // Moves a player (tests, admin tools); the pose is not interpolated from the old one.
    bool placePlayer(PlayerId id, glm::vec3 feet, float yaw, float pitch = 0.0f);
    // Sets a player's score: players who move over from another game (a host that stepped
    // down after a network split healed) keep the score they had there. False if unknown.
    bool setScore(PlayerId id, uint32_t score);

private:
    void init(const GameConfig& config, std::optional<ArenaLayout> layout);
    Player* findMutable(PlayerId id);
    void buildArena();
    void scatterAllFireflies();
    void spawnPlayer(Player& player) const;
    void scatterFirefly(Firefly& fly, glm::vec3 avoid, bool avoid_point);
    void moveFireflies();
    void collectFireflies();
    void advanceRound();
    void refreshDerived();

    SimulationState m_state;
    ArenaLayout m_layout;
    std::unique_ptr<CollisionWorld> m_world;
    std::vector<FireflyPath> m_paths;  // derived from each firefly's seed
    bool m_custom_layout = false;
};

}  // namespace lantern::game
