// `lantern play --local-players N`: split-screen on one machine. Windowed: an SDL2
// window, keyboard + mouse for player 1, game controllers (hot-plug) for the others.
// --headless: offscreen with a fixed 1/60 s step, for tests and screenshots.
#include <SDL.h>

#include <chrono>
#include <cstdio>
#include <optional>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/Play.h"
#include "app/RenderOptions.h"
#include "platform/InputRouter.h"
#include "platform/Window.h"
#include "vk/Swapchain.h"

namespace lantern::app {

namespace {

// The options, or nullopt when --help printed the usage.
Result<std::optional<PlayOptions>> parsePlay(int argc, char** argv) {
    PlayOptions o;
    Args args("play",
              "play [--local-players N] [--bot] [--headless --frames K --screenshot FILE]\n"
              "            [--size WxH] [--seed S] [--telemetry-dir DIR]",
              "Split-screen on this machine: keyboard + mouse for player 1, game controllers\n"
              "(hot-plug) for the others; --headless renders offscreen at a fixed 1/60 s step.");
    SessionFlags flags;
    declareSessionFlags(args, flags);
    std::optional<std::string> size;
    std::string telemetry_dir;
    uint32_t seed = 1;
    args.number("--local-players", o.host.local_players = 1, 1, 4, "players on this screen");
    args.flag("--headless", o.headless, "offscreen, no window (tests, screenshots)");
    args.flag("--bot", o.host.bots, "bots play every player");
    args.number("--seed", seed, 0, UINT32_MAX, "the bots' seed");
    args.number("--frames", o.frames = 0, 0, 1000000,
                "stop after K frames, 0: never (headless: 60)");
    args.value("--size", size, "WxH", "window or offscreen size, 16..8192 a side");
    args.value("--screenshot", o.screenshot, "FILE", "headless: the last frame as a PNG");
    args.value("--telemetry-dir", telemetry_dir, "DIR",
               "write a telemetry file there (lantern report reads it)");
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return makeError(parsed.error());
    if (*parsed) return std::optional<PlayOptions>();
    o.host.bot_seed = seed;
    o.host.telemetry_dir = telemetry_dir;
    RenderSessionDesc session;
    if (auto r = applySessionFlags(flags, session); !r) return makeError(r.error());
    o.host.device = session.device;
    o.host.renderer = session.renderer;
    o.host.content_dir = std::filesystem::path(session.scene).parent_path();
    if (size) {
        auto parsed_size = parseSize(*size, "--size");
        if (!parsed_size) return makeError(parsed_size.error());
        o.size = *parsed_size;
    }
    if (o.headless && o.frames == 0) o.frames = 60;
    o.host.max_view_width = o.size.width;
    o.host.max_view_height = o.size.height;
    return std::optional<PlayOptions>(std::move(o));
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
    auto options = parsePlay(argc, argv);
    if (!options) {
        std::fprintf(stderr, "lantern play: %s\n", options.error().c_str());
        return 2;
    }
    if (!*options) return 0;  // --help
    const PlayOptions& o = **options;
    return o.headless ? playHeadless(o) : playWindowed(o);
}

}  // namespace lantern::app
