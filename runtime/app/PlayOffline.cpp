// `lantern play` without a session (--frames without --discovery): the game on this
// machine alone, no network at all, exactly as before discovery existed: headless with a
// fixed 1/60 s step (deterministic, for tests and screenshots) or in a window.
#include <SDL.h>

#include <cstdio>

#include "app/PlayOffline.h"
#include "session/Play.h"
#include "session/WindowedPlay.h"
#include "vk/Device.h"

namespace lantern::app {

int playOfflineHeadless(const session::PlayOptions& o) {
    auto host = session::GameHost::create(o.host);
    if (!host) {
        std::fprintf(stderr, "lantern play: %s\n", host.error().c_str());
        return 1;
    }
    const auto rects = session::splitLayout(o.host.local_players, o.size.width, o.size.height);
    render::CompletedFrame last;
    std::vector<std::vector<uint8_t>> storage;
    auto keep = [&](const render::CompletedFrame& f) { session::keepFrame(last, f, storage); };
    for (uint32_t f = 0; f < o.frames; ++f) (*host)->frame(1.0 / 60.0, rects, nullptr, keep);
    (*host)->finish(keep);
    if (!(*host)->telemetryPath().empty()) {
        std::printf("telemetry: %s\n", (*host)->telemetryPath().c_str());
    }
    const auto& hud = (*host)->lastDescription().hud;
    std::printf("lantern play: %u frames headless, %u local players, tick %llu\n", o.frames,
                o.host.local_players, (unsigned long long)(*host)->simulation().tickCount());
    for (const auto& line : hud) std::printf("  %s\n", line.text.c_str());
    if (int rc = session::writeScreenshot(o, last, rects); rc != 0) return rc;
    return (*host)->session().device().validationErrorCount() > 0 ? 3 : 0;
}

int playOfflineWindowed(const session::PlayOptions& o) {
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_GAMECONTROLLER) != 0) {
        std::fprintf(stderr, "lantern play: SDL cannot start video (%s); use --headless\n",
                     SDL_GetError());
        return 1;
    }
    int rc = 0;
    {
        auto play = session::WindowedPlay::create(o);
        if (!play) {
            std::fprintf(stderr, "lantern play: %s\n", play.error().c_str());
            SDL_Quit();
            return 1;
        }
        if (o.host.local_players == 1) SDL_SetRelativeMouseMode(SDL_TRUE);
        auto previous = std::chrono::steady_clock::now();
        uint32_t drawn = 0;
        while ((*play)->running() && (o.frames == 0 || drawn < o.frames)) {
            (*play)->pollEvents();
            const auto now = std::chrono::steady_clock::now();
            const double dt = std::chrono::duration<double>(now - previous).count();
            previous = now;
            if ((*play)->step(dt))
                ++drawn;
            else
                SDL_Delay(16);  // minimised: no busy loop
        }
        (*play)->finish();
        std::printf("lantern play: %u frames in a window, %u local players\n", drawn,
                    o.host.local_players);
        const VkExtent2D extent = (*play)->swapchain().extent();
        const auto rects = session::splitLayout(o.host.local_players, extent.width, extent.height);
        if (!o.screenshot.empty()) {
            session::PlayOptions shot = o;
            shot.size = {extent.width, extent.height};
            rc = session::writeScreenshot(shot, (*play)->lastFrame(), rects);
        }
        if ((*play)->host().session().device().validationErrorCount() > 0) rc = 3;
    }
    SDL_Quit();
    return rc;
}

}  // namespace lantern::app
