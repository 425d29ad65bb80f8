// InputRouter: turns SDL2 input events into one InputState per local player (up to 4
// players sharing this machine's window in split-screen).
// Contract: main thread only; SDL's event queue and game controller API are
// main-thread APIs, and the router is fed from the event loop. The caller initialises
// SDL (SDL_INIT_EVENTS, plus SDL_INIT_GAMECONTROLLER for controllers) and owns
// relative mouse mode. The router owns the SDL_GameController handles it opens and
// closes them in its destructor, so it must be destroyed before SDL_Quit() or
// SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER). Not copyable or movable.
//
// Seats: player 0 always has the keyboard and mouse. Controllers are seated in the
// order they are opened, in players 1..N-1 first; only when all of those have one
// does player 0 get a controller as well (merged with the keyboard), so a single
// local player can also play with a pad. Controllers beyond the seats stay open and
// unseated and take the first seat that frees up. A removed controller's player goes
// neutral at once, and the next controller to arrive (or a waiting one) takes its seat.
// Events for devices the router does not know are ignored.
//
// Conventions: move_y > 0 is forward, move_x > 0 is right, both in -1..1 with the
// stick's dead zone removed. look_x > 0 turns right, look_y > 0 looks up, in radians
// accumulated since the last take(): the mouse adds per event, a right stick adds
// rate * dt in update(dt).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <SDL2/SDL.h>

namespace lantern::platform {

struct InputState {
    float move_x = 0, move_y = 0;  // -1..1, y forward
    float look_x = 0, look_y = 0;  // radians accumulated since the last take()
    bool jump = false, boost = false, interact = false;
    uint32_t sequence = 0;                 // bumps on every change
    bool jump_pressed_since_take = false;  // a press that was released before take() still counts
    bool interact_pressed_since_take = false;  // same for interact, a tap between ticks
};

constexpr uint32_t kMaxLocalPlayers = 4;
// Mouse: radians per pixel of relative motion.
constexpr float kMouseLookRadiansPerPixel = 0.0025f;
// Right stick at full deflection, radians per second.
constexpr float kStickLookRadiansPerSecond = 3.0f;
// Share of a stick's travel, from the centre, that reads as zero (worn sticks drift).
constexpr float kStickDeadZone = 0.2f;

class InputRouter {
public:
    // local_players is clamped to 1..kMaxLocalPlayers.
    explicit InputRouter(uint32_t local_players);
    ~InputRouter();
    InputRouter(const InputRouter&) = delete;
    InputRouter& operator=(const InputRouter&) = delete;

    // Keyboard, mouse motion, window focus loss and controller added / removed / axis /
    // button events; anything else is ignored.
    void handle(const SDL_Event& event);
    // Integrates held right sticks into look (rate * dt). Call once per frame.
    void update(float dt);
    // The player's state; clears the look deltas and the *_pressed_since_take flags.
    // A player index out of range gets a neutral state.
    InputState take(uint32_t player);

    uint32_t localPlayers() const { return m_local_players; }
    // Open controllers, seated or waiting.
    uint32_t controllersConnected() const { return static_cast<uint32_t>(m_controllers.size()); }
    // The player a controller (by joystick instance id) drives; -1 when unknown or unseated.
    int controllerSeat(SDL_JoystickID id) const;

private:
    struct Controller {
        SDL_GameController* handle = nullptr;
        SDL_JoystickID id = -1;
        int seat = -1;
        float left_x = 0, left_y = 0, right_x = 0, right_y = 0;  // raw, -1..1, y down
        bool jump = false, boost_b = false, boost_shoulder = false, interact = false;
    };
    void onKey(const SDL_KeyboardEvent& key);
    void onControllerAdded(int device_index);
    void onControllerRemoved(SDL_JoystickID id);
    void onControllerAxis(const SDL_ControllerAxisEvent& axis);
    void onControllerButton(const SDL_ControllerButtonEvent& button);
    Controller* findController(SDL_JoystickID id);
    const Controller* seatedController(uint32_t player) const;
    int firstFreeSeat() const;
    // Rebuilds the player's held state (move, buttons) from its devices; records new
    // presses and bumps the sequence if anything changed.
    void refresh(uint32_t player);
    void addLook(uint32_t player, float dx, float dy);

    uint32_t m_local_players;
    // By scancode, so WASD sits under the same fingers on every layout, and each key of
    // a pair (W and Up) is tracked on its own.
    std::array<bool, SDL_NUM_SCANCODES> m_keys_down{};
    std::vector<Controller> m_controllers;  // in the order they were opened
    std::array<InputState, kMaxLocalPlayers> m_states{};
};

}  // namespace lantern::platform
