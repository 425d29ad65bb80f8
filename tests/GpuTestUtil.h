// Helpers for GPU tests: render a scene on the real Vulkan device (lavapipe here) with
// validation on, and run the `lantern` program as a user would. Test thread only.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "image/Image.h"
#include "render/Camera.h"
#include "session/RenderSession.h"

namespace lantern::test {

inline std::filesystem::path samplePath(const std::string& name) {
    return std::filesystem::path(LANTERN_SAMPLES_DIR) / name / (name + ".gltf");
}

inline std::filesystem::path defaultScene() {
    return std::filesystem::path(LANTERN_BINARY_DIR) / "content" / "default" / "scene.gltf";
}

struct Rendered {
    std::vector<Image8> images;
    uint32_t validation_messages = 0;
    uint32_t validation_errors = 0;
};

inline session::RenderSessionDesc sessionDesc(const std::filesystem::path& scene, uint32_t views,
                                              uint32_t width, uint32_t height,
                                              uint32_t mutations = 0) {
    session::RenderSessionDesc desc;
    desc.scene = scene;
    desc.device.validation = true;
    desc.device.quiet = true;
    desc.renderer.max_views = views;
    desc.renderer.max_width = width;
    desc.renderer.max_height = height;
    desc.renderer.shadow_size = 1024;
    desc.renderer.mutation_flags = mutations;
    return desc;
}

// Renders `frames` frames of `requests` and returns the last frame's images.
inline std::vector<Image8> renderFrames(render::Renderer& renderer,
                                        const std::vector<render::ViewRequest>& requests,
                                        uint32_t frames = 1) {
    std::vector<Image8> images(requests.size());
    auto keep = [&](const render::CompletedFrame& frame) {
        for (const auto& view : frame.images) {
            Image8& img = images[view.view];
            img.width = view.width;
            img.height = view.height;
            img.rgba.assign(view.rgba, view.rgba + size_t(view.width) * view.height * 4);
        }
    };
    for (uint32_t f = 0; f < frames; ++f) renderer.render(requests, keep);
    renderer.flush(keep);
    return images;
}

inline std::vector<render::ViewRequest> requestsFor(const std::vector<render::Camera>& cameras,
                                                    uint32_t width, uint32_t height) {
    std::vector<render::ViewRequest> out;
    for (const auto& c : cameras) out.push_back({c, width, height, true, uint32_t(out.size())});
    return out;
}

struct ProcessResult {
    int exit_code = -1;
    std::string output;  // stdout and stderr together
};

inline ProcessResult runProgram(const std::string& command) {
    ProcessResult r;
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (pipe == nullptr) return r;
    char buffer[4096];
    size_t n = 0;
    while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) r.output.append(buffer, n);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

inline std::string lanternProgram() {
    return std::string(LANTERN_BINARY_DIR) + "/lantern";
}

}  // namespace lantern::test
