// RestirGiPass: the restir-gi tier's one indirect bounce, per view after restir-di's passes:
// one cosine ray per G-buffer pixel whose hit is shaded by emission + one point light from
// restir-di's alias table + the sun (each behind a shadow ray; a miss takes the sky), made a
// ReSTIR GI reservoir (Ouyang et al. 2021) with temporal reuse per stable view id
// (RestirGiInitial.comp) and spatial reuse with the reconnection Jacobian
// (RestirGiSpatial.comp, biased); the last pass writes the view's GI image (RGBA16F: diffuse
// indirect light per unit albedo) that the deferred lighting pass multiplies by the diffuse
// weight in place of the ambient's SH irradiance. A brute-force mode (RestirGiBruteForce.comp:
// many rays, every light) writes the same image for tests.
//
// Both ray paths, as RestirPass: compute shaders with ray queries (vk::RayPath::Query), or the
// same sources built as ray generation shaders (shaders/RtPath.glsl) of one ShadowRayPipeline
// with closest hits (RayHits::Closest: the bounce's ray is RtClosest.glsl's traceClosest).
//
// Contract: render thread; created at renderer start beside a RestirPass (same ray path),
// whose alias tables (per frame slot) it reads, so RestirPass::beginFrame runs first each
// frame. Owns its set 2 layout (RestirPass's bindings 0-8 + binding 9, the GI
// reservoirs), pipeline layout (sets 0 scene, 1 G-buffer, 2 this; gpu::RestirPush), its
// pipelines (three compute, or one RT pipeline with its SBT), one set per frame slot, the GI
// reservoir buffers and its own RestirHistorySlots. Reservoirs: one buffer per history slot (max
// views, each at the largest view size) holding the view id's temporal reservoirs, + two scratch
// buffers for the spatial passes; spatial results never feed back into the history (as in the
// paper).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/RestirPass.h"
#include "shared/Gpu.h"
#include "vk/Device.h"
#include "vk/Owned.h"
#include "vk/Resources.h"

namespace lantern::render {

struct RestirGiPassDesc {
    VkDescriptorSetLayout scene_layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout gbuffer_layout = VK_NULL_HANDLE;
    VkPipelineCache cache = VK_NULL_HANDLE;
    std::vector<VkAccelerationStructureKHR> tlas;  // per frame slot
    std::vector<VkBuffer> alias;                   // per frame slot: RestirPass's alias tables
    std::vector<VkImageView> images;               // per view: the GI image (GENERAL)
    std::vector<VkImage> image_handles;            // the same images (readback copies)
    std::vector<VkImageView> motion;               // per view: the motion target (sampled)
    VkSampler sampler = VK_NULL_HANDLE;            // nearest; texelFetch only
    VkBuffer geometries = VK_NULL_HANDLE;          // RtScene's table: hit points, alpha test
    VkBuffer indices = VK_NULL_HANDLE;
    VkBuffer vertices = VK_NULL_HANDLE;
    // restir-di's emissive triangles (after the point lights in its alias table): the hit
    // points' light is drawn from the whole table, a drawn triangle brings nothing (point
    // lights and the sun light the hits; an emitter hit brings its emission).
    VkBuffer triangles = VK_NULL_HANDLE;
    uint32_t triangle_count = 0;
    uint32_t max_width = 0;
    uint32_t max_height = 0;
    // The stages that read the GI image after the last pass (the lighting pass).
    VkPipelineStageFlags2 image_readers = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    bool debug_readback = false;  // tests: readback() copies of the images
};

struct RestirGiSettings {
    bool temporal = true;
    uint32_t spatial_passes = 1;  // 0..2
    bool brute_force = false;     // many rays, every light; no reservoirs (tests)
    bool sky = true;              // test hook off: rays that miss bring nothing
};

class RestirGiPass {
public:
    RestirGiPass(const vk::Device& device, const RestirGiPassDesc& desc);
    RestirGiPass(const RestirGiPass&) = delete;
    RestirGiPass& operator=(const RestirGiPass&) = delete;

    // Before recording frame `frame`: stale history slots freed.
    void beginFrame(uint64_t frame);
    // View `view`'s passes (its G-buffer sampled-readable, its motion target written, the
    // frame slot's alias table filled). `read_back`: with debug_readback, copy its image.
    void record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                VkDescriptorSet gbuffer_set, uint32_t view, uint32_t view_id, uint32_t width,
                uint32_t height, const RestirGiSettings& settings, bool read_back);
    // A frame drawn without restir-gi breaks every history.
    void reset() { m_slots.reset(); }
    // Tests: view `view`'s GI image as copied in frame slot `slot` (RGBA16F texels).
    std::vector<glm::vec4> readback(uint32_t slot, uint32_t view, uint32_t width,
                                    uint32_t height) const;

private:
    void createLayouts(const RestirGiPassDesc& desc);
    void writeSets(const RestirGiPassDesc& desc);
    void createPipelines(VkPipelineCache cache);
    enum Pass : uint32_t { kInitial, kSpatial, kBruteForce, kPassCount };
    void dispatch(VkCommandBuffer cmd, Pass pass, const gpu::RestirPush& push, uint32_t width,
                  uint32_t height);
    void copyOut(VkCommandBuffer cmd, uint32_t slot, uint32_t view, uint32_t width,
                 uint32_t height);

    const vk::Device& m_device;
    RestirGiPassDesc m_desc;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::RayPath m_path;
    VkPipelineStageFlags2 m_stage;  // the passes' shader stage (compute, or ray tracing)
    VkShaderStageFlags m_shader_stages;
    VkPipelineBindPoint m_bind;
    vk::Owned<VkPipeline> m_compute[kPassCount];  // Query: by Pass
    std::unique_ptr<ShadowRayPipeline> m_rt;      // Pipeline: its raygen shaders by Pass
    std::vector<VkDescriptorSet> m_sets;          // per frame slot
    std::vector<vk::Buffer> m_readback;           // per frame slot (debug_readback)
    std::vector<vk::Buffer> m_regions;            // history slots, then two scratch
    uint32_t m_region = 0;                        // reservoirs per region (max_width * max_height)
    uint32_t m_history_regions = 0;
    uint64_t m_frame = 0;
    RestirHistorySlots m_slots;
};

}  // namespace lantern::render
