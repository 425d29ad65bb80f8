// `lantern join HOST[:PORT]`: a thin peer. No Vulkan on this path (DESIGN §2, §9).
#include <csignal>
#include <cstdio>

#include "app/Args.h"
#include "app/Commands.h"
#include "session/ThinPeer.h"

namespace lantern::app {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
    g_stop.store(true);
}

Result<void> parseAddress(const std::string& text, session::ThinPeerDesc& d) {
    const size_t colon = text.rfind(':');
    d.host = text.substr(0, colon);
    if (d.host.empty()) return makeError("HOST[:PORT]: no host in '" + text + "'");
    if (colon == std::string::npos) return {};
    char* end = nullptr;
    const unsigned long port = std::strtoul(text.c_str() + colon + 1, &end, 10);
    if (*end != '\0' || port == 0 || port > 65535)
        return makeError("HOST[:PORT]: port in '" + text + "' is not a number in [1, 65535]");
    d.port = uint16_t(port);
    return {};
}

Result<session::ThinPeerDesc> parseJoin(int argc, char** argv) {
    session::ThinPeerDesc d;
    d.port = net::kDefaultPort;
    if (argc < 3 || argv[2][0] == '-')
        return makeError("missing HOST[:PORT] (e.g. lantern join 192.168.1.20)");
    if (auto r = parseAddress(argv[2], d); !r) return makeError(r.error());
    Args args(argc, argv, 3);
    d.headless = args.flag("--headless");
    d.bot = args.flag("--bot");
    d.overlay = args.flag("--overlay");
    auto name = args.text("--name", d.name);
    if (!name) return makeError(name.error());
    d.name = *name;
    auto seconds = args.number("--seconds", 0, 0, 86400);
    if (!seconds) return makeError(seconds.error());
    d.seconds = *seconds;
    auto seed = args.number("--seed", 1, 0, UINT32_MAX);
    if (!seed) return makeError(seed.error());
    d.bot_seed = *seed;
    if (auto size = args.value("--size")) {
        auto parsed = parseSize(*size, "--size");
        if (!parsed) return makeError(parsed.error());
        d.width = parsed->width;
        d.height = parsed->height;
    }
    d.telemetry_dir = args.value("--telemetry-dir").value_or(".");
    d.dump_dir = args.value("--dump-frames").value_or("");
    d.screenshot = args.value("--screenshot").value_or("");
    if (auto token = args.value("--rejoin-token")) {
        d.rejoin_token = session::tokenFromHex(*token);
        if (!d.rejoin_token)
            return makeError("--rejoin-token: expected 32 hex digits, got '" + *token + "'");
    }
    // Test hooks: a scripted quarter turn, and a skewed clock for the clock-sync check.
    auto turn = args.number("--test-turn-at-ms", 0, 0, 600000);
    if (!turn) return makeError(turn.error());
    if (*turn > 0) d.turn_at = double(*turn) / 1000.0;
    if (auto skew = args.value("--test-clock-skew-us"))
        d.clock_skew_us = std::strtoll(skew->c_str(), nullptr, 10);
    if (auto done = args.finish(); !done) return makeError(done.error());
    return d;
}

}  // namespace

int joinCommand(int argc, char** argv) {
    auto desc = parseJoin(argc, argv);
    if (!desc) {
        std::fprintf(stderr, "lantern join: %s\n", desc.error().c_str());
        return 2;
    }
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    return session::runThinPeer(*desc, g_stop);
}

}  // namespace lantern::app
