// Renderer, per frame: fill the frame's buffers, record, submit, complete.
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "render/Camera.h"
#include "render/EnvironmentGpu.h"
#include "render/FrameQueries.h"
#include "render/LightClusters.h"
#include "render/Renderer.h"
#include "render/SceneGpu.h"
#include "vk/Barriers.h"
#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

// An orthographic sun camera around the scene's bounding sphere: the same for every
// view, so one shadow map serves them all and a view's image does not depend on
// which other views share its frame.
glm::mat4 sunViewProj(glm::vec3 bmin, glm::vec3 bmax, glm::vec3 to_sun, float* radius_out) {
    const glm::vec3 center = (bmin + bmax) * 0.5f;
    const float radius = std::max(glm::length(bmax - bmin) * 0.5f, 1e-3f);
    glm::vec3 up = std::abs(to_sun.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
    const glm::mat4 view = glm::lookAt(center + to_sun * radius * 2.0f, center, up);
    const glm::mat4 proj =
        glm::ortho(-radius, radius, -radius, radius, radius * 0.5f, radius * 3.5f);
    *radius_out = radius;
    return proj * view;
}

}  // namespace

uint64_t Renderer::render(std::span<const ViewRequest> views, const FrameCallback& on_complete,
                          const FrameContent& content) {
    assert(!views.empty() && views.size() <= m_desc.max_views);
    FrameSlot& slot = m_slots[m_next_frame % m_frames_in_flight];
    if (slot.pending) complete(slot, on_complete);
    const auto start = std::chrono::steady_clock::now();
    slot.frame = m_next_frame++;
    slot.requests.assign(views.begin(), views.end());
    slot.view_draws.assign(views.size(), {});
    slot.restir = restirOn() && !referenceOn();  // the reference replaces the lighting
    slot.restir_gi = slot.restir && restirGiOn();
    slot.motion = m_toggles.motion_vectors || slot.restir;  // ReSTIR reprojects by them
    slot.rt_primary = slot.restir && m_toggles.rt_primary && rtPrimaryAvailable();
    if (slot.motion)
        m_history.beginFrame(slot.frame);
    else
        m_history.reset();  // a frame without motion vectors breaks every history
    gatherContent(slot, content);
    if (slot.restir)
        m_restir->beginFrame(slot.frame, uint32_t(slot.frame % m_frames_in_flight), m_frame_lights);
    else if (m_restir)
        m_restir->reset();  // a frame without it breaks every reservoir history
    // The GI reservoirs hold their samples' radiance: stale, too, when restir-di saw the
    // lights jump.
    const bool jumped = m_restir && m_restir->lightJumps() != m_gi_light_jumps;
    if (m_restir) m_gi_light_jumps = m_restir->lightJumps();
    if (slot.restir_gi && !jumped)
        m_restir_gi->beginFrame(slot.frame);
    else if (m_restir_gi)
        m_restir_gi->reset();
    if (slot.restir_gi && jumped) m_restir_gi->beginFrame(slot.frame);
    writeFrameData(slot, views, content);
    record(slot, views, content);

    VkCommandBufferSubmitInfo cmd_info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cmd_info.commandBuffer = slot.cmd;
    VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.commandBufferInfoCount = 1;
    submit.pCommandBufferInfos = &cmd_info;
    VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    if (content.present != nullptr) {
        // Only the copy into the swapchain image waits for it to be acquired.
        wait.semaphore = content.present->acquired;
        wait.stageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
        signal.semaphore = content.present->done;
        signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        submit.waitSemaphoreInfoCount = 1;
        submit.pWaitSemaphoreInfos = &wait;
        submit.signalSemaphoreInfoCount = 1;
        submit.pSignalSemaphoreInfos = &signal;
    }
    VK_CHECK(vkQueueSubmit2(m_device.queue(), 1, &submit, slot.fence.get()));
    slot.pending = true;
    slot.record_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return slot.frame;
}

void Renderer::prepareNextFrame(const FrameCallback& on_complete) {
    FrameSlot& slot = m_slots[m_next_frame % m_frames_in_flight];
    if (slot.pending) complete(slot, on_complete);
}

void Renderer::flush(const FrameCallback& on_complete) {
    // Oldest first, so callers see frames in order.
    for (uint64_t f = m_next_frame >= m_frames_in_flight ? m_next_frame - m_frames_in_flight : 0;
         f < m_next_frame; ++f) {
        FrameSlot& slot = m_slots[f % m_frames_in_flight];
        if (slot.pending && slot.frame == f) complete(slot, on_complete);
    }
}

double Renderer::warmUp(const FrameContent& content) {
    const auto start = std::chrono::steady_clock::now();
    flush({});
    // One small view is enough: shader variants depend on state, not on sizes or counts.
    const Camera camera = orbitCameras(m_scene.boundsMin(), m_scene.boundsMax(), 1).front();
    const ViewRequest views[] = {{camera, std::min(m_desc.max_width, 320u),
                                  std::min(m_desc.max_height, 180u), true, kNoViewId}};
    FrameContent warm = content;
    warm.present = nullptr;  // nothing is shown
    render(views, {}, warm);
    if (rtShadowsAvailable()) {
        // Every tier that may run: the policy (or --tier) switches after the warm-up, and a
        // ray pipeline compiled at first use would stall a shown frame.
        const RenderToggles before = m_toggles;
        m_toggles.rt_shadows = !before.rt_shadows;
        m_toggles.restir_di = false;
        m_toggles.restir_gi = false;
        render(views, {}, warm);
        if (restirAvailable()) {
            m_toggles.restir_di = true;  // its three pipelines and the lighting's variant
            render(views, {}, warm);
        }
        if (restirGiAvailable()) {
            m_toggles.restir_gi = true;
            render(views, {}, warm);
        }
        m_toggles = before;
    }
    flush({});
    m_next_frame = 0;
    m_history.reset();  // its frame numbers start again
    if (m_restir) m_restir->reset();
    if (m_restir_gi) m_restir_gi->reset();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

size_t Renderer::pollCompleted(const FrameCallback& on_complete) {
    size_t done = 0;
    for (uint64_t f = m_next_frame >= m_frames_in_flight ? m_next_frame - m_frames_in_flight : 0;
         f < m_next_frame; ++f) {
        FrameSlot& slot = m_slots[f % m_frames_in_flight];
        if (!slot.pending || slot.frame != f) continue;
        const VkResult status = vkGetFenceStatus(m_device.handle(), slot.fence.get());
        if (status == VK_NOT_READY) break;  // expected: the GPU is still on it; keep order
        VK_CHECK(status);
        complete(slot, on_complete);
        ++done;
    }
    return done;
}

// With no frame pending the GPU holds no reference to the resource: it goes at once.
void Renderer::retire(vk::Buffer&& buffer) {
    if (lastSubmitted().pending)
        lastSubmitted().retired.retire(std::move(buffer));
    else
        vk::Buffer gone = std::move(buffer);
}
void Renderer::retire(vk::AccelerationStructure&& as) {
    if (lastSubmitted().pending)
        lastSubmitted().retired.retire(std::move(as));
    else
        vk::AccelerationStructure gone = std::move(as);
}
void Renderer::retire(vk::Image&& image) {
    if (lastSubmitted().pending)
        lastSubmitted().retired.retire(std::move(image));
    else
        vk::Image gone = std::move(image);
}

size_t Renderer::retiredPending() const {
    size_t n = 0;
    for (const FrameSlot& slot : m_slots) n += slot.retired.pending();
    return n;
}

Renderer::FrameSlot& Renderer::lastSubmitted() {
    return m_slots[(m_next_frame + m_frames_in_flight - 1) % m_frames_in_flight];
}

void Renderer::complete(FrameSlot& slot, const FrameCallback& on_complete) {
    const VkDevice dev = m_device.handle();
    const VkFence fence = slot.fence.get();
    VK_CHECK(vkWaitForFences(dev, 1, &fence, VK_TRUE, UINT64_MAX));
    VK_CHECK(vkResetFences(dev, 1, &fence));
    slot.pending = false;
    slot.retired.release();

    CompletedFrame done;
    done.frame = slot.frame;
    const uint32_t view_count = static_cast<uint32_t>(slot.requests.size());
    std::vector<uint64_t> stamps(m_queries_per_frame, 0);
    const bool timestamps = m_device.info().timestamp_valid_bits > 0;
    if (timestamps || slot.fenced) {
        double ns = 1.0;  // fence stamps are steady-clock nanoseconds
        if (slot.fenced) {
            stamps = slot.fence_stamps;
        } else {
            const uint32_t used = kFrameQueries + kQueriesPerView * view_count;
            VK_CHECK(vkGetQueryPoolResults(dev, slot.queries.get(), 0, used,
                                           used * sizeof(uint64_t), stamps.data(), sizeof(uint64_t),
                                           VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
            ns = m_device.info().timestamp_period_ns;
        }
        auto ms = [&](uint32_t a, uint32_t b) { return double(stamps[b] - stamps[a]) * ns * 1e-6; };
        FrameTimings& t = done.timings;
        t.valid = true;
        t.fenced = slot.fenced;
        t.shadow_ms = ms(kShadowBegin, kShadowEnd);
        // Without rays the two stamps only bracket barriers: 0, not timer noise.
        t.tlas_ms = slot.rt_shadows ? ms(kTlasBegin, kTlasEnd) : 0.0;
        for (uint32_t v = 0; v < view_count; ++v) {
            t.forward_ms.push_back(ms(viewQuery(v, kViewBegin), viewQuery(v, kViewEnd)));
            t.gbuffer_ms.push_back(ms(viewQuery(v, kViewBegin), viewQuery(v, kViewGbufferDone)));
            t.rt_shadow_ms.push_back(
                slot.rt_shadows ? ms(viewQuery(v, kViewGbufferDone), viewQuery(v, kViewRtDone))
                                : 0.0);
            t.restir_ms.push_back(
                slot.restir ? ms(viewQuery(v, kViewRtDone), viewQuery(v, kViewRestirDone)) : 0.0);
            t.restir_initial_ms.push_back(
                slot.restir ? ms(viewQuery(v, kViewRtDone), viewQuery(v, kViewRestirInitialDone))
                            : 0.0);
            t.restir_spatial_ms.push_back(slot.restir ? ms(viewQuery(v, kViewRestirInitialDone),
                                                           viewQuery(v, kViewRestirDone))
                                                      : 0.0);
            t.restir_gi_ms.push_back(
                slot.restir_gi ? ms(viewQuery(v, kViewRestirDone), viewQuery(v, kViewRestirGiDone))
                               : 0.0);
            t.tonemap_ms.push_back(ms(viewQuery(v, kTonemapBegin), viewQuery(v, kTonemapEnd)));
            t.readback_ms.push_back(ms(viewQuery(v, kReadbackBegin), viewQuery(v, kReadbackEnd)));
        }
        t.clusters_ms = slot.gpu_clusters ? ms(kClustersBegin, kClustersEnd) : 0.0;
        t.gpu_total_ms = ms(slot.gpu_clusters ? kClustersBegin : kTlasBegin,
                            viewQuery(view_count - 1, kReadbackEnd));
    }
    done.timings.cpu_record_ms = slot.record_ms;
    done.timings.cpu_clusters_ms = slot.clusters_ms;
    done.timings.gpu_clusters = slot.gpu_clusters;
    if (slot.gpu_clusters) {
        const ClusterBuildStats s =
            m_cluster_build->stats(uint32_t(slot.frame % m_frames_in_flight));
        slot.light_entries = s.entries;
        slot.max_lights_per_cluster = s.max_per_cluster;
        slot.light_entries_dropped = s.dropped;
    }
    done.timings.view_draws = slot.view_draws;
    done.timings.light_entries = slot.light_entries;
    done.timings.max_lights_per_cluster = slot.max_lights_per_cluster;
    done.timings.light_entries_dropped = slot.light_entries_dropped;
    const uint32_t ring = static_cast<uint32_t>(slot.frame % m_desc.readback_ring);
    for (uint32_t v = 0; v < view_count; ++v) {
        const ViewRequest& r = slot.requests[v];
        done.view_ids.push_back(r.view_id);
        if (!r.readback) continue;
        const vk::Buffer& buffer = m_targets[v].readback[ring];
        buffer.invalidate();
        done.images.push_back(
            {v, r.width, r.height, static_cast<const uint8_t*>(buffer.mapped()), r.view_id});
    }
    collectMotion(slot, done);
    collectRestir(slot, done);
    collectHdr(slot, done);
    if (on_complete) on_complete(done);
}

// The scene and the sun do not move, so the sun's camera is fitted once.
void Renderer::fitShadow() {
    float radius = 1.0f;
    m_shadow_view_proj =
        sunViewProj(m_scene.boundsMin(), m_scene.boundsMax(), m_lighting.sun_direction, &radius);
    m_shadow_texel_world = 2.0f * radius / float(m_desc.shadow_size);
}

void Renderer::gatherContent(FrameSlot& slot, const FrameContent& content) {
    const size_t static_count = m_scene.staticInstances().size();
    const size_t dynamic_count =
        std::min<size_t>(content.instances.size(), m_desc.max_dynamic_instances);
    auto* instances = static_cast<gpu::InstanceGpu*>(slot.instances.mapped()) + static_count;
    m_frame_draws.clear();  // dynamic draws only: the static ones are the scene's own list
    for (size_t i = 0; i < dynamic_count; ++i) {
        const DynamicInstance& d = content.instances[i];
        if (d.mesh >= m_scene.meshCount()) continue;
        instances[i] = {d.world, glm::transpose(glm::inverse(d.world)), d.tint};
        const size_t first = m_frame_draws.size();
        m_scene.appendDraws(d.mesh, static_cast<uint32_t>(static_count + i), d.world,
                            m_frame_draws);
        for (size_t k = first; k < m_frame_draws.size(); ++k) {
            m_frame_draws[k].cast_shadow = d.cast_shadow;
            m_frame_draws[k].hidden_in_views = d.hidden_in_views;
        }
    }
    if (slot.motion) writeMotionData(slot, content.instances.first(dynamic_count));
    auto* hud = static_cast<uint32_t*>(slot.hud.mapped());
    for (uint32_t v = 0; v < m_desc.max_views; ++v) {
        const std::string_view line =
            v < content.hud.size() ? std::string_view(content.hud[v]) : "";
        const size_t n = std::min<size_t>(line.size(), LANTERN_HUD_CHARS - 1);
        for (size_t c = 0; c < LANTERN_HUD_CHARS; ++c) {
            hud[v * LANTERN_HUD_CHARS + c] = c < n ? static_cast<unsigned char>(line[c]) : 0u;
        }
        slot.hud_scale[v] = n > 0 ? 1u : 0u;  // the view's height refines it at record time
    }
    m_frame_lights.clear();
    if (m_toggles.point_lights) {
        m_frame_lights.assign(m_lighting.lights.begin(), m_lighting.lights.end());
        const size_t light_count =
            std::min<size_t>(content.lights.size(), m_desc.max_dynamic_lights);
        m_frame_lights.insert(m_frame_lights.end(), content.lights.begin(),
                              content.lights.begin() + static_cast<std::ptrdiff_t>(light_count));
    }
    // The buffer keeps the caller's order (static lights, then the frame's in FrameContent
    // order), so a light's index is its id from frame to frame (ReSTIR's reservoirs hold
    // indices); the cluster lists go brightest first, so a crowded cluster keeps the lights
    // that matter most and rt-shadows' first lights are the brightest.
    m_light_order.resize(m_frame_lights.size());
    for (uint32_t i = 0; i < m_light_order.size(); ++i) m_light_order[i] = i;
    std::stable_sort(m_light_order.begin(), m_light_order.end(), [&](uint32_t a, uint32_t b) {
        return m_frame_lights[a].color_intensity.w > m_frame_lights[b].color_intensity.w;
    });
}

void Renderer::writeFrameData(FrameSlot& slot, std::span<const ViewRequest> views,
                              const FrameContent& content) {
    gpu::FrameGpu frame{};
    frame.shadow_view_proj = m_shadow_view_proj;
    frame.sun_direction = glm::vec4(m_lighting.sun_direction, m_shadow_texel_world);
    frame.sun_radiance = glm::vec4(m_lighting.sun_radiance, m_desc.exposure);
    for (int i = 0; i < 9; ++i) frame.irradiance_sh[i] = m_environment.irradianceSh()[size_t(i)];
    frame.env_params = glm::vec4(float(m_environment.radianceMips()), m_lighting.ambient_scale,
                                 0.0005f, content.time_seconds);
    frame.counts = glm::uvec4(uint32_t(m_frame_lights.size()), uint32_t(views.size()),
                              m_desc.mutation_flags, uint32_t(m_scene.staticInstances().size()));
    std::memcpy(slot.frame_ubo.mapped(), &frame, sizeof(frame));
    if (!m_frame_lights.empty()) {
        std::memcpy(slot.lights.mapped(), m_frame_lights.data(),
                    m_frame_lights.size() * sizeof(gpu::LightGpu));
    }
    auto* view_data = static_cast<gpu::ViewGpu*>(slot.views.mapped());
    auto* cluster_data = static_cast<uint32_t*>(slot.clusters.mapped());
    m_cluster_out.headers = cluster_data;
    m_cluster_out.indices = cluster_data;
    m_cluster_out.capacity = m_cluster_words;
    m_cluster_out.used = m_cluster_headers;
    m_cluster_out.dropped = 0;
    uint32_t first_cluster = 0;
    slot.light_entries = 0;
    slot.max_lights_per_cluster = 0;
    slot.clusters_ms = 0.0;
    slot.gpu_clusters = gpuClustersFor();
    m_cluster_grids.clear();
    for (uint32_t v = 0; v < views.size(); ++v) {
        const ViewRequest& r = views[v];
        assert(r.width <= m_desc.max_width && r.height <= m_desc.max_height);
        gpu::ViewGpu g{};
        g.view = viewMatrix(r.camera);
        g.proj = projectionMatrix(r.camera, float(r.width) / float(r.height));
        g.view_proj = g.proj * g.view;
        m_view_proj[v] = g.view_proj;
        // A pinhole's perspective only (other lenses keep full detail).
        const bool pinhole = r.camera.lens.kind == LensKind::Pinhole && g.proj[2][3] == -1.0f;
        m_view_pixels_per_unit[v] =
            pinhole ? std::abs(g.proj[1][1]) * 0.5f * float(r.height) : 0.0f;
        g.inv_view_proj = glm::inverse(g.view_proj);
        g.camera_position = glm::vec4(r.camera.eye, 0.0f);
        g.viewport = glm::vec4(0.0f, 0.0f, float(r.width), float(r.height));
        const ClusterGrid grid = clusterGrid(r.width, r.height);
        g.tiles = glm::uvec4(grid.tiles_x, grid.tiles_y, 0u, first_cluster);
        g.lens = lensOf(slot, r);
        g.prev_view_proj = g.view_proj;
        g.prev_view = g.view;
        g.prev_lens = g.lens;
        if (slot.motion) viewMotion(r, g);
        view_data[v] = g;
        m_cluster_grids.push_back(grid);
        first_cluster += grid.clusters();
        if (slot.gpu_clusters) continue;  // recordClusters builds them
        const auto cull_start = std::chrono::steady_clock::now();
        const ClusterStats stats = cullLightsClustered(
            m_frame_lights, g.view, g.proj, grid, first_cluster - grid.clusters(),
            m_desc.reference_lights, m_desc.cluster_light_cap, m_cluster_out, m_light_order);
        slot.clusters_ms +=
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cull_start)
                .count();
        slot.light_entries += stats.entries;
        slot.max_lights_per_cluster = std::max(slot.max_lights_per_cluster, stats.max_per_cluster);
    }
    slot.light_entries_dropped = m_cluster_out.dropped;
}

}  // namespace lantern::render
