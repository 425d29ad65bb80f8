#include "app/RenderOptions.h"

#include <charconv>

#include "shared/Gpu.h"

namespace lantern::app {

std::vector<render::ViewRequest> RenderOptions::requests(const SceneData& scene) const {
    std::vector<render::Camera> chosen = cameras;
    if (chosen.empty()) chosen = render::orbitCameras(scene.bounds_min, scene.bounds_max, views);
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
    o.out_dir = out_dir;
    o.session.renderer.max_views = o.views;
    o.session.renderer.max_width = o.size.width;
    o.session.renderer.max_height = o.size.height;
    return line;
}

}  // namespace lantern::app
