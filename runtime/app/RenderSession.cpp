#include "app/RenderSession.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "render/EnvironmentGpu.h"
#include "render/SceneGpu.h"
#include "render/SceneLighting.h"
#include "scene/GltfLoader.h"
#include "scene/SceneMerge.h"
#include "vk/Commands.h"

namespace lantern::app {

std::filesystem::path defaultScenePath() {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    const auto dir = ec ? std::filesystem::current_path() : exe.parent_path();
    return dir / "content" / "default" / "scene.gltf";
}

Result<std::unique_ptr<RenderSession>> RenderSession::create(const RenderSessionDesc& desc) {
    std::unique_ptr<RenderSession> s(new RenderSession());
    auto scene = loadGltf(desc.scene);
    if (!scene) return makeError(scene.error());
    s->m_scene_data = std::move(scene.value());
    if (!desc.props.empty()) {
        auto props = loadGltf(desc.props);
        if (!props) return makeError(props.error());
        appendMeshes(s->m_scene_data, *props);
    }
    if (s->m_scene_data.instances.empty()) {
        return makeError(desc.scene.string() + ": scenes: nothing to draw (no node has a mesh)");
    }
    auto device = vk::Device::create(desc.device);
    if (!device) return makeError(device.error());
    s->m_device = std::move(device.value());
    const auto& limits = s->m_device->info();
    if (desc.renderer.max_width > limits.max_image_dimension_2d ||
        desc.renderer.max_height > limits.max_image_dimension_2d) {
        return makeError("--size: " + std::to_string(desc.renderer.max_width) + "x" +
                         std::to_string(desc.renderer.max_height) +
                         " exceeds the device's largest image (" +
                         std::to_string(limits.max_image_dimension_2d) + ")");
    }
    s->m_commands = std::make_unique<vk::ImmediateCommands>(*s->m_device);
    // A scene the device cannot hold ends here with the asset named, not in VK_CHECK.
    auto scene_gpu = render::SceneGpu::create(*s->m_device, *s->m_commands, s->m_scene_data);
    if (!scene_gpu) return makeError(scene_gpu.error());
    s->m_scene = std::move(scene_gpu.value());
    const render::SceneLighting lighting = render::lightingFor(s->m_scene_data);
    SkyParams sky;
    sky.sun_direction = lighting.sun_direction;
    // The sun is lit analytically with its shadow; the sky keeps only a faint disk
    // so it is not counted twice.
    sky.sun_intensity = 0.25f;
    const float sun =
        std::max({lighting.sun_radiance.r, lighting.sun_radiance.g, lighting.sun_radiance.b});
    if (sun < 1.5f) {
        // A moonlit scene (the arena): a dark blue night sky, so the lanterns and
        // fireflies light it.
        sky.zenith_color = {0.02f, 0.035f, 0.08f};
        sky.horizon_color = {0.06f, 0.07f, 0.10f};
        sky.ground_color = {0.01f, 0.01f, 0.012f};
        sky.sun_color = {0.75f, 0.82f, 1.0f};
        sky.sun_intensity = 0.05f;
    }
    s->m_environment = std::make_unique<render::EnvironmentGpu>(*s->m_device, *s->m_commands, sky);
    s->m_pipeline_cache = vk::PipelineCache(*s->m_device, desc.pipeline_cache_dir);
    if (!s->m_pipeline_cache.ignoredReason().empty()) {
        std::fprintf(stderr, "lantern: pipeline cache %s not used (%s); it will be rewritten\n",
                     s->m_pipeline_cache.path().c_str(),
                     s->m_pipeline_cache.ignoredReason().c_str());
    }
    render::RendererDesc renderer = desc.renderer;
    renderer.pipeline_cache = s->m_pipeline_cache.handle();
    s->m_renderer = std::make_unique<render::Renderer>(*s->m_device, *s->m_scene, *s->m_environment,
                                                       lighting, renderer);
    return s;
}

void RenderSession::savePipelineCache() {
    if (auto saved = m_pipeline_cache.save(); !saved && !m_cache_warned) {
        m_cache_warned = true;
        std::fprintf(stderr, "lantern: %s (the next start compiles again)\n",
                     saved.error().c_str());
    }
}

RenderSession::~RenderSession() {
    if (m_device) vkDeviceWaitIdle(m_device->handle());
    if (m_renderer) savePipelineCache();
}

}  // namespace lantern::app
