// Player: one participant: their avatar, their lantern, score, camera choice and the
// input they have sent. Contract: plain data owned by the Simulation's state (one per
// joined player, ordered by id); only the simulation's thread touches it. Everything
// except `pending` and `dropped_inputs` is game state: snapshotted and hashed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "Entity.h"
#include "Input.h"

namespace lantern::game {

enum class CameraMode : uint8_t { ThirdPerson = 0, FirstPerson = 1 };

// The held part of the last applied input: what the player keeps doing until a newer
// sample says otherwise (a lost packet does not stop a running player).
struct HeldControls {
    float move_x = 0.0f;
    float move_y = 0.0f;
    bool jump = false;
    bool boost = false;
    bool interact = false;
};

struct Player {
    PlayerId id = kNoPlayer;
    uint32_t slot = 0;  // smallest free number at join: colour, spawn point, "P<slot+1>"
    std::string name;
    Entity avatar;   // capsule; position is the feet
    Entity lantern;  // follows the avatar's hand; derived from it each tick
    uint32_t score = 0;
    uint32_t last_sequence = 0;  // the newest input applied; frames report it
    HeldControls held;
    uint8_t jump_buffer = 0;  // ticks a jump press keeps waiting for the ground
    bool grounded = false;
    bool in_water = false;
    CameraMode camera = CameraMode::ThirdPerson;

    // Transient, not state: samples waiting for the next tick, and how many were
    // refused (queue full) or dropped (stale or duplicate sequence).
    std::vector<PlayerInput> pending;
    uint32_t dropped_inputs = 0;
};

inline constexpr uint32_t kMaxPlayers = 16;
inline constexpr uint32_t kMaxPlayerName = 32;      // bytes; longer names are cut
inline constexpr uint32_t kMaxPendingInputs = 256;  // per player per tick

class CollisionWorld;

// Gives the avatar its shape, mesh and lantern: the parts that are constants, not state.
void initPlayerBodies(Player& player);
// Puts the lantern in the avatar's hand (current and previous pose).
void placeLantern(Player& player);
// Applies every pending input in sequence order (look, presses, held controls), drops
// stale and duplicate ones, and clears the queue.
void applyPendingInputs(Player& player);
// One fixed step of walking, jumping, gravity and collision.
void movePlayer(Player& player, const CollisionWorld& world, float dt);

}  // namespace lantern::game
