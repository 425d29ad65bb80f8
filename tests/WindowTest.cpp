// A real window and swapchain under Xvfb (Debian's xvfb): the windowed play loop
// presents split-screen frames, follows a resize, and ends cleanly when the window
// is closed. Xvfb must be installed (tools/lantern.sh setup does it): without it
// these tests fail, they do not skip.
#include <doctest/doctest.h>

#include "XvfbServer.h"

#include <SDL.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "GpuTestUtil.h"
#include "session/WindowedPlay.h"
#include "vk/Device.h"

using namespace lantern;

namespace {

session::PlayOptions windowOptions(uint32_t players) {
    session::PlayOptions o;
    o.host.local_players = players;
    o.host.bots = true;
    o.host.content_dir = test::defaultScene().parent_path();
    o.host.device.validation = true;
    o.host.device.quiet = true;
    o.size = {320, 180};
    o.host.max_view_width = 640;
    o.host.max_view_height = 360;
    return o;
}

}  // namespace

// Real processes with timing assertions: ctest runs these alone (tests/README.md).
TEST_SUITE_BEGIN("multiprocess");

TEST_CASE("lantern play in a window under Xvfb presents split-screen frames") {
    test::XvfbServer x;
    REQUIRE_MESSAGE(x.ready(),
                    "Xvfb did not start (install Debian's xvfb: tools/lantern.sh setup)");
    const auto run =
        test::runProgram("DISPLAY=" + x.display() + " " + test::lanternProgram() +
                         " play --local-players 2 --bot --frames 8 --size 320x180 --validation");
    CHECK_MESSAGE(run.exit_code == 0, run.output);
    CHECK(run.output.find("8 frames in a window, 2 local players") != std::string::npos);
    CHECK(run.output.find("validation error") == std::string::npos);
}

TEST_CASE("the play window follows a resize and closes cleanly") {
    test::XvfbServer x;
    REQUIRE_MESSAGE(x.ready(),
                    "Xvfb did not start (install Debian's xvfb: tools/lantern.sh setup)");
    setenv("DISPLAY", x.display().c_str(), 1);
    REQUIRE(SDL_Init(SDL_INIT_VIDEO | SDL_INIT_GAMECONTROLLER) == 0);
    {
        auto play = session::WindowedPlay::create(windowOptions(2));
        REQUIRE_MESSAGE(play.ok(), (play.ok() ? "" : play.error()));
        auto& p = **play;
        for (int i = 0; i < 3; ++i) {
            p.pollEvents();
            CHECK(p.step(1.0 / 60.0));
        }
        CHECK(p.swapchain().extent().width == 320);
        SDL_SetWindowSize(p.window().handle(), 400, 200);
        bool followed = false;
        for (int i = 0; i < 40 && !followed; ++i) {
            p.pollEvents();
            p.step(1.0 / 60.0);
            followed = p.swapchain().extent().width == 400 && p.swapchain().extent().height == 200;
            if (!followed) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        CHECK(followed);
        CHECK(p.step(1.0 / 60.0));  // draws at the new size
        SDL_Event close{};
        close.type = SDL_WINDOWEVENT;
        close.window.event = SDL_WINDOWEVENT_CLOSE;
        close.window.windowID = p.window().id();
        SDL_PushEvent(&close);
        p.pollEvents();
        CHECK_FALSE(p.running());
        p.finish();
        REQUIRE(p.lastFrame().images.size() == 2);
        CHECK(p.lastFrame().images[0].width == 200);  // half of the resized window
        CHECK(p.host().session().device().validationMessageCount() == 0);
    }
    SDL_Quit();
    unsetenv("DISPLAY");
}

TEST_SUITE_END();
