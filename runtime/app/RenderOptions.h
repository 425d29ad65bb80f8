// RenderOptions: the flags `render`, `demo` and `bench` share, parsed and checked.
// Plain data, main thread.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/Args.h"
#include "render/Camera.h"
#include "session/RenderSession.h"
#include "tier/TierPolicy.h"

namespace lantern::app {

struct RenderDefaults {
    uint32_t views = 1;
    uint32_t frames = 1;
    Size size{640, 360};
    std::filesystem::path out_dir = ".";
};

struct LensOption {
    int view = -1;  // -1: every view
    render::Lens lens;
};
// "[V:]pinhole|fisheye:DEG" as --lens takes it (V < max_views).
Result<LensOption> parseLensOption(const std::string& text, uint32_t max_views);
// The --primary / --lens rules shared by render, play and bench: --primary is raster or rt,
// rt only at a ReSTIR tier, a fisheye only with --primary rt.
Result<void> checkPrimary(const std::string& primary, bool restir_tier,
                          const std::vector<LensOption>& lenses, bool* rt_primary);

struct RenderOptions {
    session::RenderSessionDesc session;
    uint32_t views = 1;
    uint32_t frames = 1;
    Size size;
    std::vector<render::Camera> cameras;  // from --camera, else orbit cameras
    std::filesystem::path out_dir;
    tier::Tier tier = tier::Tier::Raster;  // --tier raster|rt-shadows
    // --reference [--spp N]: the reference of the direct light (render::ReferencePass) in place
    // of the tier's lighting, and an HDR .pfm per view beside the PNG.
    bool reference = false;
    uint32_t spp = render::kReferenceDefaultSpp;
    // --restir-unbiased: restir-di's spatial reuse with the visibility-aware normalisation.
    bool restir_unbiased = false;
    // --primary rt: the ReSTIR tiers' G-buffer by camera rays (render::RtGbufferPass).
    bool rt_primary = false;
    // --lens [V:]pinhole|fisheye:DEG, in order: a lens for every view, or for view V only.
    std::vector<LensOption> lenses;

    std::vector<render::ViewRequest> requests(const SceneData& scene) const;
};

// The flags every GPU command takes (--scene --device --validation --reference-lights
// --mutate --exposure) as given: declareSessionFlags() adds them to a command's Args,
// applySessionFlags() checks them into a session after Args::parse().
struct SessionFlags {
    std::string scene = session::defaultScenePath().string();
    bool validation = false, reference_lights = false;
    std::optional<std::string> device, exposure;
    std::vector<std::string> mutate;
    uint32_t frames_in_flight = 0;
    std::optional<std::string> rt_path;  // auto|query|pipeline
};
void declareSessionFlags(Args& args, SessionFlags& flags);
Result<void> applySessionFlags(const SessionFlags& flags, session::RenderSessionDesc& session);

// `lantern render`'s command line: --scene --views --size --frames --camera --out --tier
// --reference --spp --restir-unbiased --primary --lens --device --validation --mutate --exposure
// --rt-path; fails on anything else. `help` is set (and nothing else) when --help printed the
// usage.
struct RenderCommandLine {
    RenderOptions options;
    bool help = false;
};
Result<RenderCommandLine> parseRenderOptions(int argc, char** argv, const RenderDefaults& defaults);

}  // namespace lantern::app
