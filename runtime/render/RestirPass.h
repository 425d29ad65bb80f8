// RestirPass: the restir-di tier's direct light from every light of the frame — its point
// lights and the scene's emissive triangles (EmissiveTriangles.h) —, per
// view after its G-buffer (and the sun's rt-shadows mask): RIS over LANTERN_RESTIR_CANDIDATES
// lights from a power alias table, one shadow ray a pixel (RestirSettings::final_visibility)
// (RestirInitial.comp), temporal reuse of the same view id's reservoirs reprojected by the
// motion target (same pass), spatial reuse (RestirSpatial.comp, 2 passes), the last pass
// writing the view's ReSTIR image (RGBA16F: the point lights' light) that the deferred
// lighting pass adds instead of its cluster loop. A brute-force mode (RestirBruteForce.comp:
// every light, one ray each) writes the same image for tests.
//
// Both ray paths, as RtShadowPass: on a ray-query device (vk::RayPath::Query) the three
// passes are compute shaders; on one with RT pipelines only (Pipeline, the H100's driver)
// they are the same sources built as ray generation shaders (shaders/RtPath.glsl) of one
// ShadowRayPipeline, one SBT, launched with vkCmdTraceRaysKHR. Same set layouts (stages
// aside), push constants, reservoir buffers and barriers (at the path's shader stage).
//
// Contract: render thread; created at renderer start on a Device with a ray path (the one
// it traces by). Owns its set 2 layout, pipeline layout (sets 0 scene, 1 G-buffer, 2 this;
// its own RestirPush), the pipelines (three compute, or one RT pipeline with its SBT), one
// set per frame slot, the alias-table upload buffers (per frame slot), the reservoir buffers
// and the history slots. Reservoirs: one buffer (region) per history slot (max_views of them,
// each twice the largest view: the history, then the fallbacks; a view's scale may change) +
// two scratch regions shared by all views (their passes are ordered by barriers); separate
// buffers, as one would pass lavapipe's 128 MiB maxStorageBufferRange. History slots are
// keyed by stable view id (ViewRequest::view_id), never by a view's index; an id not drawn
// for MotionHistory::kViewHistoryFrames frames frees its slot.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "render/ShadowRayPipeline.h"
#include "shared/Gpu.h"
#include "vk/Device.h"
#include "vk/Owned.h"
#include "vk/Resources.h"

namespace lantern::render {

struct RestirPassDesc {
    VkDescriptorSetLayout scene_layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout gbuffer_layout = VK_NULL_HANDLE;
    VkPipelineCache cache = VK_NULL_HANDLE;
    std::vector<VkAccelerationStructureKHR> tlas;  // per frame slot
    std::vector<VkImageView> images;               // per view: the ReSTIR image (GENERAL)
    std::vector<VkImage> image_handles;            // the same images (readback copies)
    std::vector<VkImageView> motion;               // per view: the motion target (sampled)
    VkSampler sampler = VK_NULL_HANDLE;            // nearest; texelFetch only
    VkBuffer geometries = VK_NULL_HANDLE;          // RtScene's table, for the alpha test
    VkBuffer indices = VK_NULL_HANDLE;
    VkBuffer vertices = VK_NULL_HANDLE;
    uint32_t max_width = 0;
    uint32_t max_height = 0;
    uint32_t light_capacity = 0;  // the most point lights a frame has
    // The scene's emissive triangles (EmissiveTriangleGpu, at least one entry) and their
    // power weights (emissivePower; one per triangle, none without): the alias table's
    // entries after the point lights'.
    VkBuffer triangles = VK_NULL_HANDLE;
    std::vector<float> triangle_weights;
    // The stages that read the ReSTIR image after the last pass (the lighting pass).
    VkPipelineStageFlags2 image_readers = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    bool debug_readback = false;  // tests: readback() copies of the images
};

struct RestirSettings {
    bool temporal = true;
    uint32_t spatial_passes = 2;
    bool brute_force = false;  // every light, one ray each; no reservoirs (tests)
    uint32_t brute_flags = 0;  // LANTERN_RESTIR_BRUTE_*: what the brute force leaves out
    // Spatial reuse with visibility-aware MIS weights (LANTERN_RESTIR_UNBIASED): a shadow ray
    // from each merged neighbour to the kept sample. Off: the weights without visibility.
    bool unbiased = false;
    // The bench: every shadow ray traced adds to raysTraced() (an atomic per ray).
    bool count_rays = false;
    // One shadow ray a pixel (biased mode; LANTERN_RESTIR_WRITE_BACK): the shaded sample's, or
    // where that one was seen here last frame the temporal merge's candidate's; what it finds
    // is written back into the history (RestirCommon.glsl's shadeOneRay). Off: the kept
    // candidate, the temporal winner and a reused sample are each traced (up to 3 rays a
    // pixel). The unbiased mode keeps those rays.
    bool final_visibility = true;
    // A neighbour's M counts in the spatial merge scaled by min(1, neighbour_m_ref / M of the
    // pixel's own reservoir): full where the pixel's history is short (a disocclusion), less
    // where it is already long. 0: plain M; < 0: the mode's default (kNeighbourMRefUnbiased
    // for the unbiased mode, plain M for the biased one).
    float neighbour_m_ref = -1.0f;
};

// Which history slot each stable view id uses. Plain CPU data (unit-testable).
class RestirHistorySlots {
public:
    struct Use {
        int32_t slot = -1;     // -1: none (kNoViewId, an id twice in a frame)
        bool history = false;  // the slot holds this id's reservoirs of an earlier frame
        uint32_t width = 0;    // ... drawn at this size
        uint32_t height = 0;
    };
    explicit RestirHistorySlots(uint32_t slots = 0) : m_entries(slots) {}
    // Starts `frame`: slots whose id was not drawn for `keep_frames` frames are freed.
    void beginFrame(uint64_t frame, uint64_t keep_frames);
    // The slot of `id` this frame (records its size for the next frame): its own, a free one,
    // or the one drawn longest ago (not this frame).
    Use acquire(uint32_t id, uint32_t width, uint32_t height);
    void reset();
    uint32_t used() const;

private:
    struct Entry {
        uint32_t id = 0xffffffffu;
        uint64_t frame = 0;
        uint32_t width = 0, height = 0;
    };
    uint64_t m_frame = 0;
    std::vector<Entry> m_entries;
};

// Whether reservoirs made with `prev` (last frame's light buffer) may be reused with `cur`:
// false where a light id now names another light (the count changed: a player's lantern came
// or went and shifted the ids after it), a light jumped more than kLightJumpRanges of its
// range in one frame (a respawn, a wrap-around), or its power changed more than
// kLightPowerJump times. Reservoirs carry visibility found with the old lights (an occluded
// sample's W is 0) and M-weight it 20 to 1 against this frame's candidates: after such a jump
// the image would take ~20 frames to catch up (measured: relMSE 1.7 the frame after a 6 m jump
// against 0.005 still). Motion within those bounds is followed frame by frame (ids re-evaluated).
inline constexpr float kLightJumpRanges = 0.25f;
extern const float kNeighbourMRefUnbiased;
inline constexpr float kLightPowerJump = 2.0f;
bool lightsContinue(std::span<const gpu::LightGpu> prev, std::span<const gpu::LightGpu> cur);

class RestirPass {
public:
    RestirPass(const vk::Device& device, const RestirPassDesc& desc);
    RestirPass(const RestirPass&) = delete;
    RestirPass& operator=(const RestirPass&) = delete;

    // Before recording frame `frame` in frame slot `slot`: the alias table of `lights` (the
    // frame's light buffer, same order) and the emissive triangles into the slot's buffer;
    // stale history slots freed, and every history dropped where the lights do not continue
    // last frame's (lightsContinue; the static triangles always do).
    void beginFrame(uint64_t frame, uint32_t slot, std::span<const gpu::LightGpu> lights);
    // View `view`'s passes (its G-buffer sampled-readable, its motion target written).
    // `read_back`: with debug_readback, copy its image into the slot's readback buffer.
    // `after_initial`: called once between the initial (or brute-force) pass and the spatial
    // ones — the renderer's timing mark; it may end and restart the command buffer
    // (PassTiming::Fences), so the pass binds its sets again after it.
    void record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                VkDescriptorSet gbuffer_set, uint32_t view, uint32_t view_id, uint32_t width,
                uint32_t height, const RestirSettings& settings, bool read_back,
                const std::function<void()>& after_initial = {});
    // A frame drawn without restir-di (or a restart of frame numbers) breaks every history.
    void reset() { m_slots.reset(); }
    // Tests: view `view`'s image as copied in frame slot `slot` (RGBA16F texels, rows of width).
    std::vector<glm::vec4> readback(uint32_t slot, uint32_t view, uint32_t width,
                                    uint32_t height) const;
    const RestirHistorySlots& historySlots() const { return m_slots; }
    vk::RayPath path() const { return m_path; }
    // The shader stage its passes run in (compute, or ray tracing).
    VkPipelineStageFlags2 stage() const { return m_stage; }
    // Frame slot `slot`'s alias table (restir-gi draws its hit points' light from it).
    VkBuffer aliasTable(uint32_t slot) const { return m_alias[slot].handle(); }
    // Frames whose history was dropped because the lights jumped (lightsContinue false).
    uint64_t lightJumps() const { return m_light_jumps; }
    // Shadow rays traced by passes recorded with RestirSettings::count_rays since
    // resetRays(); read and reset only while no frame is in flight (after Renderer::flush).
    uint64_t raysTraced() const;
    void resetRays();

private:
    void createLayouts(const RestirPassDesc& desc);
    void writeSets(const RestirPassDesc& desc);
    void createPipelines(VkPipelineCache cache);
    enum Pass : uint32_t { kInitial, kSpatial, kBruteForce, kPassCount };
    void dispatch(VkCommandBuffer cmd, Pass pass, const gpu::RestirPush& push, uint32_t width,
                  uint32_t height);
    void copyOut(VkCommandBuffer cmd, uint32_t slot, uint32_t view, uint32_t width,
                 uint32_t height);
    size_t aliasCapacity() const { return m_desc.light_capacity + m_desc.triangle_weights.size(); }

    const vk::Device& m_device;
    RestirPassDesc m_desc;
    vk::RayPath m_path;
    VkPipelineStageFlags2 m_stage;
    VkShaderStageFlags m_shader_stages;
    VkPipelineBindPoint m_bind;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Owned<VkPipeline> m_compute[kPassCount];  // Query: by Pass
    std::unique_ptr<ShadowRayPipeline> m_rt;      // Pipeline: its raygen shaders by Pass
    std::vector<VkDescriptorSet> m_sets;          // per frame slot
    std::vector<vk::Buffer> m_alias;              // per frame slot
    std::vector<vk::Buffer> m_readback;           // per frame slot (debug_readback)
    vk::Buffer m_ray_count;                       // binding 10: one uint (count_rays)
    std::vector<gpu::AliasEntryGpu> m_table;
    std::vector<float> m_weights;
    std::vector<vk::Buffer> m_regions;  // history slots, then two scratch
    uint32_t m_region = 0;              // reservoirs per region (max_width * max_height)
    uint32_t m_history_regions = 0;
    uint64_t m_frame = 0;
    RestirHistorySlots m_slots;
    std::vector<gpu::LightGpu> m_prev_lights;
    uint64_t m_light_jumps = 0;
};

}  // namespace lantern::render
