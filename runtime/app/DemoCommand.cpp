// `lantern demo`: one machine, one host and N thin peers as separate processes on
// loopback, bots playing; a table per peer at the end (DESIGN §1).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/LocalSession.h"
#include "render/Renderer.h"

namespace lantern::app {

namespace {

std::string runFolder() {
    const std::time_t t = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    return std::string("lantern-runs/") + stamp;
}

}  // namespace

int demoCommand(int argc, char** argv) {
    Args args(argc, argv, 2);
    LocalSessionDesc d;
    auto peers = args.number("--peers", 2, 1, 7);
    auto seconds = args.number("--seconds", 10, 1, 3600);
    auto kbps = args.number("--max-kbps", 0, 0, 10'000'000);
    auto in_flight = args.number("--frames-in-flight", 0, 0, render::kFramesInFlight);
    for (auto* r : {&peers, &seconds, &kbps, &in_flight}) {
        if (!*r) {
            std::fprintf(stderr, "lantern demo: %s\n", r->error().c_str());
            return 2;
        }
    }
    d.peers = *peers;
    d.seconds = *seconds;
    d.max_kbps = *kbps;
    if (*in_flight != 0) d.host_args = {"--frames-in-flight", std::to_string(*in_flight)};
    d.out_dir = args.value("--out").value_or(runFolder());
    if (auto size = args.value("--size")) {
        auto parsed = parseSize(*size, "--size");
        if (!parsed) {
            std::fprintf(stderr, "lantern demo: %s\n", parsed.error().c_str());
            return 2;
        }
        d.width = parsed->width;
        d.height = parsed->height;
    }
    const bool want_headless = args.flag("--headless");
    if (auto done = args.finish(); !done) {
        std::fprintf(stderr, "lantern demo: %s\n", done.error().c_str());
        return 2;
    }
    const bool display =
        std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
    d.headless = want_headless || !display;
    std::printf(
        "lantern demo: a headless host and %u thin peers (%s) on loopback for %u s, bots playing\n",
        d.peers,
        d.headless ? (want_headless ? "headless, as asked" : "headless: no display found")
                   : "in windows",
        *seconds);
    std::printf("run folder: %s\n", std::filesystem::absolute(d.out_dir).c_str());
    std::fflush(stdout);
    auto result = runLocalSession(d);
    if (!result) {
        std::fprintf(stderr, "lantern demo: %s\n", result.error().c_str());
        return 1;
    }
    std::printf("\n%s\n", formatSessionTable(*result).c_str());
    std::printf("telemetry (read with `lantern report FILE...`):\n  host   %s\n",
                result->host_telemetry.c_str());
    int rc = result->host_exit_code == 0 ? 0 : 1;
    for (const auto& p : result->peers) {
        std::printf("  %-6s %s   (log %s)\n", p.name.c_str(), p.telemetry.c_str(), p.log.c_str());
        if (p.exit_code != 0 || p.frames_shown == 0) rc = 1;
    }
    std::printf("host log: %s\n", result->host_log.c_str());
    if (rc != 0)
        std::fprintf(stderr,
                     "lantern demo: a process failed or a peer showed no frames; see the logs\n");
    return rc;
}

}  // namespace lantern::app
