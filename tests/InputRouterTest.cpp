// InputRouter: keyboard and mouse for player 0, SDL virtual game controllers for the
// other seats, hot-plug. Runs headless: SDL's dummy video driver, no window, and
// virtual joysticks instead of real pads.
#include <doctest/doctest.h>

#include "platform/InputRouter.h"

using namespace lantern::platform;

namespace {

// SDL init and quit per test case so no controller or queued event leaks between cases.
// Declare the InputRouter after this, so it closes its controllers before SDL_Quit.
struct SdlSession {
    SdlSession() {
        SDL_SetHint(SDL_HINT_VIDEODRIVER, "dummy");
        // There is no window, so no focus; let controller events through regardless.
        SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
        const int rc = SDL_Init(SDL_INIT_EVENTS | SDL_INIT_JOYSTICK | SDL_INIT_GAMECONTROLLER);
        INFO("SDL_Init: ", SDL_GetError());
        REQUIRE(rc == 0);
    }
    ~SdlSession() { SDL_Quit(); }
    SdlSession(const SdlSession&) = delete;
    SdlSession& operator=(const SdlSession&) = delete;
};

// Runs SDL's event pump (which updates joysticks) and hands every event to the router.
void pump(InputRouter& router) {
    SDL_JoystickUpdate();
    SDL_Event event;
    while (SDL_PollEvent(&event)) router.handle(event);
}

void pushKey(SDL_Scancode code, bool down) {
    SDL_Event event{};
    event.type = down ? SDL_KEYDOWN : SDL_KEYUP;
    event.key.state = down ? SDL_PRESSED : SDL_RELEASED;
    event.key.keysym.scancode = code;
    REQUIRE(SDL_PushEvent(&event) == 1);
}

void pushMouseMotion(int dx, int dy) {
    SDL_Event event{};
    event.type = SDL_MOUSEMOTION;
    event.motion.xrel = dx;
    event.motion.yrel = dy;
    REQUIRE(SDL_PushEvent(&event) == 1);
}

// A virtual game controller: 6 axes and 15 buttons in SDL_GameControllerAxis /
// SDL_GameControllerButton order, so SDL maps it one to one.
struct VirtualPad {
    SDL_Joystick* joystick = nullptr;
    SDL_JoystickID id = -1;

    static VirtualPad attach() {
        const int index =
            SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX,
                                      SDL_CONTROLLER_BUTTON_MAX, 0);
        INFO("SDL_JoystickAttachVirtual: ", SDL_GetError());
        REQUIRE(index >= 0);
        REQUIRE(SDL_IsGameController(index));
        VirtualPad pad;
        pad.joystick = SDL_JoystickOpen(index);
        REQUIRE(pad.joystick != nullptr);
        pad.id = SDL_JoystickInstanceID(pad.joystick);
        return pad;
    }
    void axis(SDL_GameControllerAxis a, int16_t value) const {
        REQUIRE(SDL_JoystickSetVirtualAxis(joystick, a, value) == 0);
    }
    void button(SDL_GameControllerButton b, bool down) const {
        REQUIRE(SDL_JoystickSetVirtualButton(joystick, b, down ? SDL_PRESSED : SDL_RELEASED) == 0);
    }
    void detach() {
        // Device indices shift as devices come and go; find this one's index now.
        for (int i = 0; i < SDL_NumJoysticks(); ++i) {
            if (SDL_JoystickGetDeviceInstanceID(i) == id) {
                REQUIRE(SDL_JoystickDetachVirtual(i) == 0);
                break;
            }
        }
        SDL_JoystickClose(joystick);
        joystick = nullptr;
    }
};

bool neutral(const InputState& s) {
    return s.move_x == 0 && s.move_y == 0 && s.look_x == 0 && s.look_y == 0 && !s.jump &&
           !s.boost && !s.interact && !s.jump_pressed_since_take;
}

}  // namespace

TEST_CASE("InputRouter: keyboard moves player 0, diagonals are clamped, keys are by scancode") {
    SdlSession sdl;
    InputRouter router(2);
    pushKey(SDL_SCANCODE_W, true);
    pump(router);
    InputState s = router.take(0);
    CHECK(s.move_y == 1.0f);
    CHECK(s.move_x == 0.0f);
    CHECK(s.sequence == 1);
    CHECK(neutral(router.take(1)));

    pushKey(SDL_SCANCODE_D, true);
    pushKey(SDL_SCANCODE_LSHIFT, true);
    pushKey(SDL_SCANCODE_E, true);
    pump(router);
    s = router.take(0);
    CHECK(s.move_x == doctest::Approx(0.70710678));
    CHECK(s.move_y == doctest::Approx(0.70710678));
    CHECK(s.boost);
    CHECK(s.interact);
    CHECK(s.interact_pressed_since_take);
    CHECK(s.sequence == 4);

    // W and Up are separate keys: releasing one while the other is held keeps moving.
    pushKey(SDL_SCANCODE_UP, true);
    pushKey(SDL_SCANCODE_W, false);
    pushKey(SDL_SCANCODE_D, false);
    pushKey(SDL_SCANCODE_LEFT, true);
    pump(router);
    s = router.take(0);
    CHECK(s.move_y == doctest::Approx(0.70710678));
    CHECK(s.move_x == doctest::Approx(-0.70710678));
    CHECK_FALSE(s.interact_pressed_since_take);  // still held, not pressed again

    // Losing window focus releases every key: no key stays stuck down.
    SDL_Event focus{};
    focus.type = SDL_WINDOWEVENT;
    focus.window.event = SDL_WINDOWEVENT_FOCUS_LOST;
    router.handle(focus);
    CHECK(neutral(router.take(0)));
}

TEST_CASE("InputRouter: a Space press released before take() still reports the jump") {
    SdlSession sdl;
    InputRouter router(1);
    pushKey(SDL_SCANCODE_SPACE, true);
    pushKey(SDL_SCANCODE_SPACE, false);
    pump(router);
    const InputState s = router.take(0);
    CHECK_FALSE(s.jump);
    CHECK(s.jump_pressed_since_take);
    CHECK(s.sequence == 2);
    // take() cleared it; a repeat of the held key is not a new press.
    CHECK_FALSE(router.take(0).jump_pressed_since_take);
    SDL_Event repeat{};
    repeat.type = SDL_KEYDOWN;
    repeat.key.state = SDL_PRESSED;
    repeat.key.repeat = 1;
    repeat.key.keysym.scancode = SDL_SCANCODE_SPACE;
    router.handle(repeat);
    CHECK_FALSE(router.take(0).jump_pressed_since_take);
}

TEST_CASE("InputRouter: mouse motion accumulates look for player 0 until take()") {
    SdlSession sdl;
    InputRouter router(2);
    pushMouseMotion(10, -4);
    pushMouseMotion(30, 0);
    pump(router);
    InputState s = router.take(0);
    CHECK(s.look_x == doctest::Approx(40 * kMouseLookRadiansPerPixel));
    CHECK(s.look_y == doctest::Approx(4 * kMouseLookRadiansPerPixel));  // mouse up looks up
    s = router.take(0);
    CHECK(s.look_x == 0.0f);
    CHECK(s.look_y == 0.0f);
    CHECK(s.sequence == 2);  // take() is not a change
    CHECK(neutral(router.take(1)));
}

TEST_CASE("InputRouter: a virtual controller is seated for player 1 and drives only player 1") {
    SdlSession sdl;
    InputRouter router(2);
    VirtualPad pad = VirtualPad::attach();
    pump(router);
    REQUIRE(router.controllersConnected() == 1);
    CHECK(router.controllerSeat(pad.id) == 1);

    pad.axis(SDL_CONTROLLER_AXIS_LEFTX, 32767);
    pad.axis(SDL_CONTROLLER_AXIS_LEFTY, -32768);  // pushed forward
    pad.axis(SDL_CONTROLLER_AXIS_RIGHTX, 32767);
    pad.button(SDL_CONTROLLER_BUTTON_A, true);
    pad.button(SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, true);
    pump(router);
    router.update(0.5f);
    InputState s = router.take(1);
    CHECK(s.move_x == doctest::Approx(0.70710678));
    CHECK(s.move_y == doctest::Approx(0.70710678));
    CHECK(s.look_x == doctest::Approx(0.5f * kStickLookRadiansPerSecond));
    CHECK(s.look_y == 0.0f);
    CHECK(s.jump);
    CHECK(s.jump_pressed_since_take);
    CHECK(s.boost);
    CHECK_FALSE(s.interact);
    CHECK(neutral(router.take(0)));

    // Inside the dead zone the stick reads as centred.
    pad.axis(SDL_CONTROLLER_AXIS_LEFTX, 3000);
    pad.axis(SDL_CONTROLLER_AXIS_LEFTY, -3000);
    pad.axis(SDL_CONTROLLER_AXIS_RIGHTX, 0);
    pump(router);
    router.update(0.5f);
    s = router.take(1);
    CHECK(s.move_x == 0.0f);
    CHECK(s.move_y == 0.0f);
    CHECK(s.look_x == 0.0f);
    CHECK(neutral(router.take(0)));

    // Player 0's keyboard does not reach player 1 either.
    pushKey(SDL_SCANCODE_S, true);
    pump(router);
    CHECK(router.take(0).move_y == -1.0f);
    CHECK(router.take(1).move_y == 0.0f);
    pad.detach();
}

TEST_CASE("InputRouter: unplugging makes the player neutral, a later controller takes the seat") {
    SdlSession sdl;
    InputRouter router(2);
    VirtualPad first = VirtualPad::attach();
    pump(router);
    REQUIRE(router.controllerSeat(first.id) == 1);
    first.axis(SDL_CONTROLLER_AXIS_LEFTY, 32767);
    first.button(SDL_CONTROLLER_BUTTON_B, true);
    pump(router);
    InputState s = router.take(1);
    CHECK(s.move_y == -1.0f);
    CHECK(s.boost);

    const SDL_JoystickID first_id = first.id;
    first.detach();
    pump(router);
    CHECK(router.controllersConnected() == 0);
    CHECK(router.controllerSeat(first_id) == -1);
    router.update(0.5f);
    s = router.take(1);
    CHECK(neutral(s));

    VirtualPad second = VirtualPad::attach();
    pump(router);
    CHECK(router.controllersConnected() == 1);
    CHECK(router.controllerSeat(second.id) == 1);
    second.button(SDL_CONTROLLER_BUTTON_X, true);
    pump(router);
    s = router.take(1);
    CHECK(s.interact);
    CHECK(s.interact_pressed_since_take);
    CHECK(neutral(router.take(0)));
    // The removal alone neutralises: SDL also recentres a detached pad's axes and
    // buttons first, so hand the router a bare REMOVED event to prove it does not rely
    // on that.
    second.axis(SDL_CONTROLLER_AXIS_LEFTX, 32767);
    pump(router);
    REQUIRE(router.take(1).move_x == 1.0f);
    SDL_Event removed{};
    removed.type = SDL_CONTROLLERDEVICEREMOVED;
    removed.cdevice.which = second.id;
    router.handle(removed);
    CHECK(router.controllersConnected() == 0);
    s = router.take(1);
    CHECK(neutral(s));
    CHECK_FALSE(s.interact);
    second.detach();
    pump(router);  // the real removal of a device already forgotten is ignored
    CHECK(router.controllersConnected() == 0);
}

TEST_CASE("InputRouter: seats fill 1..N-1 first, extra pads wait, a single player gets a pad") {
    SdlSession sdl;
    {
        InputRouter router(3);
        VirtualPad a = VirtualPad::attach();
        VirtualPad b = VirtualPad::attach();
        pump(router);
        CHECK(router.controllerSeat(a.id) == 1);
        CHECK(router.controllerSeat(b.id) == 2);
        VirtualPad c = VirtualPad::attach();  // seats 1 and 2 taken: player 0 gets it too
        VirtualPad d = VirtualPad::attach();  // no seat left: waits
        pump(router);
        CHECK(router.controllerSeat(c.id) == 0);
        CHECK(router.controllerSeat(d.id) == -1);
        CHECK(router.controllersConnected() == 4);

        // The waiting pad drives nobody until a seat frees, then takes that seat.
        d.axis(SDL_CONTROLLER_AXIS_LEFTX, 32767);
        pump(router);
        for (uint32_t p = 0; p < 3; ++p) CHECK(router.take(p).move_x == 0.0f);
        a.detach();
        pump(router);
        CHECK(router.controllerSeat(d.id) == 1);
        CHECK(router.take(1).move_x == 1.0f);
        b.detach();
        c.detach();
        d.detach();
        pump(router);
        CHECK(router.controllersConnected() == 0);
    }
    InputRouter solo(1);
    VirtualPad pad = VirtualPad::attach();
    pump(solo);
    CHECK(solo.controllerSeat(pad.id) == 0);
    pad.axis(SDL_CONTROLLER_AXIS_LEFTX, -32768);
    pump(solo);
    CHECK(solo.take(0).move_x == -1.0f);
    pad.detach();
}

TEST_CASE("InputRouter: events for unknown devices and players out of range are ignored") {
    SdlSession sdl;
    InputRouter router(2);
    SDL_Event event{};
    event.type = SDL_CONTROLLERAXISMOTION;
    event.caxis.which = 4242;
    event.caxis.axis = SDL_CONTROLLER_AXIS_LEFTX;
    event.caxis.value = 32767;
    router.handle(event);
    event = {};
    event.type = SDL_CONTROLLERBUTTONDOWN;
    event.cbutton.which = 4242;
    event.cbutton.button = SDL_CONTROLLER_BUTTON_A;
    event.cbutton.state = SDL_PRESSED;
    router.handle(event);
    event = {};
    event.type = SDL_CONTROLLERDEVICEREMOVED;
    event.cdevice.which = 4242;
    router.handle(event);
    CHECK(router.controllersConnected() == 0);
    CHECK(router.controllerSeat(4242) == -1);
    CHECK(neutral(router.take(0)));
    CHECK(neutral(router.take(1)));
    CHECK(neutral(router.take(7)));
    CHECK(InputRouter(0).localPlayers() == 1);
    CHECK(InputRouter(9).localPlayers() == kMaxLocalPlayers);
}
