// `lantern join HOST[:PORT]`: a thin peer. No Vulkan on this path (DESIGN §2, §9).
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include "app/Args.h"
#include "app/Commands.h"
#include "net/SecureLink.h"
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

// The peer to run, or nullopt when --help printed the usage.
Result<std::optional<session::ThinPeerDesc>> parseJoin(int argc, char** argv) {
    session::ThinPeerDesc d;
    d.port = net::kDefaultPort;
    Args args(
        "join",
        "join HOST[:PORT] [--pin PIN] [--headless] [--bot] [--seconds S] [--size WxH]\n"
        "            [--name N] [--local-players N] [--rejoin-token HEX] [--telemetry-dir DIR]",
        "Plays on a host as a thin peer: sends input, shows the host's JPEG stream of\n"
        "its view (no Vulkan needed). F3 toggles the stats overlay.");
    std::vector<std::string> address;
    std::optional<std::string> size, token, skew, pin;
    std::string telemetry_dir = d.telemetry_dir.string();
    uint32_t seconds = 0, seed = 1, turn = 0;
    args.operands(address, "HOST[:PORT]",
                  "the host (port " + std::to_string(net::kDefaultPort) + " if not given)");
    args.flag("--headless", d.headless, "no window (tests, bots)");
    args.flag("--bot", d.bot, "a bot plays");
    args.flag("--overlay", d.overlay, "the F3 stats overlay shown from the start");
    args.text("--name", d.name, "the name other players see (printable UTF-8, <= 32 bytes)");
    args.number("--local-players", d.local_players = 1, 1, net::kMaxLocalPlayers,
                "players on this screen (split-screen, one view each from the host)");
    args.number("--seconds", seconds, 0, 86400, "leave after S seconds, 0: never");
    args.number("--seed", seed, 0, UINT32_MAX, "the bot's seed");
    args.value("--size", size, "WxH", "the view to ask the host for (default 640x360)");
    args.value("--telemetry-dir", telemetry_dir, "DIR", "where the telemetry file goes");
    args.value("--screenshot", d.screenshot, "FILE", "the last frame shown, as a PNG, at exit");
    args.value("--rejoin-token", token, "HEX", "rejoin as the player this token was given for");
    args.value("--pin", pin, "PIN", "the host's session PIN (4-12 digits); none: an open session");
    // Test hooks: PNGs of frames shown, a scripted quarter turn, a skewed clock.
    args.value("--dump-frames", d.dump_dir, "DIR", "");
    args.number("--test-turn-at-ms", turn, 0, 600000, "");
    args.value("--test-clock-skew-us", skew, "US", "");
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return makeError(parsed.error());
    if (*parsed) return std::optional<session::ThinPeerDesc>();
    if (address.empty()) return makeError("missing HOST[:PORT] (e.g. lantern join 192.168.1.20)");
    if (address.size() > 1) return makeError("unknown argument '" + address[1] + "'");
    if (auto r = parseAddress(address[0], d); !r) return makeError(r.error());
    d.seconds = seconds;
    d.bot_seed = seed;
    if (size) {
        auto parsed_size = parseSize(*size, "--size");
        if (!parsed_size) return makeError(parsed_size.error());
        d.width = parsed_size->width;
        d.height = parsed_size->height;
    }
    d.telemetry_dir = telemetry_dir;
    if (token) {
        d.rejoin_token = session::tokenFromHex(*token);
        if (!d.rejoin_token)
            return makeError("--rejoin-token: expected 32 hex digits, got '" + *token + "'");
    }
    if (pin) {
        if (const std::string problem = net::pinProblem(*pin); !problem.empty())
            return makeError("--pin: " + problem);
        d.pin = *pin;
    }
    if (turn > 0) d.turn_at = double(turn) / 1000.0;
    if (skew) d.clock_skew_us = std::strtoll(skew->c_str(), nullptr, 10);
    // The stream bench's serial run: one decode thread, as before slices were decoded
    // at once.
    if (const char* serial = std::getenv("LANTERN_STREAM_SERIAL");
        serial && *serial && *serial != '0')
        d.decode_threads = 1;
    return std::optional<session::ThinPeerDesc>(std::move(d));
}

}  // namespace

int joinCommand(int argc, char** argv) {
    auto desc = parseJoin(argc, argv);
    if (!desc) {
        std::fprintf(stderr, "lantern join: %s\n", desc.error().c_str());
        return 2;
    }
    if (!*desc) return 0;  // --help
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    return session::runThinPeer(**desc, g_stop);
}

}  // namespace lantern::app
