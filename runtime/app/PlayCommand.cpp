// `lantern play`: everyone starts the same command; the peers of a session find each other
// on the LAN, the strongest machine hosts and the others join as thin peers
// (session/PlaySession.h). Local players share this machine's window in split-screen.
// With --frames and no --session/--discovery it plays offline on this machine alone, as
// before discovery existed (app/PlayOffline.h): a screenshot or benchmark run must not
// wait out a discovery window or send beacons onto a network.
#include <unistd.h>

#include <csignal>
#include <cstdio>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/PlayOffline.h"
#include "app/RenderOptions.h"
#include "net/DiscoverySocket.h"
#include "session/PlaySession.h"

namespace lantern::app {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
    g_stop.store(true);
}

struct PlayArgs {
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

Result<void> parseSessionPart(Args& args, session::PlayDesc& d) {
    auto name = args.text("--name", defaultName());
    auto session = args.text("--session", d.session);
    if (!name) return makeError(name.error());
    if (!session) return makeError(session.error());
    if (session->empty() || session->size() > net::kMaxNameBytes)
        return makeError("--session: 1 to 32 bytes");
    if (name->size() > net::kMaxNameBytes) return makeError("--name: at most 32 bytes");
    d.name = *name;
    d.session = *session;
    if (auto list = args.value("--discovery")) {
        std::string error;
        d.discovery.interfaces = net::parseInterfaceList(*list, error);
        if (!error.empty()) return makeError("--discovery: " + error);
    }
    auto dport = args.number("--discovery-port", net::kDiscoveryPort, 1, 65535);
    auto port = args.number("--port", net::kDefaultPort, 0, 65535);
    auto fps = args.number("--fps", 60, 1, 240);
    auto deaf_ms = args.number("--test-deaf-ms", 0, 0, 600000);
    for (auto* r : {&dport, &port, &fps, &deaf_ms})
        if (!*r) return makeError(r->error());
    d.discovery.port = uint16_t(*dport);
    d.port = uint16_t(*port);
    d.fps = *fps;
    d.deaf_seconds = double(*deaf_ms) / 1000.0;
    if (args.has("--score-override")) {
        auto score = args.number("--score-override", 0, 0, 1'000'000);
        if (!score) return makeError(score.error());
        d.score_override = *score;
    }
    if (auto deaf = args.value("--test-deaf-to")) {
        std::string error;
        d.deaf_to = net::parseInterfaceList(*deaf, error);  // the same comma list rules
        if (!error.empty()) return makeError("--test-deaf-to: " + error);
    }
    return {};
}

Result<PlayArgs> parsePlay(Args& args) {
    PlayArgs p;
    session::PlayOptions& o = p.offline_options;
    session::RenderSessionDesc render;
    if (auto r = parseSessionFlags(args, render); !r) return makeError(r.error());
    o.host.device = render.device;
    o.host.renderer = render.renderer;
    o.host.content_dir = std::filesystem::path(render.scene).parent_path();
    auto players = args.number("--local-players", 1, 1, 4);
    auto seed = args.number("--seed", 1, 0, UINT32_MAX);
    auto frames = args.number("--frames", 0, 0, 1000000);
    auto seconds = args.number("--seconds", 0, 0, 86400);
    for (auto* r : {&players, &seed, &frames, &seconds})
        if (!*r) return makeError(r->error());
    bool networked = false;
    for (const char* flag : {"--session", "--discovery", "--discovery-port", "--port", "--name",
                             "--score-override", "--test-deaf-to"})
        networked = networked || args.has(flag);
    o.host.local_players = *players;
    o.headless = args.flag("--headless");
    o.host.bots = args.flag("--bot");
    o.host.bot_seed = *seed;
    o.frames = *frames;
    if (auto size = args.value("--size")) {
        auto parsed = parseSize(*size, "--size");
        if (!parsed) return makeError(parsed.error());
        o.size = *parsed;
    }
    o.screenshot = args.value("--screenshot").value_or("");
    const auto telemetry = args.value("--telemetry-dir");
    o.host.telemetry_dir = telemetry.value_or("");
    o.host.max_view_width = o.size.width;
    o.host.max_view_height = o.size.height;
    p.offline = *frames > 0 && !networked;
    session::PlayDesc& d = p.session;
    if (!p.offline) {
        if (auto r = parseSessionPart(args, d); !r) return makeError(r.error());
    }
    if (auto done = args.finish(); !done) return makeError(done.error());
    d.local_players = o.host.local_players;
    d.headless = o.headless;
    d.bot = o.host.bots;
    d.bot_seed = o.host.bot_seed;
    d.seconds = *seconds;
    d.frames = o.frames;
    d.screenshot = o.screenshot;
    d.telemetry_dir = telemetry.value_or(".");
    d.width = o.size.width;
    d.height = o.size.height;
    d.game = o.host;
    return p;
}

}  // namespace

int playCommand(int argc, char** argv) {
    Args args(argc, argv, 2);
    auto parsed = parsePlay(args);
    if (!parsed) {
        std::fprintf(stderr, "lantern play: %s\n", parsed.error().c_str());
        return 2;
    }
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
