#include "render/Renderer.h"
#include "render/PassHelpers.h"

#include <cassert>
#include <cstdint>
#include <cstring>

#include "image/BitmapFont.h"
#include "render/EnvironmentGpu.h"
#include "render/FrameQueries.h"
#include "render/Pipelines.h"
#include "render/SceneGpu.h"
#include "shared/Gpu.h"
#include "spv/AlphaCutout.frag.h"
#include "spv/DeferredLighting.comp.h"
#include "spv/DeferredLighting.frag.h"
#include "spv/Forward.frag.h"
#include "spv/Forward.vert.h"
#include "spv/Fullscreen.vert.h"
#include "spv/Gbuffer.frag.h"
#include "spv/GbufferMasked.frag.h"
#include "spv/GbufferMaskedMotion.frag.h"
#include "spv/GbufferMotion.frag.h"
#include "spv/GbufferMotion.vert.h"
#include "spv/Shadow.vert.h"
#include "spv/Tonemap.comp.h"
#include "spv/Tonemap.frag.h"
#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

constexpr VkFormat kHdrFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
// The tonemapped view: its bytes are sRGB-encoded by the tonemap pass (a storage image has
// no sRGB format) and copied as they are (readback, swapchain blit).
constexpr VkFormat kLdrFormat = VK_FORMAT_R8G8B8A8_UNORM;
// The G-buffer (shaders/Gbuffer.glsl says what each holds).
constexpr VkFormat kAlbedoFormat = VK_FORMAT_R8G8B8A8_SRGB;
constexpr VkFormat kNormalsFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kMaterialFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kMotionFormat = VK_FORMAT_R16G16B16A16_SFLOAT;  // 8 bytes, the readback's

VkDescriptorSetLayoutBinding binding(uint32_t index, VkDescriptorType type, uint32_t count,
                                     VkShaderStageFlags stages) {
    return {index, type, count, stages, nullptr};
}

// A full-screen triangle's pipeline (CPU devices' lighting and tonemap passes): no vertex
// input, no depth test, one colour target.
GraphicsPipelineDesc fullscreenPass(VkPipelineCache cache, VkPipelineLayout layout,
                                    ShaderCode fragment, VkFormat color) {
    GraphicsPipelineDesc d;
    d.cache = cache;
    d.layout = layout;
    d.vertex = LANTERN_SHADER(kSpv_Fullscreen_vert);
    d.fragment = fragment;
    d.scene_vertices = false;
    d.color_formats = {color};
    d.depth_test = false;
    d.depth_write = false;
    return d;
}

}  // namespace

Renderer::Renderer(const vk::Device& device, const SceneGpu& scene,
                   const EnvironmentGpu& environment, const SceneLighting& lighting,
                   const RendererDesc& desc)
    : m_device(device),
      m_scene(scene),
      m_environment(environment),
      m_lighting(lighting),
      m_desc(desc) {
    assert(m_desc.max_views >= 1 && m_desc.max_views <= LANTERN_MAX_VIEWS);
    assert(m_desc.frames_in_flight <= kFramesInFlight);
    m_frames_in_flight = m_desc.frames_in_flight != 0 ? m_desc.frames_in_flight
                         : m_device.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 1u
                                                                               : kFramesInFlight;
    m_queries_per_frame = kFrameQueries + kQueriesPerView * m_desc.max_views;
    m_compute_passes =
        m_desc.passes == PassKind::Compute ||
        (m_desc.passes == PassKind::Auto && m_device.info().type != VK_PHYSICAL_DEVICE_TYPE_CPU);
    m_gbuffer_readers = passStage();
    if (m_device.rayPath() != vk::RayPath::None) {
        m_rt_stages = RtShadowPass::shaderStages(m_device.rayPath());
        m_gbuffer_readers |= m_device.rayPath() == vk::RayPath::Query
                                 ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
                                 : VK_PIPELINE_STAGE_2_RAY_TRACING_SHADER_BIT_KHR;
    }
    fitShadow();
    createLayouts();
    createGbufferLayout();
    createPipelines();
    createTargets();
    createFrameSlots();
    writeDescriptors();
    createRayTracing();
}

Renderer::~Renderer() {
    vkDeviceWaitIdle(m_device.handle());
}

vk::RayPath Renderer::rtPath() const {
    return m_rt_pass ? m_rt_pass->path() : vk::RayPath::None;
}

const RtSceneStats* Renderer::rtSceneStats() const {
    return m_rt_scene ? &m_rt_scene->stats() : nullptr;
}

// The acceleration structures and the shadow ray pass, on a device with a ray path.
void Renderer::createRayTracing() {
    if (m_device.rayPath() == vk::RayPath::None) return;
    m_rt_scene =
        std::make_unique<RtScene>(m_device, m_scene, kFramesInFlight, m_desc.max_dynamic_instances);
    RtShadowPassDesc pass;
    pass.path = m_device.rayPath();
    pass.scene_layout = m_scene_layout.get();
    pass.gbuffer_layout = m_gbuffer_layout.get();
    pass.cache = m_desc.pipeline_cache;
    for (uint32_t s = 0; s < kFramesInFlight; ++s) pass.tlas.push_back(m_rt_scene->tlas(s));
    for (const ViewTargets& t : m_targets) pass.masks.push_back(t.shadow_mask.view());
    pass.geometries = m_rt_scene->geometryTable();
    pass.indices = m_scene.indices().handle();
    pass.vertices = m_scene.vertices().handle();
    m_rt_pass = std::make_unique<RtShadowPass>(m_device, pass);
    createEmissive();
    createRestir();
    createReference();
    createRtGbuffer();
}

// Ray-traced primary visibility into the G-buffer pass's own targets (with motion: it runs at
// the ReSTIR tiers only): a fragment shader with ray queries, or a raygen shader + a copy.
void Renderer::createRtGbuffer() {
    if (m_device.rayPath() == vk::RayPath::None || !m_restir) return;
    RtGbufferPassDesc desc;
    desc.scene_layout = m_scene_layout.get();
    desc.gbuffer_layout = m_gbuffer_layout.get();
    desc.cache = m_desc.pipeline_cache;
    for (uint32_t s = 0; s < kFramesInFlight; ++s) {
        desc.tlas.push_back(m_rt_scene->tlas(s));
        desc.scene_instances.push_back(m_rt_scene->sceneInstances(s));
    }
    desc.geometries = m_rt_scene->geometryTable();
    desc.indices = m_scene.indices().handle();
    desc.vertices = m_scene.vertices().handle();
    desc.color_formats = {kHdrFormat, kAlbedoFormat, kNormalsFormat, kMaterialFormat,
                          kMotionFormat};
    desc.depth_format = kDepthFormat;
    desc.max_width = m_desc.max_width;
    desc.max_height = m_desc.max_height;
    m_rt_gbuffer = std::make_unique<RtGbufferPass>(m_device, desc);
}

void Renderer::createLayouts() {
    const VkDevice dev = m_device.handle();
    const VkShaderStageFlags vf = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    // The lighting pass (compute) and the shadow rays read frame, views, lights, clusters.
    const VkShaderStageFlags all = vf | VK_SHADER_STAGE_COMPUTE_BIT | m_rt_stages;
    const VkDescriptorSetLayoutBinding scene_bindings[] = {
        binding(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, all),
        binding(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all),
        binding(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all),
        binding(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all),
        binding(4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all),
        binding(5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all),
        binding(6, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, all),
        binding(7, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, all),
        binding(8, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, all),
        binding(9, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, m_scene.textureCount(), all),
        binding(10, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, all),
    };
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.bindingCount = static_cast<uint32_t>(std::size(scene_bindings));
    info.pBindings = scene_bindings;
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorSetLayout(dev, &info, nullptr, &layout));
    m_scene_layout = {dev, layout};

    const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    const VkDescriptorSetLayoutBinding tonemap_bindings[] = {
        binding(0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, LANTERN_MAX_VIEWS, cs),
        binding(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs),
        binding(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs),
    };
    // Only as many HDR views as the renderer has are written.
    const VkDescriptorBindingFlags tonemap_flags[] = {VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT, 0,
                                                      0};
    VkDescriptorSetLayoutBindingFlagsCreateInfo flags{
        VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_BINDING_FLAGS_CREATE_INFO};
    flags.bindingCount = 3;
    flags.pBindingFlags = tonemap_flags;
    info.pNext = &flags;
    info.bindingCount = 3;
    info.pBindings = tonemap_bindings;
    VK_CHECK(vkCreateDescriptorSetLayout(dev, &info, nullptr, &layout));
    m_tonemap_layout = {dev, layout};
    // One view's target that a compute pass writes (hdr by lighting, ldr by tonemap): a
    // set per view and target, so no storage-image array is indexed in a shader.
    // The reference's ray generation shader writes hdr too (the RT-pipeline path).
    const VkDescriptorSetLayoutBinding storage =
        binding(0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1,
                cs | (m_rt_stages & VK_SHADER_STAGE_RAYGEN_BIT_KHR));
    m_storage_layout = {dev, createSetLayout(dev, {&storage, 1})};

    VkPushConstantRange draw_push{vf, 0, sizeof(gpu::DrawPush)};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    const VkDescriptorSetLayout scene_layout = m_scene_layout.get();
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &scene_layout;
    pl.pushConstantRangeCount = 1;
    pl.pPushConstantRanges = &draw_push;
    VkPipelineLayout pipeline_layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreatePipelineLayout(dev, &pl, nullptr, &pipeline_layout));
    m_scene_pipeline_layout = {dev, pipeline_layout};

    VkPushConstantRange tonemap_push{passShaderStage(), 0, 32};
    const VkDescriptorSetLayout tonemap_layouts[2] = {m_tonemap_layout.get(),
                                                      m_storage_layout.get()};
    pl.setLayoutCount = 2;
    pl.pSetLayouts = tonemap_layouts;
    pl.pPushConstantRanges = &tonemap_push;
    VK_CHECK(vkCreatePipelineLayout(dev, &pl, nullptr, &pipeline_layout));
    m_tonemap_pipeline_layout = {dev, pipeline_layout};
}

void Renderer::createPipelines() {
    const VkDevice dev = m_device.handle();
    GraphicsPipelineDesc shadow;
    shadow.cache = m_desc.pipeline_cache;
    shadow.layout = m_scene_pipeline_layout.get();
    shadow.vertex = LANTERN_SHADER(kSpv_Shadow_vert);
    shadow.depth_format = kDepthFormat;
    shadow.depth_bias = true;
    shadow.position_uv_only = true;
    m_shadow_pipeline = createGraphicsPipeline(dev, shadow);
    shadow.fragment = LANTERN_SHADER(kSpv_AlphaCutout_frag);
    m_shadow_alpha_pipeline = createGraphicsPipeline(dev, shadow);

    // Opaque surfaces into the G-buffer, front to back; masked ones after them, in a
    // variant that may discard (and so loses the early depth test).
    GraphicsPipelineDesc gbuffer;
    gbuffer.cache = m_desc.pipeline_cache;
    gbuffer.layout = m_scene_pipeline_layout.get();
    gbuffer.vertex = LANTERN_SHADER(kSpv_Forward_vert);
    gbuffer.fragment = LANTERN_SHADER(kSpv_Gbuffer_frag);
    gbuffer.color_formats = {kHdrFormat, kAlbedoFormat, kNormalsFormat, kMaterialFormat};
    gbuffer.depth_format = kDepthFormat;
    gbuffer.depth_compare = VK_COMPARE_OP_LESS;
    m_gbuffer_pipeline = createGraphicsPipeline(dev, gbuffer);
    gbuffer.fragment = LANTERN_SHADER(kSpv_GbufferMasked_frag);
    m_gbuffer_masked_pipeline = createGraphicsPipeline(dev, gbuffer);
    // The same two that also write motion vectors (RenderToggles::motion_vectors).
    gbuffer.vertex = LANTERN_SHADER(kSpv_GbufferMotion_vert);
    gbuffer.fragment = LANTERN_SHADER(kSpv_GbufferMotion_frag);
    gbuffer.color_formats[4] = kMotionFormat;
    m_gbuffer_motion_pipeline = createGraphicsPipeline(dev, gbuffer);
    gbuffer.fragment = LANTERN_SHADER(kSpv_GbufferMaskedMotion_frag);
    m_gbuffer_masked_motion_pipeline = createGraphicsPipeline(dev, gbuffer);

    // Light added onto the emissive the G-buffer pass left in the HDR target; the sky
    // where nothing was drawn (compute: shaders/DeferredLighting.comp says why).
    if (m_compute_passes) {
        m_lighting_pipeline =
            createComputePipeline(dev, m_lighting_pipeline_layout.get(), m_desc.pipeline_cache,
                                  LANTERN_SHADER(kSpv_DeferredLighting_comp));
    } else {
        GraphicsPipelineDesc lighting =
            fullscreenPass(m_desc.pipeline_cache, m_lighting_pipeline_layout.get(),
                           LANTERN_SHADER(kSpv_DeferredLighting_frag), kHdrFormat);
        lighting.depth_format = kDepthFormat;  // the pass goes on with the blended draws
        lighting.blend = BlendMode::Additive;
        m_lighting_pipeline = createGraphicsPipeline(dev, lighting);
    }

    // Water and glass, forward shaded over the lit image, back to front.
    GraphicsPipelineDesc blend;
    blend.cache = m_desc.pipeline_cache;
    blend.layout = m_scene_pipeline_layout.get();
    blend.vertex = LANTERN_SHADER(kSpv_Forward_vert);
    blend.fragment = LANTERN_SHADER(kSpv_Forward_frag);
    blend.color_formats = {kHdrFormat};
    blend.depth_format = kDepthFormat;
    blend.depth_write = false;
    blend.blend = BlendMode::Alpha;
    m_blend_pipeline = createGraphicsPipeline(dev, blend);

    if (m_compute_passes) {
        m_tonemap_pipeline =
            createComputePipeline(dev, m_tonemap_pipeline_layout.get(), m_desc.pipeline_cache,
                                  LANTERN_SHADER(kSpv_Tonemap_comp));
    } else {
        // kLdrFormat: Tonemap.glsl encodes sRGB itself.
        const GraphicsPipelineDesc tonemap =
            fullscreenPass(m_desc.pipeline_cache, m_tonemap_pipeline_layout.get(),
                           LANTERN_SHADER(kSpv_Tonemap_frag), kLdrFormat);
        m_tonemap_pipeline = createGraphicsPipeline(dev, tonemap);
    }
}

void Renderer::createTargets() {
    vk::SamplerDesc shadow_sampler;
    shadow_sampler.compare = true;
    shadow_sampler.mip_mode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    shadow_sampler.address_u = shadow_sampler.address_v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    m_shadow_sampler = vk::Sampler(m_device, shadow_sampler);
    vk::SamplerDesc clamp;
    clamp.address_u = VK_SAMPLER_ADDRESS_MODE_REPEAT;  // equirect u wraps around
    clamp.address_v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    m_linear_clamp = vk::Sampler(m_device, clamp);
    vk::SamplerDesc nearest;  // G-buffer reads are texelFetch; the sampler only has to exist
    nearest.mag_filter = nearest.min_filter = VK_FILTER_NEAREST;
    nearest.mip_mode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    nearest.address_u = nearest.address_v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    m_nearest_clamp = vk::Sampler(m_device, nearest);

    vk::ImageDesc shadow{m_desc.shadow_size,
                         m_desc.shadow_size,
                         1,
                         kDepthFormat,
                         VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                             VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                         VK_IMAGE_ASPECT_DEPTH_BIT};
    m_shadow_map = vk::Image(m_device, shadow);
    shadow.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    m_shadow_static = vk::Image(m_device, shadow);
    const uint32_t w = m_desc.max_width, h = m_desc.max_height;
    for (uint32_t v = 0; v < m_desc.max_views; ++v) {
        ViewTargets t;
        t.hdr = vk::Image(m_device, {w, h, 1, kHdrFormat,
                                     VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                         VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
                                         VK_IMAGE_USAGE_TRANSFER_SRC_BIT,  // debug_hdr_readback
                                     VK_IMAGE_ASPECT_COLOR_BIT});
        t.depth = vk::Image(
            m_device, {w, h, 1, kDepthFormat,
                       VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                       VK_IMAGE_ASPECT_DEPTH_BIT});
        const VkImageUsageFlags gbuffer =
            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
        t.albedo =
            vk::Image(m_device, {w, h, 1, kAlbedoFormat, gbuffer, VK_IMAGE_ASPECT_COLOR_BIT});
        t.normals =
            vk::Image(m_device, {w, h, 1, kNormalsFormat, gbuffer, VK_IMAGE_ASPECT_COLOR_BIT});
        t.material =
            vk::Image(m_device, {w, h, 1, kMaterialFormat, gbuffer, VK_IMAGE_ASPECT_COLOR_BIT});
        t.ldr =
            vk::Image(m_device, {w, h, 1, kLdrFormat,
                                 VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                     VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                 VK_IMAGE_ASPECT_COLOR_BIT});
        for (uint32_t r = 0; r < m_desc.readback_ring; ++r) {
            t.readback.emplace_back(
                m_device, vk::BufferDesc{VkDeviceSize(w) * h * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                         vk::MemoryUse::Readback});
        }
        // Written by the shadow rays, read by the lighting pass: one layout for both.
        t.shadow_mask =
            vk::Image(m_device, {w, h, 1, VK_FORMAT_R8G8B8A8_UNORM,
                                 VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                 VK_IMAGE_ASPECT_COLOR_BIT});
        t.motion =
            vk::Image(m_device, {w, h, 1, kMotionFormat, gbuffer | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                 VK_IMAGE_ASPECT_COLOR_BIT});
        // Written by restir-di's last pass, read by lighting (and copied by tests): GENERAL.
        t.restir = vk::Image(m_device, {w, h, 1, kHdrFormat,
                                        VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                            VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                        VK_IMAGE_ASPECT_COLOR_BIT});
        t.restir_gi = vk::Image(m_device, {w, h, 1, kHdrFormat,
                                           VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                               VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                           VK_IMAGE_ASPECT_COLOR_BIT});
        m_targets.push_back(std::move(t));
    }
}

void Renderer::createFrameSlots() {
    const VkDevice dev = m_device.handle();
    const size_t light_count = m_lighting.lights.size() + m_desc.max_dynamic_lights + 1;
    const auto& statics = m_scene.staticInstances();
    const size_t instance_count = statics.size() + m_desc.max_dynamic_instances + 1;
    const uint32_t clusters = clusterGrid(m_desc.max_width, m_desc.max_height).clusters();
    m_cluster_headers = 2 * clusters * m_desc.max_views;
    m_cluster_words =
        m_cluster_headers +
        std::max<uint32_t>(clusters * m_desc.max_views * m_desc.light_list_words_per_cluster,
                           uint32_t(light_count));
    for (FrameSlot& slot : m_slots) {
        VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
        pool.queueFamilyIndex = m_device.queueFamily();
        VkCommandPool command_pool = VK_NULL_HANDLE;
        VK_CHECK(vkCreateCommandPool(dev, &pool, nullptr, &command_pool));
        slot.pool = {dev, command_pool};
        VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = command_pool;
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = 1;
        VK_CHECK(vkAllocateCommandBuffers(dev, &alloc, &slot.cmd));
        VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        VkFence fence_handle = VK_NULL_HANDLE;
        VK_CHECK(vkCreateFence(dev, &fence, nullptr, &fence_handle));
        slot.fence = {dev, fence_handle};
        VkQueryPoolCreateInfo query{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        query.queryType = VK_QUERY_TYPE_TIMESTAMP;
        query.queryCount = m_queries_per_frame;
        VkQueryPool query_pool = VK_NULL_HANDLE;
        VK_CHECK(vkCreateQueryPool(dev, &query, nullptr, &query_pool));
        slot.queries = {dev, query_pool};
        slot.frame_ubo = vk::Buffer(
            m_device,
            {sizeof(gpu::FrameGpu), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, vk::MemoryUse::Upload});
        slot.views =
            vk::Buffer(m_device, {sizeof(gpu::ViewGpu) * m_desc.max_views,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
        slot.instances =
            vk::Buffer(m_device, {sizeof(gpu::InstanceGpu) * instance_count,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
        if (!statics.empty()) {
            std::memcpy(slot.instances.mapped(), statics.data(),
                        statics.size() * sizeof(gpu::InstanceGpu));
        }
        // Static instances never move: their previous matrix is their own, written once.
        slot.prev_worlds =
            vk::Buffer(m_device, {sizeof(glm::mat4) * instance_count,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
        auto* prev = static_cast<glm::mat4*>(slot.prev_worlds.mapped());
        for (size_t i = 0; i < statics.size(); ++i) prev[i] = statics[i].world;
        if (m_desc.debug_motion_readback) {
            slot.motion_readback = vk::Buffer(
                m_device,
                {VkDeviceSize(m_desc.max_width) * m_desc.max_height * 8 * m_desc.max_views,
                 VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::Readback});
        }
        if (m_desc.debug_hdr_readback) {
            slot.hdr_readback = vk::Buffer(
                m_device,
                {VkDeviceSize(m_desc.max_width) * m_desc.max_height * 8 * m_desc.max_views,
                 VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::Readback});
        }
        slot.lights =
            vk::Buffer(m_device, {sizeof(gpu::LightGpu) * light_count,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
        slot.hud =
            vk::Buffer(m_device, {sizeof(uint32_t) * LANTERN_HUD_CHARS * m_desc.max_views,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
        std::memset(slot.hud.mapped(), 0, sizeof(uint32_t) * LANTERN_HUD_CHARS * m_desc.max_views);
        slot.clusters =
            vk::Buffer(m_device, {sizeof(uint32_t) * m_cluster_words,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
    }
}

void Renderer::writeDescriptors() {
    const VkDevice dev = m_device.handle();
    const VkDescriptorPoolSize sizes[] = {
        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kFramesInFlight},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 8 * kFramesInFlight},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
         (3 + m_scene.textureCount() + LANTERN_MAX_VIEWS) * kFramesInFlight +
             6 * LANTERN_MAX_VIEWS},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 2 * m_desc.max_views},
    };
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.maxSets = 2 * kFramesInFlight + 1 + 2 * m_desc.max_views;
    pool.poolSizeCount = static_cast<uint32_t>(std::size(sizes));
    pool.pPoolSizes = sizes;
    VkDescriptorPool pool_handle = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(dev, &pool, nullptr, &pool_handle));
    m_pool = {dev, pool_handle};
    const std::vector<uint32_t> font = platform::packFontForGpu();
    m_font = vk::Buffer(m_device, {font.size() * sizeof(uint32_t),
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
    std::memcpy(m_font.mapped(), font.data(), font.size() * sizeof(uint32_t));
    for (FrameSlot& slot : m_slots) {
        writeSceneSet(slot);
        writeTonemapSet(slot);
    }
    writeGbufferSet();
    writeStorageSets();
}

// Per view: the hdr target the lighting pass adds to, the ldr one tonemap writes; both in
// GENERAL layout while a compute pass uses them.
void Renderer::writeStorageSets() {
    const VkDescriptorSetLayout layout = m_storage_layout.get();
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = m_pool.get();
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &layout;
    for (ViewTargets& t : m_targets) {
        VK_CHECK(vkAllocateDescriptorSets(m_device.handle(), &alloc, &t.hdr_storage));
        VK_CHECK(vkAllocateDescriptorSets(m_device.handle(), &alloc, &t.ldr_storage));
        const VkDescriptorImageInfo images[2] = {
            {VK_NULL_HANDLE, t.hdr.view(), VK_IMAGE_LAYOUT_GENERAL},
            {VK_NULL_HANDLE, t.ldr.view(), VK_IMAGE_LAYOUT_GENERAL}};
        VkWriteDescriptorSet w[2] = {{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET},
                                     {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}};
        for (uint32_t i = 0; i < 2; ++i) {
            w[i].dstSet = i == 0 ? t.hdr_storage : t.ldr_storage;
            w[i].descriptorCount = 1;
            w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
            w[i].pImageInfo = &images[i];
        }
        vkUpdateDescriptorSets(m_device.handle(), 2, w, 0, nullptr);
    }
}

void Renderer::writeSceneSet(FrameSlot& slot) {
    const VkDevice dev = m_device.handle();
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = m_pool.get();
    alloc.descriptorSetCount = 1;
    const VkDescriptorSetLayout scene_layout = m_scene_layout.get();
    alloc.pSetLayouts = &scene_layout;
    VK_CHECK(vkAllocateDescriptorSets(dev, &alloc, &slot.set));
    std::vector<VkDescriptorImageInfo> textures;
    for (uint32_t i = 0; i < m_scene.textureCount(); ++i) {
        textures.push_back({m_scene.textureSampler(i), m_scene.textureView(i),
                            VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
    }
    const VkImageLayout read = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    const VkDescriptorImageInfo shadow{m_shadow_sampler.handle(), m_shadow_map.view(), read};
    const VkDescriptorImageInfo env{m_linear_clamp.handle(), m_environment.radianceView(), read};
    const VkDescriptorImageInfo lut{m_linear_clamp.handle(), m_environment.brdfLutView(), read};
    const VkDescriptorBufferInfo buffers[] = {
        {slot.frame_ubo.handle(), 0, VK_WHOLE_SIZE},
        {slot.views.handle(), 0, VK_WHOLE_SIZE},
        {slot.instances.handle(), 0, VK_WHOLE_SIZE},
        {m_scene.materialBuffer().handle(), 0, VK_WHOLE_SIZE},
        {slot.lights.handle(), 0, VK_WHOLE_SIZE},
        {slot.clusters.handle(), 0, VK_WHOLE_SIZE},
    };
    const VkDescriptorBufferInfo prev_worlds{slot.prev_worlds.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorImageInfo* images[] = {&shadow, &env, &lut, textures.data()};
    std::vector<VkWriteDescriptorSet> writes;
    for (uint32_t b = 0; b < 11; ++b) {
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = slot.set;
        w.dstBinding = b;
        w.descriptorCount = b == 9 ? m_scene.textureCount() : 1;
        if (b < 6 || b == 10) {
            w.descriptorType =
                b == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            w.pBufferInfo = b == 10 ? &prev_worlds : &buffers[b];
        } else {
            w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
            w.pImageInfo = images[b - 6];
        }
        writes.push_back(w);
    }
    vkUpdateDescriptorSets(dev, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
}

void Renderer::writeTonemapSet(FrameSlot& slot) {
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = m_pool.get();
    alloc.descriptorSetCount = 1;
    const VkDescriptorSetLayout tonemap_layout = m_tonemap_layout.get();
    alloc.pSetLayouts = &tonemap_layout;
    VK_CHECK(vkAllocateDescriptorSets(m_device.handle(), &alloc, &slot.tonemap_set));
    std::vector<VkDescriptorImageInfo> hdr;
    for (const auto& t : m_targets) {
        hdr.push_back(
            {m_linear_clamp.handle(), t.hdr.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
    }
    const VkDescriptorBufferInfo font{m_font.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorBufferInfo hud{slot.hud.handle(), 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w[3] = {};
    for (uint32_t i = 0; i < 3; ++i) {
        w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        w[i].dstSet = slot.tonemap_set;
        w[i].dstBinding = i;
        w[i].descriptorCount = 1;
        w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    }
    w[0].descriptorCount = static_cast<uint32_t>(hdr.size());
    w[0].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w[0].pImageInfo = hdr.data();
    w[1].pBufferInfo = &font;
    w[2].pBufferInfo = &hud;
    vkUpdateDescriptorSets(m_device.handle(), 3, w, 0, nullptr);
}

}  // namespace lantern::render
