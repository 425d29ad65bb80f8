// RenderOptions: the flags `render`, `demo` and `bench` share, parsed and checked.
// Plain data, main thread.
#pragma once

#include <filesystem>
#include <vector>

#include "app/Args.h"
#include "render/Camera.h"
#include "session/RenderSession.h"

namespace lantern::app {

struct RenderDefaults {
    uint32_t views = 1;
    uint32_t frames = 1;
    Size size{640, 360};
    std::filesystem::path out_dir = ".";
};

struct RenderOptions {
    session::RenderSessionDesc session;
    uint32_t views = 1;
    uint32_t frames = 1;
    Size size;
    std::vector<render::Camera> cameras;  // from --camera, else orbit cameras
    std::filesystem::path out_dir;

    std::vector<render::ViewRequest> requests(const SceneData& scene) const;
};

// Reads --scene --views --size --frames --camera --out --device --validation
// --mutate --exposure, and fails on anything else.
Result<RenderOptions> parseRenderOptions(Args& args, const RenderDefaults& defaults);
// The flags every GPU command takes: --scene --device --validation --mutate --exposure.
Result<void> parseSessionFlags(Args& args, session::RenderSessionDesc& session);

}  // namespace lantern::app
