// RenderSession: everything a host needs to draw a scene: the loaded scene, the
// device, its GPU copy, the sky's lighting and a Renderer. Contract: created and used
// on the render thread. The scene is loaded and checked before any Vulkan object is
// made, so bad input ends with one message and nothing half-started.
#pragma once

#include <filesystem>
#include <memory>

#include "core/Result.h"
#include "render/Renderer.h"
#include "scene/SceneData.h"
#include "vk/Device.h"
#include "vk/PipelineCache.h"

namespace lantern::vk {
class ImmediateCommands;
}

namespace lantern::render {
class SceneGpu;
class EnvironmentGpu;
}  // namespace lantern::render

namespace lantern::app {

struct RenderSessionDesc {
    std::filesystem::path scene;
    // Meshes the game places every frame (avatars, fireflies, lanterns); optional.
    std::filesystem::path props;
    vk::DeviceDesc device;
    render::RendererDesc renderer;
    // Where the pipeline cache file lives; empty: in memory only (vk::userCacheDir() unless
    // a caller says otherwise).
    std::filesystem::path pipeline_cache_dir = vk::userCacheDir();
};

class RenderSession {
public:
    static Result<std::unique_ptr<RenderSession>> create(const RenderSessionDesc& desc);
    ~RenderSession();

    vk::Device& device() { return *m_device; }
    render::Renderer& renderer() { return *m_renderer; }
    const SceneData& scene() const { return m_scene_data; }
    const render::SceneGpu& sceneGpu() const { return *m_scene; }
    const vk::PipelineCache& pipelineCache() const { return m_pipeline_cache; }
    // Writes the pipeline cache to disk (after a warm-up has filled it, and at the end);
    // a failure is reported on stderr once and changes nothing else.
    void savePipelineCache();

private:
    RenderSession() = default;
    SceneData m_scene_data;
    std::unique_ptr<vk::Device> m_device;
    vk::PipelineCache m_pipeline_cache;  // before the device goes
    bool m_cache_warned = false;
    std::unique_ptr<vk::ImmediateCommands> m_commands;
    std::unique_ptr<render::SceneGpu> m_scene;
    std::unique_ptr<render::EnvironmentGpu> m_environment;
    std::unique_ptr<render::Renderer> m_renderer;
};

// The default scene next to the program: <exe dir>/content/default/scene.gltf.
std::filesystem::path defaultScenePath();

}  // namespace lantern::app
