#include "platform/InputRouter.h"

#include <algorithm>
#include <cmath>

namespace lantern::platform {
namespace {

struct Vec2 {
    float x = 0, y = 0;
};

float axisValue(int16_t raw) {
    return std::max(-1.0f, static_cast<float>(raw) / 32767.0f);
}

// Radial dead zone, rescaled so output still spans 0..1 past the zone and a stick
// pushed a little beyond it starts gently instead of jumping to 0.2.
Vec2 applyDeadZone(float x, float y) {
    const float magnitude = std::sqrt(x * x + y * y);
    if (magnitude <= kStickDeadZone) return {};
    const float scaled = std::min(1.0f, (magnitude - kStickDeadZone) / (1.0f - kStickDeadZone));
    return {x / magnitude * scaled, y / magnitude * scaled};
}

// Keyboard diagonals and keyboard + stick sums must not move faster than a full stick.
Vec2 clampLength(Vec2 v) {
    const float length = std::sqrt(v.x * v.x + v.y * v.y);
    if (length <= 1.0f) return v;
    return {v.x / length, v.y / length};
}

}  // namespace

InputRouter::InputRouter(uint32_t local_players)
    : m_local_players(std::clamp<uint32_t>(local_players, 1, kMaxLocalPlayers)) {}

InputRouter::~InputRouter() {
    for (Controller& controller : m_controllers) SDL_GameControllerClose(controller.handle);
}

void InputRouter::handle(const SDL_Event& event) {
    switch (event.type) {
        case SDL_KEYDOWN:
        case SDL_KEYUP:
            onKey(event.key);
            break;
        case SDL_MOUSEMOTION:
            // Touches also arrive as synthetic mouse motion; they are not a mouse.
            if (event.motion.which == SDL_TOUCH_MOUSEID) break;
            addLook(0, static_cast<float>(event.motion.xrel) * kMouseLookRadiansPerPixel,
                    -static_cast<float>(event.motion.yrel) * kMouseLookRadiansPerPixel);
            break;
        case SDL_WINDOWEVENT:
            // Key-up events go to the window that has focus; without this a key held
            // while alt-tabbing away would stay down for good.
            if (event.window.event == SDL_WINDOWEVENT_FOCUS_LOST) {
                m_keys_down.fill(false);
                refresh(0);
            }
            break;
        case SDL_CONTROLLERDEVICEADDED:
            onControllerAdded(event.cdevice.which);
            break;
        case SDL_CONTROLLERDEVICEREMOVED:
            onControllerRemoved(event.cdevice.which);
            break;
        case SDL_CONTROLLERAXISMOTION:
            onControllerAxis(event.caxis);
            break;
        case SDL_CONTROLLERBUTTONDOWN:
        case SDL_CONTROLLERBUTTONUP:
            onControllerButton(event.cbutton);
            break;
        default:
            break;
    }
}

void InputRouter::update(float dt) {
    if (!(dt > 0.0f) || !std::isfinite(dt)) return;
    const float step = kStickLookRadiansPerSecond * dt;
    for (const Controller& controller : m_controllers) {
        if (controller.seat < 0) continue;
        const Vec2 look = applyDeadZone(controller.right_x, controller.right_y);
        addLook(static_cast<uint32_t>(controller.seat), look.x * step, -look.y * step);
    }
}

InputState InputRouter::take(uint32_t player) {
    if (player >= m_local_players) return {};
    InputState& state = m_states[player];
    const InputState out = state;
    state.look_x = 0;
    state.look_y = 0;
    state.jump_pressed_since_take = false;
    state.interact_pressed_since_take = false;
    return out;
}

int InputRouter::controllerSeat(SDL_JoystickID id) const {
    for (const Controller& controller : m_controllers) {
        if (controller.id == id) return controller.seat;
    }
    return -1;
}

void InputRouter::onKey(const SDL_KeyboardEvent& key) {
    // Auto-repeat says nothing new about a held key.
    if (key.repeat != 0) return;
    const SDL_Scancode code = key.keysym.scancode;
    if (code < 0 || code >= SDL_NUM_SCANCODES) return;
    m_keys_down[static_cast<size_t>(code)] = key.state == SDL_PRESSED;
    refresh(0);
}

void InputRouter::onControllerAdded(int device_index) {
    // SDL reports controllers present at start-up as added too; one open per device.
    if (findController(SDL_JoystickGetDeviceInstanceID(device_index)) != nullptr) return;
    SDL_GameController* handle = SDL_GameControllerOpen(device_index);
    if (handle == nullptr) return;
    Controller controller;
    controller.handle = handle;
    controller.id = SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(handle));
    controller.seat = firstFreeSeat();
    // A stick already held when the pad is plugged in sends no motion until it moves.
    controller.left_x = axisValue(SDL_GameControllerGetAxis(handle, SDL_CONTROLLER_AXIS_LEFTX));
    controller.left_y = axisValue(SDL_GameControllerGetAxis(handle, SDL_CONTROLLER_AXIS_LEFTY));
    controller.right_x = axisValue(SDL_GameControllerGetAxis(handle, SDL_CONTROLLER_AXIS_RIGHTX));
    controller.right_y = axisValue(SDL_GameControllerGetAxis(handle, SDL_CONTROLLER_AXIS_RIGHTY));
    m_controllers.push_back(controller);
    if (controller.seat >= 0) refresh(static_cast<uint32_t>(controller.seat));
}

void InputRouter::onControllerRemoved(SDL_JoystickID id) {
    const auto it = std::find_if(m_controllers.begin(), m_controllers.end(),
                                 [id](const Controller& c) { return c.id == id; });
    if (it == m_controllers.end()) return;
    const int seat = it->seat;
    SDL_GameControllerClose(it->handle);
    m_controllers.erase(it);
    if (seat < 0) return;
    // The longest-waiting unseated controller, if any, takes the freed seat.
    for (Controller& controller : m_controllers) {
        if (controller.seat < 0) {
            controller.seat = seat;
            break;
        }
    }
    refresh(static_cast<uint32_t>(seat));
}

void InputRouter::onControllerAxis(const SDL_ControllerAxisEvent& axis) {
    Controller* controller = findController(axis.which);
    if (controller == nullptr) return;
    const float value = axisValue(axis.value);
    switch (axis.axis) {
        case SDL_CONTROLLER_AXIS_LEFTX:
            controller->left_x = value;
            break;
        case SDL_CONTROLLER_AXIS_LEFTY:
            controller->left_y = value;
            break;
        case SDL_CONTROLLER_AXIS_RIGHTX:
            controller->right_x = value;
            break;
        case SDL_CONTROLLER_AXIS_RIGHTY:
            controller->right_y = value;
            break;
        default:
            return;  // triggers are unused
    }
    if (controller->seat >= 0) refresh(static_cast<uint32_t>(controller->seat));
}

void InputRouter::onControllerButton(const SDL_ControllerButtonEvent& button) {
    Controller* controller = findController(button.which);
    if (controller == nullptr) return;
    const bool down = button.state == SDL_PRESSED;
    switch (button.button) {
        case SDL_CONTROLLER_BUTTON_A:
            controller->jump = down;
            break;
        case SDL_CONTROLLER_BUTTON_B:
            controller->boost_b = down;
            break;
        case SDL_CONTROLLER_BUTTON_RIGHTSHOULDER:
            controller->boost_shoulder = down;
            break;
        case SDL_CONTROLLER_BUTTON_X:
            controller->interact = down;
            break;
        default:
            return;
    }
    if (controller->seat >= 0) refresh(static_cast<uint32_t>(controller->seat));
}

InputRouter::Controller* InputRouter::findController(SDL_JoystickID id) {
    for (Controller& controller : m_controllers) {
        if (controller.id == id) return &controller;
    }
    return nullptr;
}

const InputRouter::Controller* InputRouter::seatedController(uint32_t player) const {
    for (const Controller& controller : m_controllers) {
        if (controller.seat == static_cast<int>(player)) return &controller;
    }
    return nullptr;
}

int InputRouter::firstFreeSeat() const {
    // Players 1..N-1 first: player 0 already has the keyboard.
    for (uint32_t seat = 1; seat < m_local_players; ++seat) {
        if (seatedController(seat) == nullptr) return static_cast<int>(seat);
    }
    return seatedController(0) == nullptr ? 0 : -1;
}

void InputRouter::refresh(uint32_t player) {
    if (player >= m_local_players) return;
    Vec2 move;
    bool jump = false, boost = false, interact = false;
    if (player == 0) {
        const auto down = [this](SDL_Scancode code) { return m_keys_down[code]; };
        move.x += (down(SDL_SCANCODE_D) || down(SDL_SCANCODE_RIGHT)) ? 1.0f : 0.0f;
        move.x -= (down(SDL_SCANCODE_A) || down(SDL_SCANCODE_LEFT)) ? 1.0f : 0.0f;
        move.y += (down(SDL_SCANCODE_W) || down(SDL_SCANCODE_UP)) ? 1.0f : 0.0f;
        move.y -= (down(SDL_SCANCODE_S) || down(SDL_SCANCODE_DOWN)) ? 1.0f : 0.0f;
        jump = down(SDL_SCANCODE_SPACE);
        boost = down(SDL_SCANCODE_LSHIFT) || down(SDL_SCANCODE_RSHIFT);
        interact = down(SDL_SCANCODE_E);
    }
    if (const Controller* controller = seatedController(player)) {
        const Vec2 stick = applyDeadZone(controller->left_x, controller->left_y);
        move.x += stick.x;
        move.y -= stick.y;  // SDL's y axis points down (stick pulled back)
        jump = jump || controller->jump;
        boost = boost || controller->boost_b || controller->boost_shoulder;
        interact = interact || controller->interact;
    }
    move = clampLength(move);

    InputState& state = m_states[player];
    const bool changed = state.move_x != move.x || state.move_y != move.y || state.jump != jump ||
                         state.boost != boost || state.interact != interact;
    if (!changed) return;
    if (jump && !state.jump) state.jump_pressed_since_take = true;
    if (interact && !state.interact) state.interact_pressed_since_take = true;
    state.move_x = move.x;
    state.move_y = move.y;
    state.jump = jump;
    state.boost = boost;
    state.interact = interact;
    ++state.sequence;
}

void InputRouter::addLook(uint32_t player, float dx, float dy) {
    if (player >= m_local_players || (dx == 0.0f && dy == 0.0f)) return;
    InputState& state = m_states[player];
    state.look_x += dx;
    state.look_y += dy;
    ++state.sequence;
}

}  // namespace lantern::platform
