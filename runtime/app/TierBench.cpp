#include "app/TierBench.h"

#include <algorithm>
#include <cstdio>
#include <iostream>

#include "app/RestirErrorMap.h"
#include "render/Camera.h"
#include "session/ReferenceRender.h"
#include "session/TierCalibration.h"
#include "tier/TierPolicy.h"

namespace lantern::app {

namespace {

using nlohmann::json;

// Every size's cases for the tiers in `possible`; false (and the message) on failure.
bool measureSize(session::RenderSessionDesc desc, Size size, uint32_t frames,
                 const std::vector<tier::Possibility>& possible, json& tiers, bool as_json) {
    desc.renderer.max_views = 4;
    desc.renderer.max_width = size.width;
    desc.renderer.max_height = size.height;
    auto s = session::RenderSession::create(desc);
    if (!s) {
        std::fprintf(stderr, "lantern bench: %s\n", s.error().c_str());
        return false;
    }
    for (size_t t = 0; t < possible.size(); ++t) {
        if (!possible[t].possible) continue;
        const tier::Tier which = possible[t].tier;
        if (which == tier::Tier::RtShadows && !(*s)->renderer().rtShadowsAvailable()) continue;
        if (which == tier::Tier::RestirDi && !(*s)->renderer().restirAvailable()) continue;
        if (which == tier::Tier::RestirGi && !(*s)->renderer().restirGiAvailable()) continue;
        session::applyTier((*s)->renderer(), which);
        tiers[t]["rt_path"] =
            which == tier::Tier::Raster ? "none" : vk::rayPathName((*s)->renderer().rtPath());
        for (uint32_t views : {1u, 4u}) {
            json r = runRenderCase(**s, {views, size}, frames, 5);
            if (!as_json)
                std::printf("%-10s %ux%u %u view(s): host %.2f ms, GPU %.2f ms\n",
                            tier::tierName(possible[t].tier), size.width, size.height, views,
                            r["host_frame_ms_median"].get<double>(),
                            r["gpu_frame_ms_median"].get<double>());
            tiers[t]["cases"].push_back(std::move(r));
        }
    }
    return true;
}

// The tiers this build draws and can compare with the reference (session::applyTier switches
// to them): relmseSeries is the same call for every tier.
bool drawnTier(tier::Tier t, const render::Renderer& r) {
    return t == tier::Tier::Raster || (t == tier::Tier::RtShadows && r.rtShadowsAvailable()) ||
           (t == tier::Tier::RestirDi && r.restirAvailable());
}

double medianOf(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// The frames of a still camera over which restir-di's reservoirs fill (M reaches its cap of
// 20 x the current in about that many), and the last ones whose per-frame relMSE counts.
constexpr uint32_t kRestirFrames = 16;
constexpr uint32_t kRestirJudged = 8;

// The luminance of every pixel in all three channels: relMSE on it leaves out the error of
// colour alone (one light sample of one colour where lights of several colours meet).
ImageF luminanceOf(const ImageF& in) {
    ImageF out = in;
    for (size_t i = 0; i + 2 < out.rgb.size(); i += 3) {
        const float y = 0.2126f * in.rgb[i] + 0.7152f * in.rgb[i + 1] + 0.0722f * in.rgb[i + 2];
        out.rgb[i] = out.rgb[i + 1] = out.rgb[i + 2] = y;
    }
    return out;
}

// One restir-di setting's kRestirFrames still frames against the reference: each frame's
// relMSE alone, and over the judged (last) frames the median of each frame's luminance relMSE
// and the relMSE of their mean image. The mean's error is what no frame count removes (bias,
// and the reference's own noise) plus the frames' variance over kRestirJudged (less where
// temporal reuse correlates them); the luminance error leaves out colour noise. `frames`
// gets every frame's image (the error map's).
Result<json> restirSeries(session::RenderSession& s, const session::ReferenceKey& key,
                          const ImageF& reference, std::vector<ImageF>& frames) {
    render::Renderer& renderer = s.renderer();
    // Every setting starts cold: a frame without restir-di drops the reservoir histories
    // (before, each setting inherited the last one's, so the unbiased mode started converged).
    session::applyTier(renderer, tier::Tier::Raster);
    if (auto cold = session::renderHdr(s, key.camera, key.width, key.height); !cold)
        return makeError(cold.error());
    session::applyTier(renderer, tier::Tier::RestirDi);
    const double exposure = renderer.desc().exposure;
    const ImageF reference_luma = luminanceOf(reference);
    std::vector<double> series, luma;
    ImageF mean = ImageF::make(reference.width, reference.height);
    renderer.resetRestirRays();  // renderHdr flushes: no frame in flight here or after
    for (uint32_t f = 0; f < kRestirFrames; ++f) {
        auto image = session::renderHdr(s, key.camera, key.width, key.height);
        if (!image) return makeError(image.error());
        auto e = relMse(*image, reference, exposure);
        if (!e) return makeError(e.error());
        series.push_back(*e);
        frames.push_back(*image);
        if (f + kRestirJudged < kRestirFrames) continue;
        auto l = relMse(luminanceOf(*image), reference_luma, exposure);
        if (!l) return makeError(l.error());
        luma.push_back(*l);
        for (size_t i = 0; i < mean.rgb.size(); ++i) mean.rgb[i] += image->rgb[i] / kRestirJudged;
    }
    auto of_mean = relMse(mean, reference, exposure);
    if (!of_mean) return makeError(of_mean.error());
    const std::vector<double> last(series.end() - kRestirJudged, series.end());
    const double pixels = double(key.width) * key.height * kRestirFrames;
    return json{{"per_frame", series},
                {"rays_per_pixel", double(renderer.restirRaysTraced()) / pixels},
                {"median", medianOf(last)},
                {"luminance_median", medianOf(luma)},
                {"of_mean", *of_mean}};
}

// How much of the ratio is the judge's own noise. The reference's relMSE against one of
// kFineSpp times its samples (the error map's "reference_noise": the reference's own error,
// the fine one's 1/kFineSpp of it beside) is what an independent reference adds to every
// per-frame relMSE (E[(x - ref)^2] = E[(x - truth)^2] + E[(ref - truth)^2]); "corrected"
// subtracts it from both sides of the ratio, "vs_fine" is the ratio against the fine
// reference itself. Both stay beside the raw relmse_ratio, which is the goal's figure.
json judgeNoise(const json& restir, double ris, double reuse) {
    const json& map = restir["error_map"];
    json out = json::object();
    if (!map.contains("reference_noise") || !map.contains("ris") || !map.contains("restir"))
        return out;
    const double noise = map["reference_noise"].get<double>();
    out["reference_noise"] = noise;
    out["reference_noise_share_of_restir"] = reuse > 0.0 ? noise / reuse : 0.0;
    out["relmse_ratio_corrected"] = reuse > noise ? (ris - noise) / (reuse - noise) : 0.0;
    const double ris_fine = map["ris"].value("relmse_vs_fine", 0.0);
    const double reuse_fine = map["restir"].value("relmse_vs_fine", 0.0);
    out["relmse_ratio_vs_fine"] = reuse_fine > 0.0 ? ris_fine / reuse_fine : 0.0;
    return out;
}

// restir-di against the reference: RIS alone (temporal and spatial reuse off) against the
// tier's reuse, biased (the default) and unbiased, each frame's relMSE alone; the median of
// the last kRestirJudged frames of each and their ratio (the goal: ReSTIR >= 10x
// lower) at equal rays per pixel. Rays are counted, not assumed (RenderToggles::
// restir_count_rays: every shadow ray a pass traces, over every pixel of the 16 frames, sky
// included): RIS alone traces at most one a pixel (its kept candidate's), the biased reuse too
// (RestirSettings::final_visibility), on a few more pixels (`rays_restir_over_ris`;
// `relmse_ratio_per_ray` divides the ratio by it); the unbiased mode traces ~10x more (a ray
// per merged neighbour and per pass's result): its ratio is not at equal rays. Returns the "restir"
// object; "relmse" of the tier is its biased reuse median; "error_map": where the error lives
// (RestirErrorMap.h).
json restirRelmse(session::RenderSession& s, const session::ReferenceKey& key,
                  const ImageF& reference) {
    render::Renderer& renderer = s.renderer();
    const render::RenderToggles before = renderer.toggles();
    json out = {{"frames", kRestirFrames},
                {"judged_last_frames", kRestirJudged},
                {"temporal", before.restir_temporal},
                {"spatial_passes", before.restir_spatial_passes}};
    // rays: 1 the tier's one ray a pixel (final visibility), 3 the earlier design's kept
    // candidate + temporal winner + final ray.
    struct Mode {
        const char* name;
        bool temporal;
        bool spatial;
        bool unbiased;
        int rays = 1;
    };
    std::vector<ModeFrames> frames;
    // After the judged three (their frame seeds as before): each reuse alone, what temporal
    // and spatial reuse each bring, and the three-ray design of before (diagnostics, not in
    // the ratio).
    for (const Mode m :
         {Mode{"restir", true, true, false}, Mode{"restir_unbiased", true, true, true},
          Mode{"ris", false, false, false}, Mode{"temporal_only", true, false, false},
          Mode{"spatial_only", false, true, false}, Mode{"restir_3rays", true, true, false, 3},
          Mode{"temporal_only_3rays", true, false, false, 3}}) {
        render::RenderToggles t = before;
        t.restir_temporal = m.temporal && before.restir_temporal;
        t.restir_spatial_passes = m.spatial ? before.restir_spatial_passes : 0;
        t.restir_unbiased = m.unbiased;
        t.restir_final_visibility = m.rays == 1;
        t.restir_count_rays = true;
        renderer.setToggles(t);
        frames.push_back({m.name, {}});
        auto series = restirSeries(s, key, reference, frames.back().frames);
        renderer.setToggles(before);
        if (!series) {
            out["error"] = series.error();
            return out;
        }
        const std::string name = m.name;
        out["relmse_per_frame_" + name] = (*series)["per_frame"];
        out["relmse_" + name] = (*series)["median"];
        out["relmse_luminance_" + name] = (*series)["luminance_median"];
        out["relmse_of_mean_" + name] = (*series)["of_mean"];
        out["rays_per_pixel_" + name] = (*series)["rays_per_pixel"];
    }
    const double ris = out["relmse_ris"].get<double>();
    const double restir = out["relmse_restir"].get<double>();
    const double unbiased = out["relmse_restir_unbiased"].get<double>();
    out["relmse_ratio"] = restir > 0.0 ? ris / restir : 0.0;
    out["relmse_ratio_unbiased"] = unbiased > 0.0 ? ris / unbiased : 0.0;
    // Both trace at most one ray a pixel, the reuse on a few more pixels (RIS alone traces none
    // where its kept candidate has no light): the ratio were RIS's error to fall in proportion
    // to its rays, the conservative figure.
    const double ray_share = out["rays_per_pixel_restir"].get<double>() /
                             std::max(out["rays_per_pixel_ris"].get<double>(), 1e-9);
    out["rays_restir_over_ris"] = ray_share;
    out["relmse_ratio_per_ray"] = restir > 0.0 ? ris / restir / std::max(ray_share, 1.0) : 0.0;
    out["error_map"] = restirErrorMap(s, key, reference, frames, kRestirJudged);
    out["judge"] = judgeNoise(out, ris, restir);
    renderer.setToggles(before);
    return out;
}

// The reference of the scene's first orbit camera at 160x90 (from the cache where it is; "ms"
// is a warm draw's wall time, fence to fence, "load_ms" the cache's or first draw's), and each
// drawn tier's relMSE against it (its direct light: the same one-frame HDR target). Returns the
// "reference" object; fills tiers[t]["relmse"].
json referenceAndRelmse(session::RenderSessionDesc desc, json& tiers,
                        const std::vector<tier::Possibility>& possible) {
    desc.renderer.max_views = 1;
    desc.renderer.max_width = session::kReferenceWidth;
    desc.renderer.max_height = session::kReferenceHeight;
    desc.renderer.passes = render::PassKind::Compute;  // the reference writes hdr from compute
    desc.renderer.debug_hdr_readback = true;
    json out = {{"width", session::kReferenceWidth},
                {"height", session::kReferenceHeight},
                {"epsilon", kRelMseEpsilon}};
    auto s = session::RenderSession::create(desc);
    if (!s) {
        out["error"] = s.error();
        return out;
    }
    const SceneData& scene = (*s)->scene();
    const render::Camera camera = render::orbitCameras(scene.bounds_min, scene.bounds_max, 1)[0];
    auto key = session::referenceKeyFor(**s, camera);
    if (!key) {
        out["error"] = key.error();
        return out;
    }
    const session::ReferenceCache cache(session::defaultReferenceCacheDir());
    auto ref = session::referenceImage(**s, *key, &cache);
    if (!ref) {
        out["error"] = ref.error();
        return out;
    }
    // Its draw time warm (a first draw compiles the pipeline on lavapipe): the second of two.
    // The two draws have their own seeds (the frame's): their relMSE is twice a reference's
    // own (the emissive triangles' samples; point lights and the sun are exact).
    double draw_ms = 0.0;
    std::vector<ImageF> draws;
    for (int i = 0; i < 2; ++i) {
        auto drawn = session::referenceImage(**s, *key, nullptr);
        if (!drawn) continue;
        draw_ms = drawn->ms;
        draws.push_back(std::move(drawn->image));
    }
    if (draws.size() == 2) {
        if (auto e = relMse(draws[0], draws[1], desc.renderer.exposure))
            out["relmse_two_seeds"] = *e;
    }
    out["spp"] = key->spp;
    out["ms"] = draw_ms;
    out["cached"] = ref->cached;
    out["load_ms"] = ref->ms;
    out["cache_file"] = cache.pathOf(*key).string();
    for (size_t t = 0; t < possible.size(); ++t) {
        if (!possible[t].possible || !drawnTier(possible[t].tier, (*s)->renderer())) continue;
        if (possible[t].tier == tier::Tier::RestirDi) {
            json r = restirRelmse(**s, *key, ref->image);
            if (r.contains("relmse_restir")) tiers[t]["relmse"] = r["relmse_restir"];
            if (r.contains("error")) tiers[t]["relmse_error"] = r["error"];
            tiers[t]["restir"] = std::move(r);
            continue;
        }
        auto e = session::relmseAgainstReference(**s, possible[t].tier, *key, ref->image);
        if (e)
            tiers[t]["relmse"] = *e;
        else
            tiers[t]["relmse_error"] = e.error();
    }
    return out;
}

}  // namespace

int benchTiers(const session::RenderSessionDesc& given, uint32_t frames,
               const std::vector<Size>& sizes, bool as_json) {
    session::RenderSessionDesc session = given;
    session.device.ray_tracing = vk::RayTracing::On;  // every tier the device can draw is measured
    vk::DeviceDesc probe = session.device;
    probe.quiet = true;
    auto device = vk::Device::create(probe);
    if (!device) {
        std::fprintf(stderr, "lantern bench: %s\n", device.error().c_str());
        return 1;
    }
    const vk::PhysicalDeviceInfo info = (*device)->info();
    device->reset();
    const auto possible = tier::possibleTiers(session::tierCapabilities(info));
    json tiers = json::array();
    for (const auto& p : possible) {
        tiers.push_back({{"tier", tier::tierName(p.tier)},
                         {"possible", p.possible},
                         {"rt_path", tier::rtPathName(p.path)},
                         {"reason", p.reason},
                         {"cases", json::array()}});
    }
    for (const Size& size : sizes)
        if (!measureSize(session, size, frames, possible, tiers, as_json)) return 1;
    const json reference = referenceAndRelmse(session, tiers, possible);
    if (!as_json) {
        if (reference.contains("error"))
            std::printf("reference: %s\n", reference["error"].get<std::string>().c_str());
        else
            std::printf("reference 160x90: %.1f ms%s\n", reference["ms"].get<double>(),
                        reference["cached"].get<bool>() ? " (cached)" : "");
        for (const auto& t : tiers) {
            if (t.contains("relmse"))
                std::printf("%-10s relMSE vs reference %.5f\n",
                            t["tier"].get<std::string>().c_str(), t["relmse"].get<double>());
            if (t.contains("restir") && t["restir"].contains("relmse_ratio"))
                std::printf("%-10s RIS alone %.5f, ReSTIR %.5f: %.1fx lower (goal 10x)\n", "",
                            t["restir"]["relmse_ris"].get<double>(),
                            t["restir"]["relmse_restir"].get<double>(),
                            t["restir"]["relmse_ratio"].get<double>());
        }
    }
    const json out = {{"schema", "lantern.bench.tiers/1"},
                      {"device", info.name},
                      {"device_type", vk::deviceTypeName(info.type)},
                      {"driver", session::calibrationKey(info).driver},
                      {"scene", session.scene.string()},
                      {"frames", frames},
                      {"reference", reference},
                      {"tiers", tiers}};
    if (as_json) std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace lantern::app
