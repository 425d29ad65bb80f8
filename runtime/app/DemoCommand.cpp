// `lantern demo`: one machine, one host and N thin peers as separate processes on
// loopback, bots playing; a table per peer at the end, then the telemetry report of the
// run (`lantern report`'s summary) with its HTML page and CSV in the run folder (DESIGN §1).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <optional>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/LocalSession.h"
#include "render/Renderer.h"
#include "telemetry/ReportSession.h"
#include "tier/TierPolicy.h"

namespace lantern::app {

namespace {

std::string runFolder() {
    const std::time_t t = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    return std::string("lantern-runs/") + stamp;
}

// The report of the run's telemetry (what `lantern report` prints) and its page and CSV
// beside the telemetry files; false when a file could not be read or written.
bool printReport(const LocalSessionResult& result, const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> files;
    if (!result.host_telemetry.empty()) files.push_back(result.host_telemetry);
    for (const auto& p : result.peers)
        if (!p.telemetry.empty()) files.push_back(p.telemetry);
    auto report = telemetry::loadReport(files);
    if (!report) {
        std::fprintf(stderr, "lantern demo: %s\n", report.error().c_str());
        return false;
    }
    const telemetry::Session session = telemetry::joinSession(*report);
    std::printf("report (as `lantern report` prints it):\n%s\n",
                telemetry::formatSummary(session).c_str());
    bool ok = true;
    for (const auto& [name, text] :
         {std::pair{"report.html", telemetry::renderSessionHtml(*report, session)},
          std::pair{"report.csv", telemetry::renderCsv(session)}}) {
        const std::filesystem::path path = dir / name;
        if (auto written = telemetry::writeTextFile(path, text); !written) {
            std::fprintf(stderr, "lantern demo: %s\n", written.error().c_str());
            ok = false;
        } else {
            std::printf("%-12s %s\n", name, std::filesystem::absolute(path).c_str());
        }
    }
    return ok;
}

}  // namespace

int demoCommand(int argc, char** argv) {
    LocalSessionDesc d;
    std::string out_dir = runFolder();
    std::optional<std::string> size;
    bool want_headless = false;
    Args args("demo",
              "demo [--peers N] [--seconds S] [--headless] [--size WxH] [--out DIR] "
              "[--frames-in-flight N] [--tier NAME]",
              "A headless host and N thin peers as separate processes on loopback, bots\n"
              "playing; a table per peer at the end, then the telemetry report of the run\n"
              "(`lantern report`'s summary) with report.html and report.csv in the run folder.");
    args.number("--peers", d.peers, 1, 7, "thin peers");
    uint32_t seconds = 10;
    args.number("--seconds", seconds, 1, 3600, "how long the bots play");
    args.number("--max-kbps", d.max_kbps, 0, 10'000'000, "the host's stream cap per peer, 0: none");
    args.value("--out", out_dir, "DIR", "the run folder: logs, telemetry, report");
    args.value("--size", size, "WxH", "each peer's view size, 16..8192 a side");
    args.flag("--headless", want_headless, "no windows, even with a display");
    uint32_t in_flight = 0;
    args.number("--frames-in-flight", in_flight, 0, render::kFramesInFlight,
                "passed to the host: 0 picks (1 on a CPU device, 2 on a GPU)");
    std::optional<std::string> tier_name;
    args.value("--tier", tier_name, "NAME",
               "passed to the host: raster, rt-shadows, restir-di or restir-gi, drawn at full "
               "scale (default: the host's policy, which lowers the views' scale to keep its "
               "target rate)");
    auto parsed = args.parse(argc, argv, 2);
    if (parsed && tier_name && !tier::tierFromName(*tier_name))
        parsed = makeError("--tier " + *tier_name +
                           ": not a tier (raster, rt-shadows, restir-di, restir-gi)");
    if (parsed && *parsed) return 0;
    if (parsed && size) {
        if (auto wh = parseSize(*size, "--size"))
            d.width = wh->width, d.height = wh->height;
        else
            parsed = makeError(wh.error());
    }
    if (!parsed) {
        std::fprintf(stderr, "lantern demo: %s\n", parsed.error().c_str());
        return 2;
    }
    d.seconds = seconds;
    d.out_dir = out_dir;
    if (in_flight != 0) d.host_args = {"--frames-in-flight", std::to_string(in_flight)};
    if (tier_name) d.host_args.insert(d.host_args.end(), {"--tier", *tier_name});
    const bool display =
        std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
    d.headless = want_headless || !display;
    std::printf(
        "lantern demo: a headless host and %u thin peers (%s) on loopback for %u s, bots playing\n",
        d.peers,
        d.headless ? (want_headless ? "headless, as asked" : "headless: no display found")
                   : "in windows",
        seconds);
    std::printf("run folder: %s\n", std::filesystem::absolute(d.out_dir).c_str());
    std::fflush(stdout);
    auto result = runLocalSession(d);
    if (!result) {
        std::fprintf(stderr, "lantern demo: %s\n", result.error().c_str());
        return 1;
    }
    std::printf("\n%s\n", formatSessionTable(*result).c_str());
    const bool reported = printReport(*result, d.out_dir);
    std::printf("telemetry (read with `lantern report FILE...`):\n  host   %s\n",
                result->host_telemetry.c_str());
    int rc = result->host_exit_code == 0 ? 0 : 1;
    for (const auto& p : result->peers) {
        std::printf("  %-6s %s   (log %s)\n", p.name.c_str(), p.telemetry.c_str(), p.log.c_str());
        if (p.exit_code != 0 || p.frames_shown == 0) rc = 1;
    }
    std::printf("host log: %s\n", result->host_log.c_str());
    if (!reported) rc = 1;
    if (rc != 0)
        std::fprintf(stderr,
                     "lantern demo: a process failed or a peer showed no frames; see the logs\n");
    return rc;
}

}  // namespace lantern::app
