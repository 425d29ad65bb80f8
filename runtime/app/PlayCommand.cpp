// `lantern play`: everyone starts the same command; the peers of a session find each other
// on the LAN, the strongest machine hosts and the others join as thin peers
// (session/PlaySession.h). Local players share this machine's window in split-screen.
// With --frames and no --session/--discovery it plays offline on this machine alone, as
// before discovery existed (app/PlayOffline.h): a screenshot or benchmark run must not
// wait out a discovery window or send beacons onto a network.
#include <unistd.h>

#include <charconv>
#include <csignal>
#include <cstdio>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/PlayOffline.h"
#include "app/RenderOptions.h"
#include "net/DiscoverySocket.h"
#include "session/PlaySession.h"
#include "session/TierCalibration.h"

namespace lantern::app {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
    g_stop.store(true);
}

struct PlayArgs {
    bool help = false;  // --help printed the usage: nothing else is set
    bool offline = false;
    session::PlayOptions offline_options;
    session::PlayDesc session;
};

std::string defaultName() {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "player";
    std::string name(host);
    for (char& c : name)
        if (uint8_t(c) < 0x20 || uint8_t(c) >= 0x7F) c = '_';
    return name.substr(0, net::kMaxNameBytes);
}

// A number given as text (so that its presence is known), with Args' own messages.
Result<uint32_t> boundedNumber(const std::string& name, const std::string& text, uint32_t lo,
                               uint32_t hi) {
    uint32_t v = 0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size())
        return makeError(name + " '" + text + "': not a whole number");
    if (v < lo || v > hi)
        return makeError(name + " " + text + ": must be between " + std::to_string(lo) + " and " +
                         std::to_string(hi));
    return v;
}

// What --session/--discovery and their neighbours said, as given.
struct NetworkFlags {
    std::string name, session;  // empty: not given
    std::optional<std::string> discovery, discovery_port, port, score_override, deaf_to, pin;
    uint32_t fps = 60, deaf_ms = 0;
    uint32_t window_ms = uint32_t(net::kDiscoveryWindowUs / 1000);

    bool any() const {
        return !name.empty() || !session.empty() || discovery || discovery_port || port ||
               score_override || deaf_to || pin ||
               window_ms != uint32_t(net::kDiscoveryWindowUs / 1000);
    }
};

void declareNetwork(Args& args, NetworkFlags& n) {
    args.text("--session", n.session, "only peers of this session count (default lantern)");
    args.text("--name", n.name, "shown to the others (default: this machine's host name)");
    args.value("--pin", n.pin, "PIN",
               "the session's PIN (4-12 digits), the same on every machine; none: open");
    args.value("--discovery", n.discovery, "IFACE[,IFACE...]",
               "interfaces to find peers on (default: every broadcast-capable one)");
    args.value("--discovery-port", n.discovery_port, "P", "discovery beacons' UDP port");
    args.number("--discovery-window-ms", n.window_ms, 500, 60000,
                "how long to listen for the others before the vote; longer where friends "
                "start seconds apart or beacons get lost");
    args.value("--port", n.port, "P", "the port this machine hosts on, 0: any");
    args.number("--fps", n.fps, 1, 240, "host frame-rate cap");
    args.value("--score-override", n.score_override, "N",
               "this machine's host score instead of the measured one (0..1000000)");
    args.number("--test-deaf-ms", n.deaf_ms, 0, 600000, "");
    args.value("--test-deaf-to", n.deaf_to, "NAMES", "");
}

Result<void> applyNetwork(const NetworkFlags& n, session::PlayDesc& d) {
    d.name = n.name.empty() ? defaultName() : n.name;
    if (!n.session.empty()) d.session = n.session;
    if (d.session.empty() || d.session.size() > net::kMaxNameBytes)
        return makeError("--session: 1 to 32 bytes");
    if (d.name.size() > net::kMaxNameBytes) return makeError("--name: at most 32 bytes");
    if (n.pin) {
        if (const std::string problem = net::pinProblem(*n.pin); !problem.empty())
            return makeError("--pin: " + problem);
        d.pin = *n.pin;
    }
    if (n.discovery) {
        std::string error;
        d.discovery.interfaces = net::parseInterfaceList(*n.discovery, error);
        if (!error.empty()) return makeError("--discovery: " + error);
    }
    d.discovery.port = net::kDiscoveryPort;
    if (n.discovery_port) {
        auto p = boundedNumber("--discovery-port", *n.discovery_port, 1, 65535);
        if (!p) return makeError(p.error());
        d.discovery.port = uint16_t(*p);
    }
    d.port = net::kDefaultPort;
    if (n.port) {
        auto p = boundedNumber("--port", *n.port, 0, 65535);
        if (!p) return makeError(p.error());
        d.port = uint16_t(*p);
    }
    d.fps = n.fps;
    d.discovery_window_us = uint64_t(n.window_ms) * 1000;
    d.deaf_seconds = double(n.deaf_ms) / 1000.0;
    if (n.score_override) {
        auto score = boundedNumber("--score-override", *n.score_override, 0, 1'000'000);
        if (!score) return makeError(score.error());
        d.score_override = *score;
    }
    if (n.deaf_to) {
        std::string error;
        d.deaf_to = net::parseInterfaceList(*n.deaf_to, error);  // the same comma list rules
        if (!error.empty()) return makeError("--test-deaf-to: " + error);
    }
    return {};
}

Result<PlayArgs> parsePlay(int argc, char** argv) {
    PlayArgs p;
    session::PlayOptions& o = p.offline_options;
    Args args(
        "play",
        "play [--session NAME] [--pin PIN] [--name NAME] [--local-players N] [--bot]\n"
        "            [--headless] [--discovery IFACE[,IFACE...]] [--discovery-port P] [--port P]\n"
        "            [--discovery-window-ms MS]\n"
        "            [--seconds S] [--frames K] [--screenshot FILE] [--size WxH]\n"
        "            [--seed S] [--telemetry-dir DIR] [--score-override N]",
        "Everyone starts the same command: the peers of a session find each other on the\n"
        "LAN, the strongest machine hosts and the others join as thin peers; local\n"
        "players share this window in split-screen. With --frames and none of the\n"
        "network flags it plays offline on this machine alone.");
    SessionFlags flags;
    declareSessionFlags(args, flags);
    NetworkFlags network;
    declareNetwork(args, network);
    std::optional<std::string> size, tier_name;
    std::optional<std::string> telemetry_dir;
    uint32_t seed = 1, seconds = 0;
    args.number("--local-players", o.host.local_players = 1, 1, 4, "players on this screen");
    args.flag("--headless", o.headless, "offscreen, no window (tests, screenshots)");
    args.flag("--bot", o.host.bots, "bots play every local player");
    args.number("--seed", seed, 0, UINT32_MAX, "the bots' seed");
    args.number("--frames", o.frames = 0, 0, 1000000, "stop after K frames, 0: never");
    args.number("--seconds", seconds, 0, 86400, "stop after S seconds, 0: never");
    args.value("--size", size, "WxH", "window or offscreen size, 16..8192 a side");
    args.value("--screenshot", o.screenshot, "FILE", "the last frame as a PNG");
    args.value("--tier", tier_name, "raster|rt-shadows",
               "the tier this machine hosts at (default: the calibration decides)");
    args.value("--telemetry-dir", telemetry_dir, "DIR",
               "where the telemetry file goes (lantern report reads it)");
    std::string primary = "raster";
    args.value(
        "--primary", primary, "raster|rt",
        "with --tier restir-di|restir-gi: the G-buffer by camera rays (ray query or RT pipeline)");
    std::optional<std::string> lens_text;
    args.value("--lens", lens_text, "pinhole|fisheye:DEG",
               "every view's lens; fisheye (equidistant, DEG <= 180) needs --primary rt");
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return makeError(parsed.error());
    if (*parsed) {
        p.help = true;
        return p;
    }
    session::RenderSessionDesc render;
    if (auto r = applySessionFlags(flags, render); !r) return makeError(r.error());
    o.host.device = render.device;
    o.host.renderer = render.renderer;
    o.host.content_dir = std::filesystem::path(render.scene).parent_path();
    o.host.bot_seed = seed;
    if (size) {
        auto parsed_size = parseSize(*size, "--size");
        if (!parsed_size) return makeError(parsed_size.error());
        o.size = *parsed_size;
    }
    o.host.telemetry_dir = telemetry_dir.value_or("");
    o.host.max_view_width = o.size.width;
    o.host.max_view_height = o.size.height;
    p.offline = o.frames > 0 && !network.any();
    session::PlayDesc& d = p.session;
    if (!p.offline) {
        if (auto r = applyNetwork(network, d); !r) return makeError(r.error());
    }
    d.local_players = o.host.local_players;
    d.headless = o.headless;
    d.bot = o.host.bots;
    d.bot_seed = o.host.bot_seed;
    d.seconds = seconds;
    d.frames = o.frames;
    d.screenshot = o.screenshot;
    d.telemetry_dir = telemetry_dir.value_or(".");
    d.width = o.size.width;
    d.height = o.size.height;
    d.game = o.host;
    if (tier_name) {
        // A hosting matter: offline play draws raster, as `render` does without --tier.
        if (p.offline) return makeError("--tier: only in a session (add --session or --discovery)");
        d.forced_tier = tier::tierFromName(*tier_name);
        if (!d.forced_tier)
            return makeError("--tier '" + *tier_name +
                             "': expected raster, rt-shadows, restir-di or restir-gi");
    }
    std::vector<LensOption> lenses;
    if (lens_text) {
        auto lens = parseLensOption(*lens_text, 1);
        if (!lens) return makeError(lens.error());
        lenses.push_back(*lens);
        d.game.lens = lens->lens;
    }
    const bool restir =
        d.forced_tier == tier::Tier::RestirDi || d.forced_tier == tier::Tier::RestirGi;
    if (auto r = checkPrimary(primary, restir, lenses, &d.game.rt_primary); !r)
        return makeError(r.error());
    // As `lantern host`: the device has rays where the tier this machine hosts at may trace.
    if (!p.offline) d.game.device.ray_tracing = session::hostRayTracing(d.forced_tier);
    return p;
}

}  // namespace

int playCommand(int argc, char** argv) {
    auto parsed = parsePlay(argc, argv);
    if (!parsed) {
        std::fprintf(stderr, "lantern play: %s\n", parsed.error().c_str());
        return 2;
    }
    if (parsed->help) return 0;
    tuneMallocForSoftwareVulkan();
    if (parsed->offline) {
        std::printf(
            "lantern play: --frames without --session or --discovery: playing offline "
            "on this machine (no discovery, no network)\n");
        std::fflush(stdout);
        const session::PlayOptions& o = parsed->offline_options;
        return o.headless ? playOfflineHeadless(o) : playOfflineWindowed(o);
    }
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    return session::runPlay(parsed->session, g_stop);
}

}  // namespace lantern::app
