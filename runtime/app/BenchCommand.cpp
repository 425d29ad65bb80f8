// `lantern bench --render [--json] [--sizes WxH,...]`: median host frame time for 1, 2 and 4
// views at each size (640x360 and 1280x720 unless told) on one scene, GPU time per pass, and each
// added view's marginal cost as a ratio to the first. Measured side by side in one process.
// `--game`: the game's own host frame time; `--stream`: StreamBench.cpp.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/GameFrameBench.h"
#include "app/RenderOptions.h"
#include "app/StreamBench.h"
#include "app/TierBench.h"
#include "game/GameBench.h"
#include "session/GameHost.h"
#include "session/RenderSession.h"

namespace lantern::app {

namespace {

using nlohmann::json;

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

json runRenderCase(session::RenderSession& session, const RenderCase& c, uint32_t frames,
                   uint32_t warmup) {
    auto cameras =
        render::orbitCameras(session.scene().bounds_min, session.scene().bounds_max, c.views);
    std::vector<render::ViewRequest> requests;
    for (const auto& cam : cameras)
        requests.push_back({cam, c.size.width, c.size.height, true, uint32_t(requests.size())});
    std::vector<double> host_ms, gpu_ms, shadow_ms, forward_ms, tonemap_ms, readback_ms, record_ms;
    std::vector<double> tlas_ms, rt_ms, restir_ms, restir_gi_ms, restir_initial_ms,
        restir_spatial_ms;
    uint64_t first_measured = 0;
    auto collect = [&](const render::CompletedFrame& f) {
        if (f.frame < first_measured || !f.timings.valid) return;
        gpu_ms.push_back(f.timings.gpu_total_ms);
        shadow_ms.push_back(f.timings.shadow_ms);
        record_ms.push_back(f.timings.cpu_record_ms);
        tlas_ms.push_back(f.timings.tlas_ms);
        double fw = 0, tm = 0, rb = 0, rt = 0, rs = 0, gi = 0, ri = 0, rsp = 0;
        for (size_t v = 0; v < f.timings.forward_ms.size(); ++v) {
            fw += f.timings.forward_ms[v];
            rt += f.timings.rt_shadow_ms[v];
            rs += f.timings.restir_ms[v];
            gi += f.timings.restir_gi_ms[v];
            ri += f.timings.restir_initial_ms[v];
            rsp += f.timings.restir_spatial_ms[v];
            tm += f.timings.tonemap_ms[v];
            rb += f.timings.readback_ms[v];
        }
        forward_ms.push_back(fw);
        tonemap_ms.push_back(tm);
        readback_ms.push_back(rb);
        rt_ms.push_back(rt);
        restir_ms.push_back(rs);
        restir_gi_ms.push_back(gi);
        restir_initial_ms.push_back(ri);
        restir_spatial_ms.push_back(rsp);
    };
    auto& renderer = session.renderer();
    renderer.flush(nullptr);
    first_measured = renderer.nextFrame() + warmup;
    auto last = std::chrono::steady_clock::now();
    for (uint32_t i = 0; i < warmup + frames; ++i) {
        renderer.render(requests, collect);
        const auto now = std::chrono::steady_clock::now();
        // Steady state: render() returns once the slot two frames back is free, so
        // the time between returns is the host's frame time.
        if (i >= warmup)
            host_ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
        last = now;
    }
    renderer.flush(collect);
    // A CPU device's passes are timed by fences (render::PassTiming): frames then run one
    // pass at a time, so the host frame time above comes from the pipelined frames and the
    // per-pass times from as many again, fenced.
    const bool fenced = session.device().info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
    if (fenced) {
        const std::vector<double> pipelined_record_ms = record_ms;  // fenced records wait
        gpu_ms.clear(), shadow_ms.clear(), tlas_ms.clear();
        forward_ms.clear(), tonemap_ms.clear(), readback_ms.clear(), rt_ms.clear();
        restir_ms.clear(), restir_gi_ms.clear(), restir_initial_ms.clear(),
            restir_spatial_ms.clear();
        renderer.setPassTiming(render::PassTiming::Fences);
        first_measured = renderer.nextFrame() + 1;  // its first frame waited for the last
        for (uint32_t i = 0; i < 1 + frames; ++i) renderer.render(requests, collect);
        renderer.flush(collect);
        renderer.setPassTiming(render::PassTiming::Timestamps);
        record_ms = pipelined_record_ms;
    }
    return {{"views", c.views},
            {"width", c.size.width},
            {"height", c.size.height},
            {"frames", frames},
            {"host_frame_ms_median", median(host_ms)},
            {"gpu_frame_ms_median", median(gpu_ms)},
            {"cpu_record_ms_median", median(record_ms)},
            {"pass_timing", fenced ? "fences" : "timestamps"},
            {"gpu_pass_ms_median",
             {{"shadow", median(shadow_ms)},
              {"tlas_build", median(tlas_ms)},
              {"forward_all_views", median(forward_ms)},
              {"rt_shadow_rays_all_views", median(rt_ms)},
              {"restir_all_views", median(restir_ms)},
              {"restir_gi_all_views", median(restir_gi_ms)},
              {"restir_initial_all_views", median(restir_initial_ms)},
              {"restir_spatial_all_views", median(restir_spatial_ms)},
              {"tonemap_all_views", median(tonemap_ms)},
              {"readback_all_views", median(readback_ms)}}}};
}

namespace {

std::string streamRunFolder() {
    const std::time_t t = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    return std::string("lantern-runs/bench-stream-") + stamp;
}

// `--stream [--seconds S] [--out DIR]`.
int benchStreamCommand(const session::RenderSessionDesc& session, bool as_json, uint32_t seconds,
                       const std::string& out_dir) {
    StreamBenchOptions o;
    o.session = session;
    o.json = as_json;
    o.out_dir = out_dir.empty() ? streamRunFolder() : out_dir;
    o.seconds = seconds;
    return benchStream(o);
}

// The CPU-host goals of the arena's host frame (lavapipe, 640x360 per view): host frame
// per view count, point lights at most 1.5x the frame without them, the cached shadow
// pass at most 3 ms.
constexpr double kGoalHostMs[] = {25.0, 40.0, 0.0, 80.0};  // by views - 1
constexpr double kGoalLightsRatio = 1.5;
constexpr double kGoalShadowMs = 3.0;

json gameGoals(const json& r) {
    const uint32_t views = r["views"].get<uint32_t>();
    const double host = r["all_lights"]["host_frame_ms_median"].get<double>();
    return {{"host_frame_ms_goal", kGoalHostMs[views - 1]},
            {"host_frame_goal_met", host <= kGoalHostMs[views - 1]},
            {"lights_ratio_goal", kGoalLightsRatio},
            {"lights_ratio_goal_met", r["lights_ratio"].get<double>() <= kGoalLightsRatio},
            {"shadow_ms_goal", kGoalShadowMs},
            {"shadow_goal_met", r["shadow_ms_cached"].get<double>() <= kGoalShadowMs}};
}

// "640x360,1280x720": every size as --size takes it.
Result<std::vector<Size>> parseSizeList(const std::string& text) {
    std::vector<Size> sizes;
    size_t at = 0;
    while (at <= text.size()) {
        const size_t comma = std::min(text.find(',', at), text.size());
        auto size = parseSize(text.substr(at, comma - at), "--sizes");
        if (!size) return makeError(size.error());
        sizes.push_back(*size);
        at = comma + 1;
    }
    return sizes;
}

int benchGame(const session::RenderSessionDesc& session, uint32_t frames, Size size, bool as_json,
              render::ClusterBuild clusters) {
    const game::GameBenchResult sim = game::measureTicksPerSecond(8, 6000);
    json views = json::array();
    std::string device;
    for (uint32_t n : {1u, 2u, 4u}) {
        GameFrameBenchOptions o;
        o.session = session;
        o.frames = frames;
        o.width = size.width;
        o.height = size.height;
        o.clusters = clusters;
        json r = benchGameFrames(o, n);
        if (r.contains("error")) {
            std::fprintf(stderr, "lantern bench: %s\n", r["error"].get<std::string>().c_str());
            return 1;
        }
        // The goals are the CPU host's at 640x360 (issue 8); other sizes are figures only.
        if (size.width == 640 && size.height == 360) r["goals"] = gameGoals(r);
        if (!as_json) {
            const json& all = r["all_lights"];
            std::printf(
                "game, %u view(s) of %ux%u: host %.2f ms (goal %.0f), GPU %.2f ms; without point "
                "lights GPU %.2f ms (lights x%.2f, goal %.1f); shadow %.2f ms cached, %.2f ms "
                "redrawn\n",
                n, r["view_width"].get<uint32_t>(), r["view_height"].get<uint32_t>(),
                all["host_frame_ms_median"].get<double>(), kGoalHostMs[n - 1],
                all["gpu_frame_ms_median"].get<double>(),
                r["no_point_lights"]["gpu_frame_ms_median"].get<double>(),
                r["lights_ratio"].get<double>(), kGoalLightsRatio,
                r["shadow_ms_cached"].get<double>(), r["shadow_ms_redrawn"].get<double>());
        }
        views.push_back(r);
    }
    json out = {{"schema", "lantern.bench.game/2"},
                {"simulation",
                 {{"players", sim.players},
                  {"fireflies", sim.fireflies},
                  {"ticks", sim.ticks},
                  {"ticks_per_second", sim.ticks_per_second},
                  {"describes_per_second", sim.describes_per_second}}},
                {"local_views", views}};
    if (as_json)
        std::cout << out.dump(2) << "\n";
    else
        std::printf("simulation: %.0f ticks/s with %u players and %u fireflies\n",
                    sim.ticks_per_second, sim.players, sim.fireflies);
    return 0;
}

}  // namespace

// The command line, checked; `help` alone is set when --help printed the usage.
struct BenchLine {
    bool help = false, as_json = false, render = false, game = false, stream = false, tiers = false;
    bool election = false;
    ElectionBenchLine election_line;
    uint32_t frames = 30, seconds = 8;
    std::string out_dir;
    render::ClusterBuild clusters = render::ClusterBuild::Auto;
    session::RenderSessionDesc session;
    std::vector<Size> sizes;
};

Result<BenchLine> parseBench(int argc, char** argv) {
    BenchLine b;
    Args args("bench",
              "bench --render|--game|--tiers|--stream|--election [--json] [--frames K]\n"
              "              [--sizes WxH,...] [--seconds S] [--out DIR] [--clusters cpu|gpu]\n"
              "              [--runs N] [--peers N] [--size WxH] [--netns LAB]",
              "--render: host frame cost for 1/2/4 views at each size.\n"
              "--game: the game host's frame cost, 1/2/4 local views, at one size.\n"
              "--stream: the streaming floor (encode, decode) against the pipeline's overhead.\n"
              "--election: `lantern play` start and host-migration times over N runs.");
    std::optional<std::string> sizes;
    args.flag("--render", b.render, "the render bench");
    args.flag("--game", b.game, "the game frame bench");
    args.flag("--stream", b.stream, "the streaming bench");
    args.flag("--tiers", b.tiers, "the tier ladder bench");
    args.flag("--election", b.election, "the election and migration bench");
    args.number("--runs", b.election_line.runs, 1, 100, "--election: runs");
    args.number("--peers", b.election_line.peers, 2, 7, "--election: processes per run");
    args.value("--size", b.election_line.size, "WxH", "--election: each view's size");
    args.value("--netns", b.election_line.netns, "LAB",
               "--election: run each process in the lab's namespaces (tools/netns-lab.sh)");
    args.flag("--json", b.as_json, "results as JSON on stdout");
    SessionFlags flags;
    declareSessionFlags(args, flags);
    args.number("--frames", b.frames, 3, 10000, "--render/--game: frames per case");
    args.value(
        "--sizes", sizes, "WxH,...",
        "--render/--tiers: view sizes (default 640x360,1280x720); --game: one (default 640x360)");
    std::optional<std::string> clusters;
    args.value("--clusters", clusters, "cpu|gpu",
               "--game: build the light clusters on the CPU or by compute (default: by device)");
    args.number("--seconds", b.seconds, 1, 600, "--stream: seconds per case");
    args.value("--out", b.out_dir, "DIR",
               "--stream: where its files go (default lantern-runs/bench-stream-TIME)");
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return makeError(parsed.error());
    if (*parsed) {
        b.help = true;
        return b;
    }
    b.election_line.out = b.out_dir;
    if (b.election) return b;
    if (auto r = applySessionFlags(flags, b.session); !r) return makeError(r.error());
    if (!b.render && !b.game && !b.stream && !b.tiers)
        return makeError("which bench? --render, --game, --tiers, --stream or --election");
    auto list = parseSizeList(sizes.value_or(b.game ? "640x360" : "640x360,1280x720"));
    if (!list) return makeError(list.error());
    if (b.game && list->size() != 1) return makeError("--sizes: --game takes one size");
    if (clusters && *clusters != "cpu" && *clusters != "gpu")
        return makeError("--clusters: cpu or gpu, not '" + *clusters + "'");
    if (clusters)
        b.clusters = *clusters == "cpu" ? render::ClusterBuild::Cpu : render::ClusterBuild::Gpu;
    b.sizes = *list;
    return b;
}

int benchCommand(int argc, char** argv) {
    auto line = parseBench(argc, argv);
    if (!line) {
        std::fprintf(stderr, "lantern bench: %s\n", line.error().c_str());
        return 2;
    }
    if (line->help) return 0;
    if (line->election) return benchElectionCommand(line->election_line, line->as_json);
    session::RenderSessionDesc& session = line->session;
    const bool as_json = line->as_json;
    if (line->stream) return benchStreamCommand(session, as_json, line->seconds, line->out_dir);
    if (line->game)
        return benchGame(session, line->frames, line->sizes.front(), as_json, line->clusters);
    if (line->tiers) return benchTiers(session, line->frames, line->sizes, as_json);
    const std::vector<Size>& sizes = line->sizes;
    const uint32_t frames = line->frames;
    json results = json::array();
    std::string device_name;
    for (const Size& size : sizes) {
        // One session per size: targets are allocated once at the largest size.
        session.renderer.max_views = 4;
        session.renderer.max_width = size.width;
        session.renderer.max_height = size.height;
        auto s = session::RenderSession::create(session);
        if (!s) {
            std::fprintf(stderr, "lantern bench: %s\n", s.error().c_str());
            return 1;
        }
        device_name = (*s)->device().info().name;
        json first;
        for (uint32_t views : {1u, 2u, 4u}) {
            json r = runRenderCase(**s, {views, size}, frames, 5);
            if (views == 1) first = r;
            const double one = first["host_frame_ms_median"].get<double>();
            const double t = r["host_frame_ms_median"].get<double>();
            r["marginal_view_cost_ratio"] =
                views == 1 || one <= 0 ? 1.0 : (t - one) / (views - 1) / one;
            results.push_back(r);
            if (!as_json) {
                std::printf(
                    "%ux%u %u view(s): host %.2f ms, GPU %.2f ms, marginal view %.2fx of the "
                    "first\n",
                    size.width, size.height, views, t, r["gpu_frame_ms_median"].get<double>(),
                    r["marginal_view_cost_ratio"].get<double>());
            }
        }
    }
    json out = {{"schema", "lantern.bench.render/1"},
                {"device", device_name},
                {"scene", session.scene.string()},
                {"results", results}};
    if (as_json) std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace lantern::app
