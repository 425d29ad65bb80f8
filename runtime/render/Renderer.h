// Renderer: draws N cameras of one scene in one command buffer per frame, sharing
// every scene buffer, texture and the sun's shadow map, and reads views back into a
// host-cached ring for encoders or PNG files.
// Contract: owned and driven by the render thread alone. Two frames in flight: the
// CPU records frame N while the GPU may still run N-1; render() waits only for
// frame N-2, whose slot it reuses, and hands that finished frame to the caller.
// Per-view targets are allocated once at RendererDesc's largest size; a smaller view
// renders into a sub-rectangle, so nothing is allocated per frame.
// Per-view history (motion vectors) is keyed by ViewRequest::view_id, never by a view's
// index in a frame's list; MotionHistory.h says what is kept and for how long.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "render/Camera.h"
#include "render/ClusterBuildPass.h"
#include "render/DrawLists.h"
#include "render/FrameTimings.h"
#include "render/LightClusters.h"
#include "render/MotionHistory.h"
#include "render/ReferencePass.h"
#include "render/RestirGiPass.h"
#include "render/RestirPass.h"
#include "render/RtGbufferPass.h"
#include "render/RtScene.h"
#include "render/RtShadowPass.h"
#include "render/SceneGpu.h"
#include "render/SceneLighting.h"
#include "render/ShadowRegions.h"
#include "vk/AccelerationStructure.h"
#include "vk/Barriers.h"
#include "vk/Owned.h"
#include "vk/Resources.h"
#include "vk/RetireList.h"

namespace lantern::vk {
class Device;
}

namespace lantern::render {

class EnvironmentGpu;

// The most frames the renderer keeps in flight; RendererDesc::frames_in_flight picks 1 or 2.
constexpr uint32_t kFramesInFlight = 2;

// How the per-view full-screen passes (deferred lighting, tonemap) run. A data-centre GPU
// (H100/H200) runs pixel shaders on a few graphics-capable units only: compute there is
// 16x (lighting) and 12x (tonemap) faster per 1080p view; on llvmpipe the full-screen
// triangle is ~10 % cheaper. Auto: compute unless the device is a CPU.
enum class PassKind { Auto, Fragment, Compute };

// How per-pass GPU times are measured. Timestamps: queries in the frame's one command
// buffer (free, pipelined). Fences: the frame is cut at every timing mark into its own
// submit, waited for on the CPU, and each pass's time is the steady clock between the
// waits — frames become serial, so only for benches; on lavapipe it is the only way to
// time compute dispatches (its timestamps read ~0.05 ms around a 50 ms dispatch:
// ../shared/MACHINE.md).
enum class PassTiming { Timestamps, Fences };

struct RendererDesc {
    uint32_t max_views = 4;
    uint32_t max_width = 1280;
    uint32_t max_height = 720;
    uint32_t shadow_size = 2048;
    uint32_t readback_ring = kFramesInFlight + 1;  // a consumer has one frame to copy out
    // 1..kFramesInFlight; 0: one on a CPU device (its "GPU" is the cores the host's own
    // work needs, so a second frame buys little throughput and a frame of input latency),
    // two elsewhere.
    uint32_t frames_in_flight = 0;
    VkPipelineCache pipeline_cache = VK_NULL_HANDLE;  // owned by the caller, outlives the renderer
    uint32_t mutation_flags = 0;  // LANTERN_MUTATE_*: deliberately wrong shading for tests
    float exposure = 1.0f;
    uint32_t max_dynamic_instances = 1024;  // the game's avatars, fireflies, lanterns
    uint32_t max_dynamic_lights = 512;
    // Every point light evaluated at every pixel, no culling (the reference image the
    // clustered one is tested against).
    bool reference_lights = false;
    uint32_t light_list_words_per_cluster = 32;  // average room for light indices
    // Tests only: at most this many lights per cluster (0: no cap), the faintest dropped,
    // to prove that the reference comparison notices missing light.
    uint32_t cluster_light_cap = 0;
    PassKind passes = PassKind::Auto;
    // Tests only: a host-visible buffer per frame slot that ViewRequest::read_motion copies a
    // view's motion vectors into (CompletedFrame::motion). Off: no buffer, no copy.
    bool debug_motion_readback = false;
    // Tests only: a host-visible buffer per frame slot that ViewRequest::read_restir copies a
    // view's ReSTIR image into (CompletedFrame::restir). Off: no buffer, no copy.
    bool debug_restir_readback = false;
    // A host-visible buffer per frame slot that ViewRequest::read_hdr copies a view's HDR
    // target into (CompletedFrame::hdr): the reference and relMSE. Off: no buffer, no copy.
    bool debug_hdr_readback = false;
};

// Where the light clusters are built. Auto: on the CPU on a CPU device (llvmpipe's "GPU" is
// the same cores, and there the CPU build is the cheaper one), by compute elsewhere (on the
// H200 the CPU build bounded the host frame). Either path can be forced: tests run the
// compute build on lavapipe, the bench runs both side by side.
enum class ClusterBuild { Auto, Cpu, Gpu };

// Switches that may change between frames: the bench compares a frame with and without
// each, side by side in one run.
struct RenderToggles {
    bool point_lights = true;         // off: sun and sky only (the lights' floor)
    bool static_shadow_cache = true;  // off: every shadow caster drawn every frame
    bool coarse_lods = true;          // off: every draw at full detail (DrawLists.h)
    ClusterBuild cluster_build = ClusterBuild::Auto;  // LightClusters.h or ClusterBuildPass.h
    // The rt-shadows tier: the sun and each pixel's first cluster lights shadowed by rays
    // (RtShadowPass) instead of the shadow map. Only where rtShadowsAvailable(); the
    // shadow map is still drawn for the blended (forward) surfaces.
    bool rt_shadows = false;
    // The G-buffer pass also writes per-pixel motion vectors (shaders/Gbuffer.glsl's
    // motionVector) and the renderer keeps per-view and per-instance history for them; for
    // the tiers that reuse earlier frames (ReSTIR). Off: the pass, its cost and its
    // pipelines are raster's own, and all history is forgotten.
    bool motion_vectors = false;
    // The restir-di tier (RestirPass): the point lights by ReSTIR — every light of the frame,
    // one reservoir sample per pixel with its shadow ray — instead of the cluster lists; the
    // sun keeps its rt-shadows ray (implied), motion vectors are implied. Only where
    // restirAvailable() (a ray path: ray query or RT pipeline).
    bool restir_di = false;
    bool restir_temporal = true;         // reuse of the view id's last reservoirs
    uint32_t restir_spatial_passes = 2;  // spatial reuse passes (0: none)
    // Tests: every light at every pixel with one shadow ray each, in place of the reservoirs
    // (what ReSTIR converges to).
    bool restir_brute_force = false;
    uint32_t restir_brute_flags = 0;  // LANTERN_RESTIR_BRUTE_*: lights or rays left out
    // Spatial reuse normalised by visibility (RestirSettings::unbiased): unbiased, one more
    // shadow ray per neighbour. Off: the biased 1/M merge (light leaks past shadow edges).
    bool restir_unbiased = false;
    // The bench: restir-di's passes count their shadow rays (restirRaysTraced).
    bool restir_count_rays = false;
    // restir-di's one shadow ray a pixel (RestirSettings::final_visibility). Off: the kept
    // candidate, the temporal winner and a reused sample are traced (up to 3 rays a pixel).
    bool restir_final_visibility = true;
    // Spatial reuse's confidence in a neighbour (RestirSettings::neighbour_m_ref); < 0: the
    // pass's default.
    float restir_neighbour_m_ref = -1.0f;
    // The restir-gi tier (RestirGiPass): restir-di (implied) + one indirect bounce by ReSTIR GI,
    // the diffuse indirect light replacing the ambient's SH irradiance. Only where
    // restirGiAvailable() (either ray path, as restir-di).
    bool restir_gi = false;
    bool restir_gi_temporal = true;         // reuse of the view id's last GI reservoirs
    uint32_t restir_gi_spatial_passes = 1;  // spatial reuse passes (0..2)
    // Tests: many cosine rays per pixel, every light at each hit, in place of the reservoirs.
    bool restir_gi_brute_force = false;
    bool restir_gi_sky = true;  // test hook off: a GI ray that misses brings no sky light
    // Ray-traced primary visibility (RtGbufferPass): at the ReSTIR tiers only (ignored
    // elsewhere), each view's G-buffer is written by camera rays instead of raster draws,
    // through the view's lens (Camera::lens: a fisheye only here). Only where
    // rtPrimaryAvailable() (either ray path).
    bool rt_primary = false;
    // Test hook: a fisheye's motion vectors project the previous position through a pinhole
    // (the camera's yfov) instead of the previous fisheye, i.e. a broken lens reprojection.
    bool rt_primary_pinhole_motion = false;
    // The reference of the direct light (ReferencePass, shaders/Reference.comp) in place of
    // the deferred lighting pass: every light behind its own ray, no tiles, no cap. Only where
    // referenceAvailable(); rt_shadows is then not drawn (the reference traces its own rays).
    bool reference = false;
    // Test hook: the reference's rays all count as unblocked (the raster path's unshadowed
    // point lights), LANTERN_REFERENCE_NO_VISIBILITY.
    bool reference_no_visibility = false;
    // The reference's emissive-light samples per pixel (`--spp N`, triangles drawn by power),
    // each with its own shadow ray; delta lights are exact with one.
    uint32_t reference_spp = 1;
};

// One mesh of the scene placed this frame (not part of the glTF's node tree).
struct DynamicInstance {
    uint32_t mesh = 0;
    glm::mat4 world{1.0f};
    glm::vec4 tint{1.0f};
    bool cast_shadow = true;       // small glowing things (fireflies) cast none
    uint32_t hidden_in_views = 0;  // bit v: not drawn in view v (a first-person player's own body)
    // Stable for the thing's life (GameHost: game::Instance::key), unique in a frame; the
    // renderer keeps last frame's world matrix per key for motion vectors. 0: no history
    // (motion vectors say "unknown" on it). The renderer, not the caller, keeps the previous
    // matrix: it alone knows which frame was drawn last, and callers stay one-matrix simple.
    uint32_t key = 0;
};

// A window's swapchain image this frame's views are copied into (split-screen).
struct PresentTarget {
    VkImage image = VK_NULL_HANDLE;
    VkExtent2D extent{0, 0};
    VkSemaphore acquired = VK_NULL_HANDLE;            // waited on before the copy
    VkSemaphore done = VK_NULL_HANDLE;                // signalled when the image may be presented
    std::array<VkRect2D, LANTERN_MAX_VIEWS> rects{};  // where view i goes
};

// What changes from frame to frame besides the cameras. Empty: the static scene.
struct FrameContent {
    const PresentTarget* present = nullptr;
    std::span<const DynamicInstance> instances;
    std::span<const gpu::LightGpu> lights;
    float time_seconds = 0.0f;         // drives animated surfaces (water)
    std::span<const std::string> hud;  // one line per view (score, timer), may be empty
};

struct ViewRequest {
    Camera camera;
    uint32_t width = 640;
    uint32_t height = 360;
    bool readback = true;
    // Who this view is, stable across frames whatever its place in the list and its size:
    // the key of its history. GameHost: the player's game::PlayerId (a local player's or a
    // thin peer's; stable across host migration). render, bench, calibration: 0..N-1 for a
    // fixed list. Unique in a frame; kNoViewId: no history, none kept.
    uint32_t view_id = kNoViewId;
    bool read_motion = false;  // with RendererDesc::debug_motion_readback: CompletedFrame::motion
    // With RendererDesc::debug_restir_readback on a restir-di frame: CompletedFrame::restir.
    // Not together with read_motion (the motion target would leave the layout ReSTIR reads).
    bool read_restir = false;
    // The same for restir-gi's GI image (CompletedFrame::restir_gi), on a restir-gi frame.
    bool read_restir_gi = false;
    bool read_hdr = false;  // with RendererDesc::debug_hdr_readback: CompletedFrame::hdr
};

// One view's pixels, valid until render() is called readback_ring - 1 more times.
struct ViewImage {
    uint32_t view = 0;
    uint32_t width = 0;
    uint32_t height = 0;
    const uint8_t* rgba = nullptr;  // tightly packed rows, width * 4 bytes each
    uint32_t view_id = kNoViewId;
};

// A view's motion target read back (tests): texels as shaders/Gbuffer.glsl's motionVector
// writes them, width * height, rows top to bottom. Also a view's ReSTIR image (the point
// lights' linear light, CompletedFrame::restir).
struct MotionImage {
    uint32_t view = 0;
    uint32_t view_id = kNoViewId;
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<glm::vec4> texels;
};

// A view's HDR target read back (the radiance before exposure and tonemap, blended surfaces
// drawn): width * height texels of RGBA, rows top to bottom.
struct HdrImage {
    uint32_t view = 0;
    uint32_t view_id = kNoViewId;
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<glm::vec4> texels;
};

struct CompletedFrame {
    uint64_t frame = 0;
    FrameTimings timings;
    std::vector<ViewImage> images;
    std::vector<uint32_t> view_ids;      // per view of the frame, in its order
    std::vector<MotionImage> motion;     // views that asked (read_motion) on a motion frame
    std::vector<MotionImage> restir;     // views that asked (read_restir) on a restir-di frame
    std::vector<MotionImage> restir_gi;  // views that asked (read_restir_gi) at restir-gi
    std::vector<HdrImage> hdr;           // views that asked (read_hdr)
};

using FrameCallback = std::function<void(const CompletedFrame&)>;

class Renderer {
public:
    Renderer(const vk::Device& device, const SceneGpu& scene, const EnvironmentGpu& environment,
             const SceneLighting& lighting, const RendererDesc& desc);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Records and submits one frame of `views` (at most max_views, each within the
    // largest size). Frame N-2, if it was still pending, is completed first and
    // passed to on_complete. Returns the new frame's number.
    uint64_t render(std::span<const ViewRequest> views, const FrameCallback& on_complete,
                    const FrameContent& content = {});
    // Completes the frame whose slot the next render() reuses (if still pending), so
    // the caller may reuse that slot's per-frame objects (e.g. an acquire semaphore).
    void prepareNextFrame(const FrameCallback& on_complete);
    uint32_t nextSlot() const { return static_cast<uint32_t>(m_next_frame % m_frames_in_flight); }
    uint32_t framesInFlight() const { return m_frames_in_flight; }
    // Completes, oldest first, the frames in flight whose fence has signalled; never
    // waits. Lets a host that sleeps for its frame-rate cap stream a view as soon as it
    // is read back instead of when its slot is reused. Returns how many completed.
    size_t pollCompleted(const FrameCallback& on_complete);
    // Waits for every frame in flight and completes them in order.
    void flush(const FrameCallback& on_complete);
    // Draws throw-away frames — one small view that sees the whole scene, with `content`;
    // one at raster and, where rays are available, one at rt-shadows — and waits for them,
    // so that every pipeline and state a frame of either tier uses is compiled before a
    // frame anyone sees (llvmpipe builds its shader variants at their first draw: 0.5-0.9
    // s). Nothing is passed on; frame numbers start again at 0. Returns the wall time, ms.
    double warmUp(const FrameContent& content);
    // A resource the last submitted frame may still read: destroyed once that frame
    // has completed, never earlier (per-frame retire list, no captured lambdas).
    void retire(vk::Buffer&& buffer);
    void retire(vk::Image&& image);
    size_t retiredPending() const;

    // rt-shadows can be drawn: the device was created with a ray path (DeviceDesc::
    // ray_tracing on a device that has one), and the path it traces with.
    bool rtShadowsAvailable() const { return m_rt_pass != nullptr; }
    // Frames recorded at rt-shadows, warmUp()'s included (it is not reset with the frame
    // numbers): where rays are available, warm-up draws a frame at each tier, so no frame
    // anyone sees waits for a ray pipeline's first-use compile, whichever tier runs.
    uint64_t rtFramesRecorded() const { return m_rt_frames; }
    // The same for restir-di (its frames are not counted above).
    uint64_t restirFramesRecorded() const { return m_restir_frames; }
    // Shadow rays restir-di traced with restir_count_rays since the last reset (after flush).
    uint64_t restirRaysTraced() const { return m_restir ? m_restir->raysTraced() : 0; }
    void resetRestirRays() {
        if (m_restir) m_restir->resetRays();
    }
    vk::RayPath rtPath() const;
    // restir-di can be drawn: a device with a ray path (ray query or RT pipeline, rtPath()).
    bool restirAvailable() const { return m_restir != nullptr; }
    // restir-gi can be drawn (beside restir-di, by the same ray path).
    bool restirGiAvailable() const { return m_restir_gi != nullptr; }
    // RenderToggles::rt_primary can be drawn (a device with a ray path and restir-di).
    bool rtPrimaryAvailable() const { return m_rt_gbuffer != nullptr && m_restir != nullptr; }
    // Why restir-di / restir-gi cannot be drawn (empty when they can): no ray path, or views
    // too large for the device's reservoir buffers.
    const std::string& restirBlocker() const { return m_restir_blocker; }
    const std::string& restirGiBlocker() const { return m_restir_gi_blocker; }
    const RtSceneStats* rtSceneStats() const;
    void retire(vk::AccelerationStructure&& as);
    // The reference (RenderToggles::reference) can be drawn: a device with a ray path (ray
    // query or RT pipeline; DeviceDesc::ray_tracing on) with compute lighting passes
    // (PassKind::Compute on a CPU device).
    bool referenceAvailable() const { return m_reference != nullptr; }

    const RendererDesc& desc() const { return m_desc; }
    bool computePasses() const { return m_compute_passes; }
    void setToggles(const RenderToggles& toggles) { m_toggles = toggles; }
    // From the next frame recorded; FrameTimings::fenced says which a frame used.
    void setPassTiming(PassTiming timing) { m_pass_timing = timing; }
    PassTiming passTiming() const { return m_pass_timing; }
    const RenderToggles& toggles() const { return m_toggles; }
    uint64_t nextFrame() const { return m_next_frame; }

private:
    struct ViewTargets {
        vk::Image hdr;
        vk::Image depth;
        vk::Image albedo;  // G-buffer, shaders/Gbuffer.glsl
        vk::Image normals;
        vk::Image material;
        vk::Image ldr;
        vk::Image shadow_mask;  // rt-shadows: RGBA8, always in GENERAL layout
        vk::Image motion;       // RGBA16F, written on motion-vector frames only
        vk::Image restir;       // restir-di: the point lights' light, RGBA16F, always GENERAL
        vk::Image restir_gi;    // restir-gi: diffuse indirect light per albedo, likewise
        VkDescriptorSet hdr_storage = VK_NULL_HANDLE;  // hdr for the lighting pass to add to
        VkDescriptorSet ldr_storage = VK_NULL_HANDLE;  // ldr for tonemap to write
        std::vector<vk::Buffer> readback;              // ring
    };
    struct FrameSlot {
        vk::Owned<VkCommandPool> pool;
        VkCommandBuffer cmd = VK_NULL_HANDLE;
        vk::Owned<VkFence> fence;
        vk::Owned<VkQueryPool> queries;
        vk::Buffer frame_ubo;
        vk::Buffer views;
        vk::Buffer instances;  // static instances, then this frame's dynamic ones
        vk::Buffer lights;
        vk::Buffer clusters;         // (offset, count) per cluster of every view, then light lists
        vk::Buffer hud;              // LANTERN_HUD_CHARS uints per view
        vk::Buffer prev_worlds;      // per instance, its previous world matrix (Gpu.h)
        vk::Buffer motion_readback;  // debug_motion_readback: max_views motion images
        vk::Buffer hdr_readback;     // debug_hdr_readback: max_views HDR images
        VkDescriptorSet set = VK_NULL_HANDLE;
        VkDescriptorSet tonemap_set = VK_NULL_HANDLE;
        std::array<uint32_t, LANTERN_MAX_VIEWS> hud_scale{};
        vk::RetireList retired;
        bool pending = false;
        uint64_t frame = 0;
        std::vector<ViewRequest> requests;
        double record_ms = 0.0;
        double clusters_ms = 0.0;  // of record_ms: the light-cluster build
        std::vector<FrameTimings::ViewDraws> view_draws;
        uint64_t light_entries = 0;
        uint32_t max_lights_per_cluster = 0;
        uint64_t light_entries_dropped = 0;
        bool rt_shadows = false;  // recorded at rt-shadows (its ray timings mean something)
        bool motion = false;      // recorded with motion vectors
        bool restir = false;      // recorded at restir-di
        bool restir_gi = false;   // recorded at restir-gi (restir set too)
        bool rt_primary = false;  // G-buffers by camera rays (restir set too)
        bool fenced = false;      // recorded with PassTiming::Fences
        std::vector<uint64_t> fence_stamps;  // Fences: steady ns at each mark's wait
        // Its light clusters were built by ClusterBuildPass (and its stats come from there).
        bool gpu_clusters = false;
    };

    void createLayouts();
    void createPipelines();
    void createTargets();
    void createFrameSlots();
    void writeDescriptors();
    void writeSceneSet(FrameSlot& slot);
    void writeTonemapSet(FrameSlot& slot);
    void writeGbufferSet();
    void writeStorageSets();
    void recordGbufferBarriers(VkCommandBuffer cmd, const ViewTargets& target);
    // A timing mark `query` (FrameQueries.h) after the work recorded so far.
    void mark(VkCommandBuffer cmd, FrameSlot& slot, VkPipelineStageFlags2 stage, uint32_t query);
    void beginRecording(FrameSlot& slot);
    void bindFrameState(VkCommandBuffer cmd, FrameSlot& slot);
    void complete(FrameSlot& slot, const FrameCallback& on_complete);
    FrameSlot& lastSubmitted();
    void writeFrameData(FrameSlot& slot, std::span<const ViewRequest> views,
                        const FrameContent& content);
    void gatherContent(FrameSlot& slot, const FrameContent& content);
    void fitShadow();
    void record(FrameSlot& slot, std::span<const ViewRequest> views, const FrameContent& content);
    void recordShadow(VkCommandBuffer cmd, FrameSlot& slot);
    void recordView(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                    const ViewRequest& request);
    void recordTonemap(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                       const ViewRequest& request);
    void recordPresent(VkCommandBuffer cmd, std::span<const ViewRequest> views,
                       const PresentTarget& target);
    void recordReadback(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                        const ViewRequest& request);
    enum class ShadowCasters { Static, Dynamic, All };
    void drawShadowCasters(VkCommandBuffer cmd, ShadowCasters which);
    void shadowPass(VkCommandBuffer cmd, const vk::Image& image, ShadowCasters which, bool load,
                    VkRect2D area);
    bool updateShadowFromCache(VkCommandBuffer cmd, vk::ImageTransition& map);
    void drawGbuffer(VkCommandBuffer cmd, uint32_t view, const ViewDrawLists& lists, bool motion);
    void createRtGbuffer();
    // The view's lens as the shaders see it (a fisheye only on rt_primary frames).
    gpu::LensGpu lensOf(const FrameSlot& slot, const ViewRequest& request) const;
    // Motion vectors (RendererMotion.cpp).
    void writeMotionData(FrameSlot& slot, std::span<const DynamicInstance> dynamic);
    void viewMotion(const ViewRequest& request, gpu::ViewGpu& view);
    void recordMotionDone(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                          const ViewRequest& request);
    void collectMotion(const FrameSlot& slot, CompletedFrame& done) const;
    // The reference and HDR readback (RendererReference.cpp).
    void createReference();
    bool referenceOn() const { return m_toggles.reference && m_reference != nullptr; }
    // Compute passes: the stages that write hdr as a storage image (the lighting pass, and
    // the reference's ray generation shader on the RT-pipeline path).
    VkPipelineStageFlags2 hdrStorageStages() const {
        return VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | (m_reference ? m_reference->stage() : 0);
    }
    void recordReference(VkCommandBuffer cmd, const FrameSlot& slot, uint32_t view,
                         const ViewRequest& request);
    void recordHdrReadback(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                           const ViewRequest& request);
    void collectHdr(const FrameSlot& slot, CompletedFrame& done) const;
    void recordLighting(VkCommandBuffer cmd, const FrameSlot& slot, const ViewTargets& target,
                        uint32_t view, const ViewRequest& request);
    void drawBlended(VkCommandBuffer cmd, const ViewTargets& target, uint32_t view,
                     const ViewRequest& request, const ViewDrawLists& lists);
    void createGbufferLayout();
    void createRayTracing();
    // restir-gi implies restir-di.
    bool restirOn() const {
        return (m_toggles.restir_di || m_toggles.restir_gi) && m_restir != nullptr;
    }
    bool rtOn() const { return (m_toggles.rt_shadows || restirOn()) && m_rt_pass != nullptr; }
    // restir-di (RendererRestir.cpp).
    void createRestir();
    void createEmissive();  // m_emissive, before createRestir and createReference
    void recordRestir(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                      const ViewRequest& request);
    void collectRestir(const FrameSlot& slot, CompletedFrame& done) const;
    bool restirGiOn() const { return m_toggles.restir_gi && m_restir_gi != nullptr; }
    void recordRestirGi(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                        const ViewRequest& request);
    // The stage of the lighting and tonemap passes (compute or fragment, PassKind).
    VkPipelineStageFlags2 passStage() const {
        return m_compute_passes ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
                                : VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    }
    VkShaderStageFlags passShaderStage() const {
        return m_compute_passes ? VK_SHADER_STAGE_COMPUTE_BIT : VK_SHADER_STAGE_FRAGMENT_BIT;
    }
    // The lighting layout's push range: the scene layout's on the graphics path, so that
    // set 0 stays bound across the two.
    VkShaderStageFlags lightingPushStages() const {
        return m_compute_passes ? VK_SHADER_STAGE_COMPUTE_BIT
                                : VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    }
    VkPipelineBindPoint passBindPoint() const {
        return m_compute_passes ? VK_PIPELINE_BIND_POINT_COMPUTE : VK_PIPELINE_BIND_POINT_GRAPHICS;
    }
    void recordTlas(VkCommandBuffer cmd, FrameSlot& slot, const FrameContent& content);
    // Light clusters (RendererClusters.cpp): which build a frame gets, the compute one's
    // creation at its first frame and its recording.
    bool gpuClustersFor() const;
    void recordClusters(VkCommandBuffer cmd, FrameSlot& slot);
    void recordRtShadows(VkCommandBuffer cmd, FrameSlot& slot, uint32_t view,
                         const ViewRequest& request);
    void issue(VkCommandBuffer cmd, const DrawItem& d, uint32_t view, bool cull_back_faces);

    const vk::Device& m_device;
    const SceneGpu& m_scene;
    const EnvironmentGpu& m_environment;
    SceneLighting m_lighting;
    RendererDesc m_desc;
    RenderToggles m_toggles;
    PassTiming m_pass_timing = PassTiming::Timestamps;
    glm::mat4 m_shadow_view_proj{1.0f};
    float m_shadow_texel_world = 0.0f;

    vk::Owned<VkDescriptorSetLayout> m_scene_layout;
    vk::Owned<VkDescriptorSetLayout> m_tonemap_layout;
    vk::Owned<VkDescriptorSetLayout> m_gbuffer_layout;  // set 1 of the lighting pass
    vk::Owned<VkDescriptorSetLayout> m_storage_layout;  // one view's hdr or ldr, for compute
    vk::Owned<VkPipelineLayout> m_lighting_pipeline_layout;
    VkDescriptorSet m_gbuffer_set = VK_NULL_HANDLE;  // every view's G-buffer, all frames
    vk::Owned<VkPipelineLayout> m_scene_pipeline_layout;
    vk::Owned<VkPipelineLayout> m_tonemap_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Buffer m_font;                              // runtime/image/BitmapFont.h's GPU glyph rows
    vk::Owned<VkPipeline> m_shadow_pipeline;        // opaque casters: no fragment stage
    vk::Owned<VkPipeline> m_shadow_alpha_pipeline;  // masked and blended casters
    vk::Owned<VkPipeline> m_gbuffer_pipeline;
    vk::Owned<VkPipeline> m_gbuffer_masked_pipeline;
    vk::Owned<VkPipeline> m_gbuffer_motion_pipeline;  // the same with the motion target
    vk::Owned<VkPipeline> m_gbuffer_masked_motion_pipeline;
    vk::Owned<VkPipeline> m_lighting_pipeline;  // compute or a full-screen triangle
    vk::Owned<VkPipeline> m_blend_pipeline;
    vk::Owned<VkPipeline> m_tonemap_pipeline;  // compute or a full-screen triangle
    vk::Sampler m_shadow_sampler;
    vk::Sampler m_linear_clamp;
    vk::Sampler m_nearest_clamp;
    vk::Image m_shadow_map;            // what views sample: static + this frame's moving casters
    vk::Image m_shadow_static;         // the static casters alone, drawn once
    bool m_shadow_map_ready = false;   // in SHADER_READ_ONLY layout, holding a whole map
    bool m_shadow_map_cached = false;  // = the static map + m_shadow_last's casters
    bool m_shadow_static_ready = false;
    std::vector<TexelRect> m_shadow_last, m_shadow_now, m_shadow_restore;
    std::vector<VkImageCopy> m_shadow_copies;
    std::vector<ViewTargets> m_targets;
    std::unique_ptr<RtScene> m_rt_scene;
    std::unique_ptr<RtShadowPass> m_rt_pass;
    std::unique_ptr<RestirPass> m_restir;
    std::unique_ptr<RestirGiPass> m_restir_gi;
    std::string m_restir_blocker = "the device was created without ray tracing";
    std::string m_restir_gi_blocker = "the device was created without ray tracing";
    uint64_t m_gi_light_jumps = 0;  // RestirPass::lightJumps() when restir-gi last looked
    std::unique_ptr<ReferencePass> m_reference;
    std::unique_ptr<RtGbufferPass> m_rt_gbuffer;  // ray-traced primary visibility
    // The static scene's emissive triangles (SceneLighting::emissive_triangles), uploaded once
    // for restir-di and the reference (at least one entry, so the binding is never empty).
    vk::Buffer m_emissive;
    VkShaderStageFlags m_rt_stages = 0;  // what sets 0 and 1 add for the shadow ray shaders
    // Who reads the G-buffer after it is written: the lighting pass, and the shadow rays.
    VkPipelineStageFlags2 m_gbuffer_readers = VK_PIPELINE_STAGE_2_NONE;
    bool m_compute_passes = true;  // PassKind resolved for this device
    bool m_masks_ready = false;    // the masks went UNDEFINED → GENERAL
    std::array<FrameSlot, kFramesInFlight> m_slots;
    uint64_t m_next_frame = 0;
    uint64_t m_rt_frames = 0;      // recorded at rt-shadows, warm-up included
    uint64_t m_restir_frames = 0;  // recorded at restir-di, warm-up included
    uint32_t m_frames_in_flight = kFramesInFlight;
    uint32_t m_queries_per_frame = 0;
    // Reused every frame, so recording allocates nothing once they have grown.
    ViewDrawLists m_view_draws;
    ClusterOutput m_cluster_out;
    std::unique_ptr<ClusterBuildPass> m_cluster_build;       // made at the first frame that uses it
    std::vector<ClusterGrid> m_cluster_grids;                // this frame's, by view
    uint32_t m_cluster_headers = 0;                          // header words of the largest views
    uint32_t m_cluster_words = 0;                            // the whole cluster buffer
    std::array<glm::mat4, LANTERN_MAX_VIEWS> m_view_proj{};  // this frame's, by view
    std::array<float, LANTERN_MAX_VIEWS> m_view_pixels_per_unit{};  // buildViewDraws' LOD scale
    VkCullModeFlags m_cull = VK_CULL_MODE_FLAG_BITS_MAX_ENUM;       // the cull mode last set
    std::vector<DrawItem> m_frame_draws;
    std::vector<gpu::LightGpu> m_frame_lights;
    std::vector<uint32_t> m_light_order;  // m_frame_lights' indices, brightest first
    MotionHistory m_history;
    std::vector<uint32_t> m_instance_keys;  // this frame's dynamic instances, for m_history
    std::vector<glm::mat4> m_instance_worlds;
};

}  // namespace lantern::render
