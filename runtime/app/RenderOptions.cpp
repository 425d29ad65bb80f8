#include "app/RenderOptions.h"

#include <charconv>

#include "shared/Gpu.h"

namespace lantern::app {

std::vector<render::ViewRequest> RenderOptions::requests(const SceneData& scene) const {
    std::vector<render::Camera> chosen = cameras;
    if (chosen.empty()) chosen = render::orbitCameras(scene.bounds_min, scene.bounds_max, views);
    std::vector<render::ViewRequest> out;
    for (const auto& camera : chosen) out.push_back({camera, size.width, size.height, true});
    return out;
}

Result<void> parseSessionFlags(Args& args, RenderSessionDesc& session) {
    session.scene = args.value("--scene").value_or(defaultScenePath().string());
    session.device.validation = args.flag("--validation");
    session.renderer.reference_lights = args.flag("--reference-lights");
    auto in_flight = args.number("--frames-in-flight", 0, 0, render::kFramesInFlight);
    if (!in_flight) return makeError(in_flight.error());
    session.renderer.frames_in_flight = *in_flight;
    if (auto device = args.value("--device")) {
        uint32_t index = 0;
        auto [end, ec] = std::from_chars(device->data(), device->data() + device->size(), index);
        if (ec != std::errc() || end != device->data() + device->size()) {
            return makeError("--device '" + *device + "': not a device index (see lantern caps)");
        }
        session.device.device_index = static_cast<int>(index);
    }
    for (const auto& m : args.values("--mutate")) {
        if (m == "no-fresnel")
            session.renderer.mutation_flags |= LANTERN_MUTATE_NO_FRESNEL;
        else if (m == "no-normal-map")
            session.renderer.mutation_flags |= LANTERN_MUTATE_NO_NORMAL_MAP;
        else
            return makeError("--mutate '" + m + "': expected no-fresnel or no-normal-map");
    }
    if (auto exposure = args.value("--exposure")) {
        try {
            session.renderer.exposure = std::stof(*exposure);
        } catch (const std::exception&) {
            return makeError("--exposure '" + *exposure + "': not a number");
        }
    }
    return {};
}

Result<RenderOptions> parseRenderOptions(Args& args, const RenderDefaults& defaults) {
    RenderOptions o;
    if (auto r = parseSessionFlags(args, o.session); !r) return makeError(r.error());
    auto views = args.number("--views", defaults.views, 1, LANTERN_MAX_VIEWS);
    if (!views) return makeError(views.error());
    auto frames = args.number("--frames", defaults.frames, 1, 100000);
    if (!frames) return makeError(frames.error());
    o.views = *views;
    o.frames = *frames;
    o.size = defaults.size;
    if (auto size = args.value("--size")) {
        auto parsed = parseSize(*size, "--size");
        if (!parsed) return makeError(parsed.error());
        o.size = *parsed;
    }
    for (const auto& text : args.values("--camera")) {
        auto camera = render::parseCamera(text);
        if (!camera) return makeError(camera.error());
        o.cameras.push_back(*camera);
    }
    if (o.cameras.size() > LANTERN_MAX_VIEWS) {
        return makeError("--camera: at most " + std::to_string(LANTERN_MAX_VIEWS) + " cameras");
    }
    if (!o.cameras.empty()) o.views = static_cast<uint32_t>(o.cameras.size());
    o.out_dir = args.value("--out").value_or(defaults.out_dir.string());
    if (auto done = args.finish(); !done) return makeError(done.error());
    o.session.renderer.max_views = o.views;
    o.session.renderer.max_width = o.size.width;
    o.session.renderer.max_height = o.size.height;
    return o;
}

}  // namespace lantern::app
