// `lantern bench --stream`: floor, pipeline and their ratio side by side in one run.
// The floor is what JPEG slicing and decoding alone cost on frames the game really
// draws; the pipeline is the same work done by separate host and peer processes over
// loopback, plus the copy, queueing, sending, reassembly and presenting around it. The
// ratio says how much the plumbing adds (goal ≤ 1.4x, DESIGN §5).
#include "app/StreamBench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/LocalSession.h"
#include "session/GameHost.h"
#include "stream/StreamFloor.h"
#include "telemetry/Report.h"

namespace lantern::app {

namespace {

using nlohmann::json;
using telemetry::percentile;

const std::vector<int> kQualities = {40, 50, 60, 75, 90};
constexpr double kOverheadGoal = 1.4;  // pipeline overhead / floor
constexpr double kBytesGoal = 1.1;     // sliced bytes / one whole JPEG
// Game ticks between captured frames: far enough apart that the bot's view has moved,
// within FixedClock's catch-up bound (8) so one frame() call runs them all.
constexpr uint32_t kTicksApart = 6;

struct Captured {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;
};

struct FloorPlan {
    uint32_t width, height, frames;
};

// Progress goes to stderr so that `--json` leaves stdout to the document.
void progress(const char* text) {
    std::fprintf(stderr, "lantern bench --stream: %s\n", text);
    std::fflush(stderr);
}

// Renders the default arena with one bot-driven local player and keeps `frames` views
// of each size. The GameHost is gone when this returns: the pipeline's host process
// needs the CPU (lavapipe renders on it) and its own device.
Result<std::vector<Captured>> captureFrames(const session::RenderSessionDesc& session,
                                            std::string& device_name) {
    session::GameHostDesc desc;
    desc.local_players = 1;
    desc.bots = true;
    desc.content_dir = session.scene.parent_path();
    desc.max_view_width = 1280;
    desc.max_view_height = 720;
    desc.device = session.device;
    desc.device.quiet = true;
    auto host = session::GameHost::create(desc);
    if (!host) return makeError(host.error());
    device_name = (*host)->session().device().info().name;
    std::vector<Captured> out;
    for (const FloorPlan& plan : {FloorPlan{640, 360, 8}, FloorPlan{1280, 720, 4}}) {
        const std::vector<session::ViewRect> rects = {{0, 0, plan.width, plan.height}};
        uint32_t got = 0;
        auto keep = [&](const render::CompletedFrame& f) {
            for (const render::ViewImage& v : f.images) {
                // Frames still in flight at the previous size are not this plan's.
                if (v.width != plan.width || v.height != plan.height || got >= plan.frames)
                    continue;
                out.push_back(
                    {v.width, v.height,
                     std::vector<uint8_t>(v.rgba, v.rgba + size_t{v.width} * v.height * 4)});
                ++got;
            }
        };
        for (uint32_t i = 0; got < plan.frames && i < plan.frames * 4 + 8; ++i)
            (*host)->frame(kTicksApart / 60.0, rects, nullptr, keep);
        (*host)->session().renderer().flush(keep);
        if (got < plan.frames) return makeError("the renderer returned too few views to measure");
    }
    return out;
}

Result<json> measureFloor(const std::vector<Captured>& frames, std::span<const int> qualities,
                          uint32_t width = 0, uint32_t height = 0) {
    std::vector<stream::RgbaFrameView> views;
    for (const Captured& c : frames) {
        if (width != 0 && (c.width != width || c.height != height)) continue;
        views.push_back({c.rgba.data(), c.width, c.height, size_t{c.width} * 4});
    }
    return stream::measureStreamFloor(views, qualities);
}

json percentiles(const std::vector<double>& values) {
    return {{"p50", percentile(values, 50)}, {"p95", percentile(values, 95)}};
}

const std::vector<double>& field(const std::map<std::string, std::vector<double>>& fields,
                                 const std::string& name) {
    static const std::vector<double> kNone;
    auto it = fields.find(name);
    return it == fields.end() ? kNone : it->second;
}

json qualityCounts(const std::vector<double>& qualities) {
    std::map<int, uint64_t> counts;
    for (double q : qualities) counts[int(std::lround(q))] += 1;
    json out = json::object();
    for (const auto& [q, n] : counts) out[std::to_string(q)] = n;
    return out;
}

// Per shown frame, host readback → the frame's last slice received on the peer (on the
// peer's clock): age_ms stops at the first present showing *any* slice of the frame, and
// the pacer spreads a frame's slices out, so this is when the whole picture could be up.
std::vector<double> toLastSlice(const std::map<std::string, std::vector<double>>& f) {
    const char* parts[] = {"host_copy_ms", "host_encode_ms", "host_send_ms", "network_ms",
                           "reassembly_ms"};
    std::vector<double> out = field(f, parts[0]);
    for (const char* name : parts) {
        if (field(f, name).size() != out.size()) return {};
    }
    for (size_t k = 1; k < std::size(parts); ++k) {
        const std::vector<double>& v = field(f, parts[k]);
        for (size_t i = 0; i < out.size(); ++i) out[i] += v[i];
    }
    return out;
}

// Per shown frame, the frame's last slice decoded → the present that showed it (the
// peer loop's wake, upload and present): age_ms less every part before it. Empty for
// telemetry without decoded_ms.
std::vector<double> presentPart(const std::map<std::string, std::vector<double>>& f) {
    std::vector<double> out = toLastSlice(f);
    const std::vector<double>& decoded = field(f, "decoded_ms");
    const std::vector<double>& age = field(f, "age_ms");
    if (out.empty() || decoded.size() != out.size() || age.size() != out.size()) return {};
    for (size_t i = 0; i < out.size(); ++i) out[i] = std::max(0.0, age[i] - out[i] - decoded[i]);
    return out;
}

// One peer streamed at `width`x`height` for `seconds`: overhead and its parts.
using Fields = std::map<std::string, std::vector<double>>;

// The records streamed at the size asked for: when the host falls behind, the adaptive
// controller scales the view down, and a 320x180 frame is no sample of 640x360's cost.
Fields atSize(const Fields& f, uint32_t width, uint32_t height) {
    const std::vector<double>& w = field(f, "width");
    const std::vector<double>& h = field(f, "height");
    Fields out;
    for (const auto& [name, values] : f) {
        if (values.size() != w.size() || h.size() != w.size()) continue;
        std::vector<double>& kept = out[name];
        for (size_t i = 0; i < values.size(); ++i)
            if (w[i] == width && h[i] == height) kept.push_back(values[i]);
    }
    return out;
}

json sizeCounts(const Fields& f) {
    const std::vector<double>& w = field(f, "width");
    const std::vector<double>& h = field(f, "height");
    std::map<std::string, uint64_t> counts;
    for (size_t i = 0; i < std::min(w.size(), h.size()); ++i)
        counts[std::to_string(int(w[i])) + "x" + std::to_string(int(h[i]))] += 1;
    return counts;
}

// One peer asked for `width`x`height` for `seconds`: overhead and its parts over the
// frames shown at that size (all sizes counted separately).
json summarizePipeline(const LocalSessionResult& r, uint32_t width, uint32_t height,
                       uint32_t seconds, const std::filesystem::path& dir) {
    json out = {{"width", width},
                {"height", height},
                {"seconds", seconds},
                {"run_dir", dir.string()},
                {"host_exit_code", r.host_exit_code}};
    if (r.peers.empty()) return out;
    const PeerSummary& p = r.peers.front();
    const Fields f = atSize(p.shown_fields, width, height);
    const Fields hs = atSize(r.host_stream_fields, width, height);
    json parts = json::object();
    for (const char* name : {"host_copy_ms", "host_encode_ms", "host_send_ms", "network_ms",
                             "reassembly_ms", "decode_ms", "decoded_ms"})
        parts[name] = percentiles(field(f, name));
    parts["present_ms"] = percentiles(presentPart(f));
    json drops = json::object();
    for (const auto& [reason, n] : p.drops) drops[reason] = n;
    out.update({{"peer_exit_code", p.exit_code},
                {"frames_shown", p.frames_shown},
                {"frames_shown_at_size", field(f, "age_ms").size()},
                {"sizes_shown", sizeCounts(p.shown_fields)},
                {"frames_complete", p.frames_complete},
                {"frames_partial", p.frames_partial},
                {"frames_dropped", p.frames_dropped},
                {"streamed_seconds", p.seconds},  // the peer's, from its welcome
                {"fps", p.seconds > 0 ? double(p.frames_shown) / p.seconds : 0.0},
                {"overhead_ms_p50", percentile(field(f, "age_ms"), 50)},
                {"overhead_ms_p95", percentile(field(f, "age_ms"), 95)},
                {"overhead_ms_p50_all_sizes", percentile(p.age_ms, 50)},
                {"parts_ms", parts},
                {"to_last_slice_ms_p50", percentile(toLastSlice(f), 50)},
                {"to_last_slice_ms_p95", percentile(toLastSlice(f), 95)},
                {"jpeg_bytes_per_frame_p50", percentile(field(f, "bytes"), 50)},
                {"wire_bytes_per_frame_p50", percentile(field(hs, "bytes"), 50)},
                {"slices_per_frame_p50", percentile(field(hs, "slices"), 50)},
                {"host_encode_ms", percentiles(field(hs, "encode_ms"))},
                {"host_queue_wait_ms", percentiles(field(hs, "queue_wait_ms"))},
                {"quality_median", percentile(field(f, "quality"), 50)},
                {"qualities_shown", qualityCounts(field(f, "quality"))},
                {"drops", drops}});
    return out;
}

// How the host encodes and the peer decodes one frame: "parallel" (a frame's rows split
// across idle encoder workers, slices decoded on several threads: what ships) or
// "serial" (one encoder worker and one decode thread a frame, as before), chosen for the
// child processes through LANTERN_STREAM_SERIAL.
const char* const kModes[] = {"parallel", "serial"};

// Sets LANTERN_STREAM_SERIAL for the children spawned in its lifetime, then restores it.
class SerialEnv {
public:
    explicit SerialEnv(bool serial) {
        if (const char* old = std::getenv(kName)) m_old = old;
        setenv(kName, serial ? "1" : "0", 1);
    }
    ~SerialEnv() {
        if (m_old)
            setenv(kName, m_old->c_str(), 1);
        else
            unsetenv(kName);
    }
    SerialEnv(const SerialEnv&) = delete;
    SerialEnv& operator=(const SerialEnv&) = delete;

private:
    static constexpr const char* kName = "LANTERN_STREAM_SERIAL";
    std::optional<std::string> m_old;
};

Result<json> runPipeline(const StreamBenchOptions& o, uint32_t width, uint32_t height,
                         const std::string& mode) {
    const SerialEnv env(mode == "serial");
    LocalSessionDesc d;
    d.peers = 1;
    d.seconds = o.seconds;  // a thin peer's --seconds runs from its Welcome
    d.headless = true;
    d.width = width;
    d.height = height;
    // The tier forced: the policy then keeps full scale (session/TierInPlay.h), so the views
    // are streamed at the size asked for; a CPU host would draw 1280x720 at 0.375.
    d.host_args = {"--tier", "raster"};
    d.out_dir = o.out_dir / (std::to_string(width) + "x" + std::to_string(height) +
                             (mode == "serial" ? "-serial" : ""));
    auto r = runLocalSession(d);
    if (!r) return makeError(r.error());
    json out = summarizePipeline(*r, width, height, o.seconds, d.out_dir);
    out["mode"] = mode;
    return out;
}

const json* floorRow(const json& floor, uint32_t width, uint32_t height, int quality) {
    for (const json& row : floor)
        if (row["width"] == width && row["height"] == height && row["quality"] == quality)
            return &row;
    return nullptr;
}

double safeRatio(double a, double b) {
    return b > 0 ? a / b : 0.0;
}

// Overhead against the floor at the same size and the quality the pipeline mostly showed.
// A quality off the measured grid is measured exactly (and added to `floor`) rather than
// compared against a neighbour.
Result<json> ratioRow(const json& pipe, const std::vector<Captured>& frames, json& floor) {
    const uint32_t w = pipe["width"], h = pipe["height"];
    const int q = std::clamp(int(std::lround(pipe.value("quality_median", 0.0))),
                             stream::kMinQuality, stream::kMaxQuality);
    if (floorRow(floor, w, h, q) == nullptr) {
        const int one[] = {q};
        auto extra = measureFloor(frames, one, w, h);
        if (!extra) return makeError(extra.error());
        for (json row : (*extra)["results"]) {
            row["extra"] = true;  // measured for this ratio, off the standard grid
            floor.push_back(row);
        }
    }
    const json& f = *floorRow(floor, w, h, q);
    const double p50 = safeRatio(pipe.value("overhead_ms_p50", 0.0), f["floor_ms_p50"]);
    const double p95 = safeRatio(pipe.value("overhead_ms_p95", 0.0), f["floor_ms_p95"]);
    const double bytes = f["bytes_ratio"];
    const double last50 = pipe.value("to_last_slice_ms_p50", 0.0);
    const double last95 = pipe.value("to_last_slice_ms_p95", 0.0);
    return json{{"width", w},
                {"height", h},
                {"mode", pipe.value("mode", "parallel")},
                {"quality", q},
                {"floor_ms_p50", f["floor_ms_p50"]},
                {"floor_ms_p95", f["floor_ms_p95"]},
                {"overhead_ms_p50", pipe.value("overhead_ms_p50", 0.0)},
                {"overhead_ms_p95", pipe.value("overhead_ms_p95", 0.0)},
                {"ratio_p50", p50},
                {"ratio_p95", p95},
                {"goal", kOverheadGoal},
                {"goal_met", p50 > 0 && p50 <= kOverheadGoal && p95 <= kOverheadGoal},
                {"to_last_slice_ms_p50", last50},
                {"to_last_slice_ms_p95", last95},
                {"to_last_slice_ratio_p50", safeRatio(last50, f["floor_ms_p50"])},
                {"to_last_slice_ratio_p95", safeRatio(last95, f["floor_ms_p95"])},
                {"sliced_bytes_mean", f["sliced_bytes_mean"]},
                {"whole_bytes_mean", f["whole_bytes_mean"]},
                {"bytes_ratio", bytes},
                {"bytes_goal", kBytesGoal},
                {"bytes_goal_met", bytes <= kBytesGoal}};
}

const char* kNotes =
    "floor: one core slices (JpegSlicer, 4:2:0, default slice budget) and decodes every slice "
    "of the same real arena frames, no network; floor_ms = encode + decode of one frame, "
    "nearest-rank percentiles. pipeline: `lantern host --headless` and one `lantern join "
    "--bot --headless` on loopback, separate processes; overhead = the peer's age_ms "
    "(host readback available -> presented on the peer, render excluded, host clock mapped "
    "to the peer's), linear-interpolated percentiles of shown frames; parts are the peer's "
    "per-frame breakdown (copy + encode + send + network + reassembly + decoded + present = age; "
    "decoded_ms: last slice received -> the frame's last slice decoded; present_ms: the rest, "
    "the peer loop's wake, upload and present; decode_ms: CPU time summed over decode threads, "
    "partly under reassembly); pipeline figures use only the frames shown at the size asked for "
    "(sizes_shown counts all: the controller scales a view down when the host falls behind). "
    "The host renders on the same CPU while it streams (lavapipe), so "
    "the pipeline competes for cores the floor had to itself. ratio: overhead / floor at the "
    "same size and the pipeline's median quality; goal_met needs p50 and p95 both <= goal. "
    "age_ms ends at the first present showing any slice of the frame; the host paces a "
    "frame's slices at the link estimate (8 Mbit/s before the first reports), so "
    "to_last_slice_ms (readback -> last slice received = copy + encode + send + network + "
    "reassembly) says when the whole frame was there, and is given with its own ratio "
    "(informational, not the goal). "
    "bytes_ratio: sliced JPEG bytes (tables excluded, sent once per quality) / one whole "
    "JPEG of the frame. mode: each size is streamed twice in the same run, \"parallel\" "
    "(what ships: the host's encoder pool splits one frame's MCU rows across idle workers, the "
    "peer decodes slices on min(4, cores - 1) threads) and \"serial\" (LANTERN_STREAM_SERIAL=1: "
    "one worker encodes a frame, one thread decodes); goal_met counts the parallel rows.";

void printRatios(const json& ratios) {
    std::printf("\nratio (overhead / floor, goal <= %.1fx; bytes sliced / whole, goal <= %.1fx):\n",
                kOverheadGoal, kBytesGoal);
    for (const json& r : ratios) {
        std::printf(
            "%4ux%-5u %-8s q%d: p50 %.2fx p95 %.2fx %s (to last slice: p50 %.2fx p95 %.2fx); "
            "bytes %.3fx %s\n",
            r["width"].get<uint32_t>(), r["height"].get<uint32_t>(),
            r.value("mode", "parallel").c_str(), r["quality"].get<int>(),
            r["ratio_p50"].get<double>(), r["ratio_p95"].get<double>(),
            r["goal_met"].get<bool>() ? "met" : "NOT met",
            r["to_last_slice_ratio_p50"].get<double>(), r["to_last_slice_ratio_p95"].get<double>(),
            r["bytes_ratio"].get<double>(), r["bytes_goal_met"].get<bool>() ? "met" : "NOT met");
    }
}

void printTable(const json& out) {
    std::printf("lantern bench --stream on %s (%u hardware threads)\n",
                out["device"].get<std::string>().c_str(), out["cpu_threads"].get<uint32_t>());
    std::printf("\nfloor (one core, encode + decode):\n%-10s %4s %10s %10s %10s %10s %8s %7s\n",
                "size", "q", "enc p50", "dec p50", "floor p50", "floor p95", "bytes x", "PSNR");
    for (const json& r : out["floor"]) {
        std::printf("%4ux%-5u %4d %8.2fms %8.2fms %8.2fms %8.2fms %7.3fx %5.1fdB%s\n",
                    r["width"].get<uint32_t>(), r["height"].get<uint32_t>(),
                    r["quality"].get<int>(), r["encode_ms_p50"].get<double>(),
                    r["decode_ms_p50"].get<double>(), r["floor_ms_p50"].get<double>(),
                    r["floor_ms_p95"].get<double>(), r["bytes_ratio"].get<double>(),
                    r["psnr_db_mean"].get<double>(), r.value("extra", false) ? " (extra)" : "");
    }
    std::printf("\npipeline (host readback -> shown on the peer):\n");
    for (const json& p : out["pipeline"]) {
        std::printf(
            "%4ux%-5u %-8s %llu shown (%llu at this size), %.1f fps, overhead p50 %.2f ms p95 "
            "%.2f ms, to last slice p50 %.2f ms, %.1f KB/frame, quality median %.0f\n",
            p["width"].get<uint32_t>(), p["height"].get<uint32_t>(),
            p.value("mode", "parallel").c_str(), (unsigned long long)p.value("frames_shown", 0ull),
            (unsigned long long)p.value("frames_shown_at_size", 0ull), p.value("fps", 0.0),
            p.value("overhead_ms_p50", 0.0), p.value("overhead_ms_p95", 0.0),
            p.value("to_last_slice_ms_p50", 0.0), p.value("jpeg_bytes_per_frame_p50", 0.0) / 1024.0,
            p.value("quality_median", 0.0));
        if (!p.contains("parts_ms")) continue;
        std::printf("          parts p50:");
        for (const auto& [name, v] : p["parts_ms"].items())
            std::printf(" %s %.2f", name.c_str(), v["p50"].get<double>());
        std::printf("\n");
    }
    printRatios(out["ratio"]);
    std::printf("\nrun folder: %s\n", out["run_dir"].get<std::string>().c_str());
}

// One pipeline run and its ratio; false when it failed or showed nothing.
bool runOnePipeline(const StreamBenchOptions& o, const std::vector<Captured>& frames,
                    const FloorPlan& size, const std::string& mode, json& out) {
    char text[160];
    std::snprintf(text, sizeof text, "pipeline: one thin peer at %ux%u for %u s, %s", size.width,
                  size.height, o.seconds, mode.c_str());
    progress(text);
    auto pipe = runPipeline(o, size.width, size.height, mode);
    if (!pipe) {
        out["pipeline"].push_back({{"width", size.width},
                                   {"height", size.height},
                                   {"mode", mode},
                                   {"error", pipe.error()}});
        return false;
    }
    out["pipeline"].push_back(*pipe);
    if (pipe->value("frames_shown_at_size", 0ull) == 0) return false;
    auto ratio = ratioRow(*pipe, frames, out["floor"]);
    if (!ratio) {
        progress(ratio.error().c_str());
        return false;
    }
    out["ratio"].push_back(*ratio);
    return true;
}

// Pipeline runs and their ratios, each size in both modes; false when a run failed or
// showed nothing.
bool runPipelines(const StreamBenchOptions& o, const std::vector<Captured>& frames, json& out) {
    bool ok = true;
    for (const FloorPlan& size : {FloorPlan{640, 360, 0}, FloorPlan{1280, 720, 0}}) {
        for (const char* mode : kModes) ok = runOnePipeline(o, frames, size, mode, out) && ok;
    }
    return ok;
}

}  // namespace

int benchStream(const StreamBenchOptions& o) {
    progress("capturing arena frames (8 at 640x360, 4 at 1280x720)");
    std::string device_name;
    auto frames = captureFrames(o.session, device_name);
    if (!frames) {
        std::fprintf(stderr, "lantern bench: %s\n", frames.error().c_str());
        return 1;
    }
    progress("floor: slice encode + decode at q40..90");
    auto floor = measureFloor(*frames, kQualities);
    if (!floor) {
        std::fprintf(stderr, "lantern bench: %s\n", floor.error().c_str());
        return 1;
    }
    json out = {{"kind", "bench_stream"},
                {"schema", "lantern.bench.stream/1"},
                {"device", device_name},
                {"cpu_threads", std::thread::hardware_concurrency()},
                {"scene", o.session.scene.string()},
                {"qualities", kQualities},
                {"seconds_per_pipeline", o.seconds},
                {"run_dir", std::filesystem::absolute(o.out_dir).string()},
                {"subsampling", (*floor)["subsampling"]},
                {"slice_budget", (*floor)["slice_budget"]},
                {"floor", (*floor)["results"]},
                {"pipeline", json::array()},
                {"ratio", json::array()}};
    const bool ok = runPipelines(o, *frames, out);
    bool all_met = !out["ratio"].empty();
    bool bytes_met = !out["ratio"].empty();
    for (const json& r : out["ratio"]) {
        if (r.value("mode", "parallel") != "parallel") continue;
        all_met = all_met && r["goal_met"].get<bool>();
        bytes_met = bytes_met && r["bytes_goal_met"].get<bool>();
    }
    out["goal_met"] = all_met;
    out["bytes_goal_met"] = bytes_met;
    out["notes"] = kNotes;
    if (o.json)
        std::cout << out.dump(2) << "\n";
    else
        printTable(out);
    if (!ok) std::fprintf(stderr, "lantern bench: a pipeline run failed or showed no frames\n");
    return ok ? 0 : 1;
}

}  // namespace lantern::app
