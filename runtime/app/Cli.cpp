#include <malloc.h>

#include <cstdio>
#include <cstring>

#include "app/Commands.h"

namespace lantern::app {

void tuneMallocForSoftwareVulkan() {
    mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 128 * 1024 * 1024);
}

namespace {

void usage(FILE* out) {
    std::fputs(
        "lantern: a peer-to-peer split-screen game runtime\n"
        "usage:\n"
        "  lantern caps [--json] [--device N] [--cached] [--tier NAME]\n"
        "               [--calibrate | --no-calibration] [--views N] [--size WxH] [--cache-dir "
        "DIR]\n"
        "                                            devices, possible tiers, the calibrated\n"
        "                                            choice, and the host score\n"
        "  lantern render [--scene PATH] [--views N] [--size WxH] [--frames K]\n"
        "                 [--camera ex,ey,ez,tx,ty,tz[,fov]]... [--out DIR] [--device N]\n"
        "                                            render N cameras in one frame, write PNGs\n"
        "  lantern bench --render [--json] [--scene PATH] [--frames K] [--sizes WxH,...]\n"
        "                                            host frame cost for 1/2/4 views\n"
        "  lantern bench --game [--json] [--sizes WxH]\n"
        "                                            game host frame cost, 1/2/4 local views\n"
        "  lantern bench --tiers [--json] [--sizes WxH,...]\n"
        "                                            per tier: host frame and pass times, 1/4 "
        "views\n"
        "  lantern bench --stream [--json] [--seconds S] [--out DIR]\n"
        "                                            streaming floor vs pipeline overhead\n"
        "  lantern bench --election [--json] [--runs N] [--peers N] [--size WxH] [--out DIR]\n"
        "                         [--netns LAB]\n"
        "                                            start and host-migration times\n"
        "  lantern demo [--peers N] [--seconds S] [--headless] [--out DIR] [--frames-in-flight N]\n"
        "                                            a host and N thin peers on loopback, bots "
        "play\n"
        "  lantern play [--session NAME] [--name NAME] [--local-players N] [--bot] [--headless]\n"
        "               [--discovery IFACE[,IFACE...]] [--discovery-port P] [--port P]\n"
        "               [--seconds S] [--frames K] [--screenshot FILE] [--size WxH] [--seed S]\n"
        "               [--telemetry-dir DIR] [--score-override N]\n"
        "                                            find the session's peers, the strongest\n"
        "                                            hosts, the others join; --frames without\n"
        "                                            --session/--discovery: offline, this machine\n"
        "  lantern host [--port P] [--max-peers N] [--headless] [--max-kbps K] [--seconds S]\n"
        "               [--telemetry-dir DIR] [--tier NAME] [--no-calibration]\n"
        "                                            run the game; thin peers join and get their "
        "view\n"
        "  lantern join HOST[:PORT] [--headless] [--bot] [--seconds S] [--size WxH] [--name N]\n"
        "               [--rejoin-token HEX] [--telemetry-dir DIR]\n"
        "                                            play on a host as a thin peer (no Vulkan "
        "needed)\n"
        "  lantern report FILE.jsonl... [--html OUT.html] [--csv OUT.csv] [--fields]\n"
        "                                            host + peer telemetry joined: per-peer "
        "summary,\n"
        "                                            plots, CSV (lantern report --help)\n"
        "common: --validation (Vulkan validation layers), --device N\n"
        "lantern COMMAND --help: that command's options, their ranges and defaults\n",
        out);
}

}  // namespace

int runCli(int argc, char** argv) {
    if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "help") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    const char* command = argv[1];
    if (std::strcmp(command, "caps") == 0) return capsCommand(argc, argv);
    if (std::strcmp(command, "render") == 0) return renderCommand(argc, argv);
    if (std::strcmp(command, "bench") == 0) return benchCommand(argc, argv);
    if (std::strcmp(command, "demo") == 0) return demoCommand(argc, argv);
    if (std::strcmp(command, "play") == 0) return playCommand(argc, argv);
    if (std::strcmp(command, "report") == 0) return reportCommand(argc, argv);
    if (std::strcmp(command, "host") == 0) return hostCommand(argc, argv);
    if (std::strcmp(command, "join") == 0) return joinCommand(argc, argv);
    std::fprintf(stderr, "lantern: unknown command '%s'\n", command);
    usage(stderr);
    return 2;
}

}  // namespace lantern::app
