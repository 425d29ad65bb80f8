// `lantern play --local-players N`: split-screen on one machine. Windowed: an SDL2
// window, keyboard + mouse for player 1, game controllers (hot-plug) for the others.
// --headless: offscreen with a fixed 1/60 s step, for tests and screenshots.
#include <SDL.h>

#include <chrono>
#include <cstdio>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/Play.h"
#include "app/RenderOptions.h"
#include "platform/InputRouter.h"
#include "platform/Window.h"
#include "vk/Swapchain.h"

namespace lantern::app {

namespace {

Result<PlayOptions> parsePlay(Args& args) {
    PlayOptions o;
    RenderSessionDesc session;
    if (auto r = parseSessionFlags(args, session); !r) return makeError(r.error());
    o.host.device = session.device;
    o.host.renderer = session.renderer;
    o.host.content_dir = std::filesystem::path(session.scene).parent_path();
    auto players = args.number("--local-players", 1, 1, 4);
    if (!players) return makeError(players.error());
    o.host.local_players = *players;
    o.headless = args.flag("--headless");
    o.host.bots = args.flag("--bot");
    auto seed = args.number("--seed", 1, 0, UINT32_MAX);
    if (!seed) return makeError(seed.error());
    o.host.bot_seed = *seed;
    auto frames = args.number("--frames", 0, 0, 1000000);
    if (!frames) return makeError(frames.error());
    o.frames = *frames;
    if (auto size = args.value("--size")) {
        auto parsed = parseSize(*size, "--size");
        if (!parsed) return makeError(parsed.error());
        o.size = *parsed;
    }
    o.screenshot = args.value("--screenshot").value_or("");
    o.host.telemetry_dir = args.value("--telemetry-dir").value_or("");
    if (auto done = args.finish(); !done) return makeError(done.error());
    if (o.headless && o.frames == 0) o.frames = 60;
    o.host.max_view_width = o.size.width;
    o.host.max_view_height = o.size.height;
    return o;
}

}  // namespace

game::PlayerInput toPlayerInput(const platform::InputState& s) {
    game::PlayerInput in;
    in.sequence = s.sequence;
    in.move_x = s.move_x;
    in.move_y = s.move_y;
    in.look_x = s.look_x;
    in.look_y = s.look_y;
    in.jump = s.jump || s.jump_pressed_since_take;
    in.boost = s.boost;
    in.interact = s.interact || s.interact_pressed_since_take;
    return in;
}

int writeScreenshot(const PlayOptions& o, const render::CompletedFrame& last,
                    std::span<const ViewRect> rects) {
    if (o.screenshot.empty()) return 0;
    const Image8 image = composeViews(last, rects, o.size.width, o.size.height);
    if (auto r = writePng(o.screenshot, image); !r) {
        std::fprintf(stderr, "lantern play: %s\n", r.error().c_str());
        return 1;
    }
    std::printf("wrote %s (%ux%u)\n", o.screenshot.c_str(), o.size.width, o.size.height);
    return 0;
}

void keepFrame(render::CompletedFrame& last, const render::CompletedFrame& frame,
               std::vector<std::vector<uint8_t>>& storage) {
    last.frame = frame.frame;
    last.timings = frame.timings;
    last.images = frame.images;
    storage.resize(frame.images.size());
    for (size_t i = 0; i < frame.images.size(); ++i) {
        const auto& v = frame.images[i];
        storage[i].assign(v.rgba, v.rgba + size_t(v.width) * v.height * 4);
        last.images[i].rgba = storage[i].data();
    }
}

namespace {

int playHeadless(const PlayOptions& o) {
    auto host = GameHost::create(o.host);
    if (!host) {
        std::fprintf(stderr, "lantern play: %s\n", host.error().c_str());
        return 1;
    }
    const auto rects = splitLayout(o.host.local_players, o.size.width, o.size.height);
    render::CompletedFrame last;
    std::vector<std::vector<uint8_t>> storage;
    auto keep = [&](const render::CompletedFrame& f) { keepFrame(last, f, storage); };
    for (uint32_t f = 0; f < o.frames; ++f) (*host)->frame(1.0 / 60.0, rects, nullptr, keep);
    (*host)->finish(keep);
    if (!(*host)->telemetryPath().empty()) {
        std::printf("telemetry: %s\n", (*host)->telemetryPath().c_str());
    }
    const auto& hud = (*host)->lastDescription().hud;
    std::printf("lantern play: %u frames headless, %u local players, tick %llu\n", o.frames,
                o.host.local_players, (unsigned long long)(*host)->simulation().tickCount());
    for (const auto& line : hud) std::printf("  %s\n", line.text.c_str());
    if (int rc = writeScreenshot(o, last, rects); rc != 0) return rc;
    return (*host)->session().device().validationErrorCount() > 0 ? 3 : 0;
}

}  // namespace

int playCommand(int argc, char** argv) {
    Args args(argc, argv, 2);
    auto options = parsePlay(args);
    if (!options) {
        std::fprintf(stderr, "lantern play: %s\n", options.error().c_str());
        return 2;
    }
    return options->headless ? playHeadless(*options) : playWindowed(*options);
}

}  // namespace lantern::app
