#include "app/GameFrameBench.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "session/GameHost.h"
#include "session/SplitLayout.h"

namespace lantern::app {

namespace {

using nlohmann::json;

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Variant {
    const char* name;
    render::RenderToggles toggles;
};

render::RenderToggles toggles(bool point_lights, bool shadow_cache, bool coarse_lods) {
    render::RenderToggles t;
    t.point_lights = point_lights;
    t.static_shadow_cache = shadow_cache;
    t.coarse_lods = coarse_lods;
    return t;
}

// full_detail: all_lights with every draw at its full level of detail, so what the coarse
// levels save is measured side by side in one process (this VM's load comes in bursts).
const Variant kVariants[] = {
    {"all_lights", toggles(true, true, true)},
    {"no_point_lights", toggles(false, true, true)},
    {"shadow_redrawn", toggles(true, false, true)},
    {"full_detail", toggles(true, true, false)},
};
constexpr size_t kVariantCount = std::size(kVariants);

struct Samples {
    std::vector<double> host, gpu, shadow, views_pass, gbuffer, tonemap, readback;
    std::vector<double> light_entries, max_lights_per_cluster, cpu_record, cpu_clusters;
    // Per view v, per frame: its G-buffer pass, its whole pass, and what it drew.
    std::vector<std::vector<double>> view_gbuffer, view_pass;
    std::vector<std::vector<render::FrameTimings::ViewDraws>> view_draws;
    // The light-cluster build (GameFrameBench's gpuclusters keys): its GPU time, and how many
    // frames built them by compute.
    std::vector<double> clusters;
    size_t gpu_cluster_frames = 0;
};

// The median frame's of one count (the players move: each frame draws another set).
template <class Field>
double medianOf(const std::vector<render::FrameTimings::ViewDraws>& frames, Field field) {
    std::vector<double> v;
    for (const auto& d : frames) v.push_back(double(d.*field));
    return median(v);
}

json perView(const Samples& s) {
    json views = json::array();
    for (size_t v = 0; v < s.view_gbuffer.size(); ++v) {
        json j = {{"gbuffer_ms_median", median(s.view_gbuffer[v])},
                  {"view_ms_median", median(s.view_pass[v])}};
        if (v < s.view_draws.size()) {
            using D = render::FrameTimings::ViewDraws;
            const auto& d = s.view_draws[v];
            j["draws_median"] = {{"opaque", medianOf(d, &D::opaque)},
                                 {"masked", medianOf(d, &D::masked)},
                                 {"blended", medianOf(d, &D::blended)},
                                 {"coarse", medianOf(d, &D::coarse)}};
            j["triangles_median"] = {{"opaque", medianOf(d, &D::opaque_triangles)},
                                     {"masked", medianOf(d, &D::masked_triangles)},
                                     {"blended", medianOf(d, &D::blended_triangles)}};
        }
        views.push_back(j);
    }
    return views;
}

json summary(const Samples& s) {
    return {{"host_frame_ms_median", median(s.host)},
            {"gpu_frame_ms_median", median(s.gpu)},
            {"gpu_pass_ms_median",
             {{"shadow", median(s.shadow)},
              {"views_all", median(s.views_pass)},
              {"gbuffer_all", median(s.gbuffer)},
              {"tonemap_all", median(s.tonemap)},
              {"readback_all", median(s.readback)}}},
            // Light indices in every view's clusters, and the most in one cluster.
            {"light_entries_median", median(s.light_entries)},
            {"max_lights_per_cluster_median", median(s.max_lights_per_cluster)},
            // CPU: render()'s filling and recording, and of it the light-cluster build.
            {"cpu_record_ms_median", median(s.cpu_record)},
            {"cpu_clusters_ms_median", median(s.cpu_clusters)},
            {"per_view", perView(s)},
            {"frames", s.host.size()}};
}

}  // namespace

json benchGameFrames(const GameFrameBenchOptions& o, uint32_t views) {
    session::GameHostDesc desc;
    desc.local_players = views;
    desc.max_view_width = o.width;
    desc.max_view_height = o.height;
    desc.bots = true;
    desc.content_dir = std::filesystem::path(o.session.scene).parent_path();
    desc.device = o.session.device;
    desc.device.quiet = true;
    desc.renderer = o.session.renderer;
    auto host = session::GameHost::create(desc);
    if (!host) return {{"views", views}, {"error", host.error()}};
    const uint32_t cols = views == 1 ? 1 : 2, rows = views <= 2 ? 1 : 2;
    const auto rects = session::splitLayout(views, o.width * cols, o.height * rows);
    render::Renderer& renderer = (*host)->session().renderer();

    // Frame number → variant, so GPU timings land where they belong.
    std::map<uint64_t, size_t> variant_of;
    Samples samples[kVariantCount];
    auto collect = [&](const render::CompletedFrame& f) {
        const auto it = variant_of.find(f.frame);
        if (it == variant_of.end() || !f.timings.valid) return;
        Samples& s = samples[it->second];
        const auto& t = f.timings;
        s.gpu.push_back(t.gpu_total_ms);
        s.shadow.push_back(t.shadow_ms);
        s.light_entries.push_back(double(t.light_entries));
        s.max_lights_per_cluster.push_back(double(t.max_lights_per_cluster));
        s.cpu_record.push_back(t.cpu_record_ms);
        s.cpu_clusters.push_back(t.cpu_clusters_ms);
        s.clusters.push_back(t.clusters_ms);
        s.gpu_cluster_frames += t.gpu_clusters ? 1 : 0;
        s.view_draws.resize(t.view_draws.size());
        for (size_t v = 0; v < t.view_draws.size(); ++v) s.view_draws[v].push_back(t.view_draws[v]);
        s.view_gbuffer.resize(t.forward_ms.size());
        s.view_pass.resize(t.forward_ms.size());
        double pass = 0, gb = 0, tm = 0, rb = 0;
        for (size_t v = 0; v < t.forward_ms.size(); ++v) {
            s.view_gbuffer[v].push_back(t.gbuffer_ms[v]);
            s.view_pass[v].push_back(t.forward_ms[v]);
            pass += t.forward_ms[v];
            gb += t.gbuffer_ms[v];
            tm += t.tonemap_ms[v];
            rb += t.readback_ms[v];
        }
        s.views_pass.push_back(pass);
        s.gbuffer.push_back(gb);
        s.tonemap.push_back(tm);
        s.readback.push_back(rb);
        variant_of.erase(it);
    };
    render::RenderToggles first = kVariants[0].toggles;
    first.cluster_build = o.clusters;
    renderer.setToggles(first);  // the warm-up compiles the build the variants use
    // Warm-up: every pipeline compiled, the shadow cache filled.
    for (uint32_t i = 0; i < 8; ++i) (*host)->frame(1.0 / 60.0, rects, nullptr, collect);
    // Turns of kBlock frames per variant; the first kSettle of a turn are not measured
    // (frames of the previous variant are still in flight when the switch is made).
    constexpr uint32_t kBlock = 6, kSettle = 2;
    const uint32_t turns = (o.frames + (kBlock - kSettle) - 1) / (kBlock - kSettle);
    auto last = std::chrono::steady_clock::now();
    for (uint32_t turn = 0; turn < turns; ++turn) {
        for (size_t v = 0; v < kVariantCount; ++v) {
            render::RenderToggles t = kVariants[v].toggles;
            t.cluster_build = o.clusters;
            renderer.setToggles(t);
            for (uint32_t i = 0; i < kBlock; ++i) {
                const bool measured = i >= kSettle;
                if (measured) variant_of[renderer.nextFrame()] = v;
                (*host)->frame(1.0 / 60.0, rects, nullptr, collect);
                const auto now = std::chrono::steady_clock::now();
                if (measured) {
                    samples[v].host.push_back(
                        std::chrono::duration<double, std::milli>(now - last).count());
                }
                last = now;
            }
        }
    }
    renderer.flush(collect);
    renderer.setToggles({});
    json out = {{"views", views}, {"view_width", rects[0].width}, {"view_height", rects[0].height}};
    for (size_t v = 0; v < kVariantCount; ++v) out[kVariants[v].name] = summary(samples[v]);
    // The light-cluster build: which one ran ("gpu" when every measured frame built them by
    // compute, "cpu" when none did) and its GPU time beside the other passes.
    for (size_t v = 0; v < kVariantCount; ++v) {
        const Samples& s = samples[v];
        json& j = out[kVariants[v].name];
        j["gpu_pass_ms_median"]["clusters"] = median(s.clusters);
        j["cluster_build"] = s.gpu_cluster_frames == 0                   ? "cpu"
                             : s.gpu_cluster_frames == s.clusters.size() ? "gpu"
                                                                         : "mixed";
    }
    out["cluster_build"] = out["all_lights"]["cluster_build"];
    const double all = out["all_lights"]["gpu_frame_ms_median"].get<double>();
    const double none = out["no_point_lights"]["gpu_frame_ms_median"].get<double>();
    out["lights_ratio"] = none > 0 ? all / none : 0.0;
    out["shadow_ms_cached"] = out["all_lights"]["gpu_pass_ms_median"]["shadow"];
    out["shadow_ms_redrawn"] = out["shadow_redrawn"]["gpu_pass_ms_median"]["shadow"];
    return out;
}

}  // namespace lantern::app
