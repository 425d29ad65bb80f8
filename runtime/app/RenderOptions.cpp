#include "app/RenderOptions.h"

#include <charconv>

#include "shared/Gpu.h"

namespace lantern::app {

Result<LensOption> parseLensOption(const std::string& text, uint32_t max_views) {
    LensOption o;
    std::string rest = text;
    const size_t colon = text.find(':');
    if (colon != std::string::npos && colon > 0 && text.find_first_not_of("0123456789") == colon) {
        const int view = std::stoi(text.substr(0, colon));
        if (view >= int(max_views))
            return makeError("--lens '" + text + "': view " + std::to_string(view) +
                             " does not exist (views 0.." + std::to_string(max_views - 1) + ")");
        o.view = view;
        rest = text.substr(colon + 1);
    }
    auto lens = render::parseLens(rest);
    if (!lens) return makeError(lens.error());
    o.lens = *lens;
    return o;
}

Result<void> checkPrimary(const std::string& primary, bool restir_tier,
                          const std::vector<LensOption>& lenses, bool* rt_primary) {
    if (primary != "raster" && primary != "rt")
        return makeError("--primary '" + primary + "': expected raster or rt");
    *rt_primary = primary == "rt";
    if (*rt_primary && !restir_tier)
        return makeError(
            "--primary rt: only with --tier restir-di or restir-gi (the other tiers draw their "
            "G-buffer by raster)");
    for (const LensOption& l : lenses) {
        if (l.lens.kind == render::LensKind::Fisheye && !*rt_primary)
            return makeError(
                "--lens fisheye: needs --primary rt (a raster G-buffer has a "
                "pinhole projection only)");
    }
    return {};
}

std::vector<render::ViewRequest> RenderOptions::requests(const SceneData& scene) const {
    std::vector<render::Camera> chosen = cameras;
    if (chosen.empty()) chosen = render::orbitCameras(scene.bounds_min, scene.bounds_max, views);
    for (const LensOption& l : lenses) {
        for (size_t v = 0; v < chosen.size(); ++v)
            if (l.view < 0 || size_t(l.view) == v) chosen[v].lens = l.lens;
    }
    std::vector<render::ViewRequest> out;
    for (const auto& camera : chosen)
        out.push_back({camera, size.width, size.height, true, uint32_t(out.size())});
    return out;
}

void declareSessionFlags(Args& args, SessionFlags& f) {
    args.value("--scene", f.scene, "PATH", "glTF scene to load");
    args.flag("--validation", f.validation, "Vulkan validation layers on");
    args.flag("--reference-lights", f.reference_lights,
              "shade every light at every pixel (the clustered lights' reference)");
    args.value("--device", f.device, "N", "Vulkan device index (see lantern caps)");
    args.values("--mutate", f.mutate, "no-fresnel|no-normal-map",
                "break the shading on purpose (tests prove they notice); repeatable");
    args.value("--exposure", f.exposure, "X", "exposure multiplier (default 1)");
    args.number("--frames-in-flight", f.frames_in_flight, 0, render::kFramesInFlight,
                "frames the device works on at once; 0: 1 on a CPU device, 2 on a GPU");
    args.value("--rt-path", f.rt_path, "auto|query|pipeline",
               "how the ray-traced tiers and --reference trace: ray query, RT pipeline, or auto "
               "(query where the device has it)");
}

Result<void> applySessionFlags(const SessionFlags& f, session::RenderSessionDesc& session) {
    session.scene = f.scene;
    session.device.validation = f.validation;
    session.renderer.reference_lights = f.reference_lights;
    session.renderer.frames_in_flight = f.frames_in_flight;
    if (f.rt_path) {
        auto path = vk::parseRayPathRequest(*f.rt_path);
        if (!path) return makeError(path.error());
        session.device.rt_path = *path;
    }
    if (const auto& device = f.device) {
        uint32_t index = 0;
        auto [end, ec] = std::from_chars(device->data(), device->data() + device->size(), index);
        if (ec != std::errc() || end != device->data() + device->size()) {
            return makeError("--device '" + *device + "': not a device index (see lantern caps)");
        }
        session.device.device_index = static_cast<int>(index);
    }
    for (const auto& m : f.mutate) {
        if (m == "no-fresnel")
            session.renderer.mutation_flags |= LANTERN_MUTATE_NO_FRESNEL;
        else if (m == "no-normal-map")
            session.renderer.mutation_flags |= LANTERN_MUTATE_NO_NORMAL_MAP;
        else
            return makeError("--mutate '" + m + "': expected no-fresnel or no-normal-map");
    }
    if (const auto& exposure = f.exposure) {
        try {
            session.renderer.exposure = std::stof(*exposure);
        } catch (const std::exception&) {
            return makeError("--exposure '" + *exposure + "': not a number");
        }
    }
    return {};
}

Result<RenderCommandLine> parseRenderOptions(int argc, char** argv,
                                             const RenderDefaults& defaults) {
    RenderCommandLine line;
    RenderOptions& o = line.options;
    Args args("render",
              "render [--scene PATH] [--views N] [--size WxH] [--frames K]\n"
              "               [--camera ex,ey,ez,tx,ty,tz[,fov]]... [--out DIR] [--device N]",
              "Renders N cameras of a scene in one frame and writes a PNG per view.");
    SessionFlags session;
    declareSessionFlags(args, session);
    o.views = defaults.views;
    o.frames = defaults.frames;
    o.size = defaults.size;
    std::optional<std::string> size;
    std::vector<std::string> cameras;
    std::string out_dir = defaults.out_dir.string();
    args.number("--views", o.views, 1, LANTERN_MAX_VIEWS, "views in the frame (orbit cameras)");
    args.number("--frames", o.frames, 1, 100000, "frames to render (the last one is written)");
    args.value("--size", size, "WxH", "each view's size, 16..8192 a side (default 640x360)");
    args.values("--camera", cameras, "ex,ey,ez,tx,ty,tz[,fov]",
                "a camera (eye, target, vertical fov in degrees); repeatable, one view each");
    args.value("--out", out_dir, "DIR", "where the PNGs go");
    std::string tier_name = "raster";
    args.value("--tier", tier_name, "raster|rt-shadows|restir-di|restir-gi", "the tier drawn");
    args.flag("--reference", o.reference,
              "draw the reference of the direct light (every light with its own shadow ray, no "
              "tile cap, no reuse; needs ray tracing) and write an HDR viewN.pfm beside each PNG");
    args.number("--spp", o.spp, 1, 65536,
                "--reference: emissive-triangle samples per pixel (by power), each with its own "
                "ray (point lights and the sun are exact with one)");
    args.flag("--restir-unbiased", o.restir_unbiased,
              "restir-di: spatial reuse normalised by visibility (unbiased; a ray per neighbour)");
    std::string primary = "raster";
    args.value("--primary", primary, "raster|rt",
               "restir-di / restir-gi: the G-buffer by raster or by camera rays (ray query or "
               "RT pipeline; allows --lens fisheye)");
    std::vector<std::string> lenses;
    args.values("--lens", lenses, "[V:]pinhole|fisheye:DEG",
                "every view's lens, or view V's (repeatable, later wins); fisheye: equidistant, "
                "DEG (at most 180) across the width, needs --primary rt");
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return makeError(parsed.error());
    if (*parsed) {
        line.help = true;
        return line;
    }
    if (auto r = applySessionFlags(session, o.session); !r) return makeError(r.error());
    const auto tier = tier::tierFromName(tier_name);
    if (!tier)
        return makeError("--tier '" + tier_name +
                         "': expected raster, rt-shadows, restir-di or restir-gi");
    o.tier = *tier;
    if (o.restir_unbiased && o.tier != tier::Tier::RestirDi)
        return makeError("--restir-unbiased: only with --tier restir-di");
    for (const auto& text : lenses) {
        auto lens = parseLensOption(text, LANTERN_MAX_VIEWS);
        if (!lens) return makeError(lens.error());
        o.lenses.push_back(*lens);
    }
    const bool restir = o.tier == tier::Tier::RestirDi || o.tier == tier::Tier::RestirGi;
    if (auto r = checkPrimary(primary, restir, o.lenses, &o.rt_primary); !r)
        return makeError(r.error());
    if (o.spp != render::kReferenceDefaultSpp && !o.reference)
        return makeError("--spp: only with --reference (samples of the reference)");
    if (o.reference && o.tier != tier::Tier::Raster)
        return makeError("--reference: draws its own light; --tier '" + tier_name +
                         "' does not apply to it");
    o.session.device.ray_tracing =
        o.tier != tier::Tier::Raster || o.reference ? vk::RayTracing::On : vk::RayTracing::Off;
    if (o.reference) {
        // It writes hdr as a storage image (compute lighting passes, CPU devices too) and reads
        // it back for the .pfm.
        o.session.renderer.passes = render::PassKind::Compute;
        o.session.renderer.debug_hdr_readback = true;
    }
    if (size) {
        auto wh = parseSize(*size, "--size");
        if (!wh) return makeError(wh.error());
        o.size = *wh;
    }
    for (const auto& text : cameras) {
        auto camera = render::parseCamera(text);
        if (!camera) return makeError(camera.error());
        o.cameras.push_back(*camera);
    }
    if (o.cameras.size() > LANTERN_MAX_VIEWS) {
        return makeError("--camera: at most " + std::to_string(LANTERN_MAX_VIEWS) + " cameras");
    }
    if (!o.cameras.empty()) o.views = static_cast<uint32_t>(o.cameras.size());
    for (const LensOption& l : o.lenses) {
        if (l.view >= int(o.views))
            return makeError("--lens " + std::to_string(l.view) + ":...: there are " +
                             std::to_string(o.views) + " views (0.." + std::to_string(o.views - 1) +
                             ")");
    }
    o.out_dir = out_dir;
    o.session.renderer.max_views = o.views;
    o.session.renderer.max_width = o.size.width;
    o.session.renderer.max_height = o.size.height;
    return line;
}

}  // namespace lantern::app
