// `lantern host`: the game, its local player(s) in a window (or none, --headless), and
// every thin peer's view streamed from the same multi-view frame.
#include <SDL.h>

#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/RenderOptions.h"
#include "session/HostSession.h"
#include "session/TierCalibration.h"
#include "session/WindowedPlay.h"
#include "vk/Device.h"

namespace lantern::app {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
    g_stop.store(true);
}

// The host's console: lines on stdin, read on their own thread (a blocking read must not
// stall the frame loop) and applied by the main thread. `max-kbps N` changes every
// peer's cap (0 lifts it), `status` prints one line per peer, `quit` stops.
class Console {
public:
    Console() {
        m_thread = std::thread([this] { run(); });
    }
    ~Console() {
        m_stop = true;
        m_thread.join();
    }
    std::vector<std::string> take() {
        std::lock_guard lock(m_mutex);
        return std::exchange(m_lines, {});
    }

private:
    void run() {
        std::string pending;
        char buf[256];
        while (!m_stop.load()) {
            pollfd p{STDIN_FILENO, POLLIN, 0};
            if (poll(&p, 1, 100) <= 0) continue;
            const ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
            if (n <= 0) return;  // closed or /dev/null: no console
            pending.append(buf, size_t(n));
            for (size_t nl; (nl = pending.find('\n')) != std::string::npos;
                 pending.erase(0, nl + 1)) {
                std::lock_guard lock(m_mutex);
                if (m_lines.size() < 64) m_lines.push_back(pending.substr(0, nl));
            }
        }
    }
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::mutex m_mutex;
    std::vector<std::string> m_lines;
};

void applyConsole(Console& console, session::HostSession& s) {
    for (const std::string& line : console.take()) {
        std::istringstream in(line);
        std::string word;
        in >> word;
        long kbps = -1;
        if (word == "max-kbps" && (in >> kbps) && kbps >= 0 && kbps <= 10'000'000) {
            s.setMaxKbps(uint32_t(kbps));
            std::printf("lantern host: max-kbps now %ld%s\n", kbps, kbps == 0 ? " (no cap)" : "");
        } else if (word == "status") {
            std::printf("lantern host: %s\n", s.statusLine().c_str());
        } else if (word == "quit") {
            g_stop.store(true);
        } else if (!word.empty()) {
            std::printf("lantern host: console: '%s' not understood (max-kbps N, status, quit)\n",
                        line.c_str());
        }
        std::fflush(stdout);
    }
}

struct HostOptions {
    session::PlayOptions play;
    session::HostSessionDesc session;
    double seconds = 0.0;
    uint32_t fps = 60;
    bool help = false;  // --help printed the usage: nothing else is set
};

// What the command line says before it is checked into HostOptions.
struct HostFlags {
    SessionFlags render;
    bool headless = false, bots = false;
    uint32_t port = net::kDefaultPort, max_peers = 8, max_kbps = 0, seconds = 0, encoders = 0;
    uint32_t fps = 60, dump_every = 10, local_players = 1;
    std::string bind = "0.0.0.0", dump_dir, telemetry_dir = ".";
    std::optional<std::string> size, tier, pin;
    bool no_calibration = false;
};

void declareHost(Args& args, HostFlags& f) {
    declareSessionFlags(args, f.render);
    args.flag("--headless", f.headless, "no window: a dedicated host for thin peers");
    args.flag("--bot", f.bots, "bots play the local players");
    args.number("--port", f.port, 0, 65535, "UDP port to listen on, 0: any free one");
    args.value("--pin", f.pin, "PIN",
               "peers must give this PIN (4-12 digits); every packet is then encrypted");
    args.value("--bind", f.bind, "ADDR", "address to listen on");
    args.number("--max-peers", f.max_peers, 1, LANTERN_MAX_VIEWS, "thin peers at most");
    args.number("--max-kbps", f.max_kbps, 0, 10'000'000, "stream cap per peer, 0: none");
    args.number("--seconds", f.seconds, 0, 86400, "stop after S seconds, 0: never");
    args.number("--encoders", f.encoders, 0, 64, "JPEG encoder threads, 0: chosen from cores");
    args.number("--fps", f.fps, 1, 240, "simulation and stream frame rate");
    args.number("--local-players", f.local_players, 1, 4,
                "players on the host's own screen (windowed)");
    args.value("--size", f.size, "WxH", "the host window's size");
    args.value("--telemetry-dir", f.telemetry_dir, "DIR", "where the telemetry file goes");
    args.value("--tier", f.tier, "NAME",
               "force raster, rt-shadows, restir-di or restir-gi (refused when not possible)");
    args.flag("--no-calibration", f.no_calibration, "no calibration run at start: raster");
    args.value("--dump-frames", f.dump_dir, "DIR", "");  // tests: PNGs of remote views
    args.number("--dump-every", f.dump_every, 1, 100000, "");
}

Result<HostOptions> parseHost(int argc, char** argv) {
    HostOptions o;
    HostFlags f;
    Args args("host",
              "host [--port P] [--pin PIN] [--max-peers N] [--headless] [--max-kbps K]\n"
              "            [--seconds S] [--telemetry-dir DIR]",
              "Runs the game; thin peers join with `lantern join HOST` and get their view.\n"
              "Console (stdin): max-kbps N, status, quit.");
    declareHost(args, f);
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return makeError(parsed.error());
    if (*parsed) {
        o.help = true;
        return o;
    }
    session::RenderSessionDesc render;
    if (auto r = applySessionFlags(f.render, render); !r) return makeError(r.error());
    session::GameHostDesc& g = o.play.host;
    g.device = render.device;
    g.renderer = render.renderer;
    g.content_dir = std::filesystem::path(render.scene).parent_path();
    g.role = telemetry::Role::Host;
    o.play.headless = f.headless;
    g.bots = f.bots;
    o.session.port = uint16_t(f.port);
    o.session.bind = f.bind;
    o.session.max_kbps = f.max_kbps;
    o.session.encoder_workers = f.encoders;
    // The stream bench's serial run: one worker a frame, as before frames were split.
    if (const char* serial = std::getenv("LANTERN_STREAM_SERIAL");
        serial && *serial && *serial != '0')
        o.session.encoder_max_parts = 1;
    o.session.dump_dir = f.dump_dir;
    o.session.dump_every = o.session.dump_dir.empty() ? 0 : f.dump_every;
    o.seconds = f.seconds;
    o.fps = f.fps;
    g.local_players = o.play.headless ? 0 : f.local_players;
    // The renderer has LANTERN_MAX_VIEWS views for local players and thin peers together.
    o.session.max_peers = std::min<uint32_t>(f.max_peers, LANTERN_MAX_VIEWS - g.local_players);
    g.remote_views = o.session.max_peers;
    g.max_view_width = 1280;  // the largest view a thin peer gets
    g.max_view_height = 720;
    if (f.size) {
        auto size = parseSize(*f.size, "--size");
        if (!size) return makeError(size.error());
        o.play.size = *size;
    }
    g.telemetry_dir = f.telemetry_dir;
    o.session.calibrate_tier = !f.no_calibration;
    if (f.pin) {
        if (const std::string problem = net::pinProblem(*f.pin); !problem.empty())
            return makeError("--pin: " + problem);
        o.session.pin = *f.pin;
    }
    if (f.tier) {
        o.session.forced_tier = tier::tierFromName(*f.tier);
        if (!o.session.forced_tier)
            return makeError("--tier '" + *f.tier +
                             "': expected raster, rt-shadows, restir-di or restir-gi");
    }
    // Ray tracing is enabled only where a tier that traces may be chosen.
    g.device.ray_tracing = session::hostRayTracing(o.session.forced_tier, !f.no_calibration);
    return o;
}

void announce(const session::HostSession& s, const HostOptions& o, session::GameHost& game) {
    std::printf("lantern host: listening on %s:%u (%s, up to %u thin peers%s), telemetry: %s\n",
                o.session.bind.c_str(), s.port(), o.play.headless ? "headless" : "windowed",
                o.session.max_peers,
                o.session.max_kbps
                    ? (", " + std::to_string(o.session.max_kbps) + " kbit/s per peer cap").c_str()
                    : "",
                game.telemetryPath().c_str());
    std::fflush(stdout);
}

// Sleeps out the rest of the frame period, still finishing frames and pumping the net.
void waitFrame(session::GameHost& game, session::HostSession& s,
               std::chrono::steady_clock::time_point until, const render::FrameCallback& done) {
    while (std::chrono::steady_clock::now() < until && !g_stop.load()) {
        game.session().renderer().pollCompleted(done);
        s.pump(telemetry::steadyMicros());
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
}

int hostHeadless(const HostOptions& o) {
    auto game = session::GameHost::create(o.play.host);
    if (!game) {
        std::fprintf(stderr, "lantern host: %s\n", game.error().c_str());
        return 1;
    }
    auto session = session::HostSession::create(**game, o.session);
    if (!session) {
        std::fprintf(stderr, "lantern host: %s\n", session.error().c_str());
        return 1;
    }
    session::HostSession& s = **session;
    announce(s, o, **game);
    const auto done = [&](const render::CompletedFrame& f) { s.onFrameComplete(f); };
    const auto period = std::chrono::microseconds(1'000'000 / o.fps);
    const auto start = std::chrono::steady_clock::now();
    auto previous = start;
    uint64_t frames = 0;
    Console console;
    while (!g_stop.load()) {
        applyConsole(console, s);
        const auto now = std::chrono::steady_clock::now();
        if (o.seconds > 0 && now - start >= std::chrono::duration<double>(o.seconds)) break;
        // The device's previous frame first, then the input that came in meanwhile.
        (*game)->prepareFrame(done);
        s.pump(telemetry::steadyMicros());
        const double dt = std::min(0.25, std::chrono::duration<double>(now - previous).count());
        if (s.remoteViews().empty()) {  // nobody to draw for: keep the net alive, no frames
            waitFrame(**game, s, now + period, done);
            previous = now;
            continue;
        }
        previous = now;
        (*game)->frame(dt, {}, s.remoteViews(), nullptr, done);
        ++frames;
        waitFrame(**game, s, now + period, done);
    }
    (*game)->finish(done);
    const bool validation_errors = (*game)->session().device().validationErrorCount() > 0;
    session->reset();  // Bye to every peer, stop the sender and the pool
    std::printf("lantern host: %llu frames; telemetry: %s\n", (unsigned long long)frames,
                (*game)->telemetryPath().c_str());
    return validation_errors ? 3 : 0;
}

int hostWindowed(const HostOptions& o) {
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_GAMECONTROLLER) != 0) {
        std::fprintf(stderr, "lantern host: SDL cannot start video (%s); use --headless\n",
                     SDL_GetError());
        return 1;
    }
    int rc = 0;
    {
        auto play = session::WindowedPlay::create(o.play);
        if (!play) {
            std::fprintf(stderr, "lantern host: %s\n", play.error().c_str());
            SDL_Quit();
            return 1;
        }
        auto session = session::HostSession::create((*play)->host(), o.session);
        if (!session) {
            std::fprintf(stderr, "lantern host: %s\n", session.error().c_str());
            play->reset();
            SDL_Quit();
            return 1;
        }
        (*play)->setSession(session->get());
        announce(**session, o, (*play)->host());
        if (o.play.host.local_players == 1) SDL_SetRelativeMouseMode(SDL_TRUE);
        const auto start = std::chrono::steady_clock::now();
        auto previous = start;
        Console console;
        while ((*play)->running() && !g_stop.load()) {
            applyConsole(console, **session);
            const auto now = std::chrono::steady_clock::now();
            if (o.seconds > 0 && now - start >= std::chrono::duration<double>(o.seconds)) break;
            (*play)->pollEvents();
            const double dt = std::chrono::duration<double>(now - previous).count();
            previous = now;
            if (!(*play)->step(dt)) SDL_Delay(16);
        }
        (*play)->finish();
        (*play)->setSession(nullptr);
        session->reset();
        if ((*play)->host().session().device().validationErrorCount() > 0) rc = 3;
    }
    SDL_Quit();
    return rc;
}

}  // namespace

int hostCommand(int argc, char** argv) {
    auto options = parseHost(argc, argv);
    if (!options) {
        std::fprintf(stderr, "lantern host: %s\n", options.error().c_str());
        return 2;
    }
    if (options->help) return 0;
    tuneMallocForSoftwareVulkan();
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    return options->play.headless ? hostHeadless(*options) : hostWindowed(*options);
}

}  // namespace lantern::app
