// Renderer, restir-di (RenderToggles::restir_di) and restir-gi (RenderToggles::restir_gi): the
// RestirPass made beside the shadow rays on a device with a ray path (ray query or RT
// pipeline, as rt-shadows) and the RestirGiPass beside it (the same ray path), their passes
// recorded per view between the rt-shadows mask and the lighting pass, and tests' copies of the
// ReSTIR and GI images collected.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "render/EmissiveTriangles.h"
#include "render/FrameQueries.h"
#include "render/Renderer.h"
#include "render/SceneGpu.h"
#include "shared/Gpu.h"

namespace lantern::render {

// Host-visible (written once, read by every frame's passes); one zero entry where the scene
// has no emissive triangle, so the bindings stay valid.
void Renderer::createEmissive() {
    const auto& triangles = m_lighting.emissive_triangles;
    const size_t n = std::max<size_t>(triangles.size(), 1);
    m_emissive = vk::Buffer(m_device, {n * sizeof(gpu::EmissiveTriangleGpu),
                                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
    std::memset(m_emissive.mapped(), 0, n * sizeof(gpu::EmissiveTriangleGpu));
    if (!triangles.empty())
        std::memcpy(m_emissive.mapped(), triangles.data(),
                    triangles.size() * sizeof(gpu::EmissiveTriangleGpu));
}

namespace {

// Each reservoir region is one storage buffer of max_width x max_height reservoirs (restir-di's
// history regions twice that: the history, then each pixel's fallback), which one descriptor
// must see whole: past the device's maxStorageBufferRange (lavapipe: 128 MiB, so
// restir-gi's 64-byte reservoirs stop at 1920x1080) the tier is not made, and says why.
std::string regionTooLarge(uint32_t width, uint32_t height, uint64_t bytes_per_pixel,
                           uint64_t limit) {
    const uint64_t bytes = uint64_t(width) * height * bytes_per_pixel;
    if (limit == 0 || bytes <= limit) return {};
    char text[320];
    std::snprintf(text, sizeof text,
                  "views up to %ux%u need %.1f MiB of reservoirs a region, more than this "
                  "device's maxStorageBufferRange (%.1f MiB): at most %llu pixels a view",
                  width, height, double(bytes) / (1 << 20), double(limit) / (1 << 20),
                  static_cast<unsigned long long>(limit / bytes_per_pixel));
    return text;
}

}  // namespace

// By the device's ray path: compute + ray query, or ray generation shaders (RestirPass.h).
void Renderer::createRestir() {
    if (m_device.rayPath() == vk::RayPath::None || !m_rt_scene) return;
    const uint64_t limit = m_device.info().max_storage_buffer_range;
    m_restir_blocker =
        regionTooLarge(m_desc.max_width, m_desc.max_height, 2 * sizeof(gpu::ReservoirGpu), limit);
    if (!m_restir_blocker.empty()) {
        m_restir_gi_blocker = "restir-gi needs restir-di: " + m_restir_blocker;
        return;
    }
    RestirPassDesc desc;
    desc.scene_layout = m_scene_layout.get();
    desc.gbuffer_layout = m_gbuffer_layout.get();
    desc.cache = m_desc.pipeline_cache;
    for (uint32_t s = 0; s < kFramesInFlight; ++s) desc.tlas.push_back(m_rt_scene->tlas(s));
    for (const ViewTargets& t : m_targets) {
        desc.images.push_back(t.restir.view());
        desc.image_handles.push_back(t.restir.handle());
        desc.motion.push_back(t.motion.view());
    }
    desc.sampler = m_nearest_clamp.handle();
    desc.geometries = m_rt_scene->geometryTable();
    desc.indices = m_scene.indices().handle();
    desc.vertices = m_scene.vertices().handle();
    desc.max_width = m_desc.max_width;
    desc.max_height = m_desc.max_height;
    desc.light_capacity = uint32_t(m_lighting.lights.size() + m_desc.max_dynamic_lights);
    desc.triangles = m_emissive.handle();
    for (const gpu::EmissiveTriangleGpu& t : m_lighting.emissive_triangles)
        desc.triangle_weights.push_back(emissivePower(t));
    desc.image_readers = passStage();
    desc.debug_readback = m_desc.debug_restir_readback;
    m_restir = std::make_unique<RestirPass>(m_device, desc);

    m_restir_gi_blocker =
        regionTooLarge(desc.max_width, desc.max_height, sizeof(gpu::GiReservoirGpu), limit);
    if (!m_restir_gi_blocker.empty()) return;
    RestirGiPassDesc gi;
    gi.scene_layout = desc.scene_layout;
    gi.gbuffer_layout = desc.gbuffer_layout;
    gi.cache = desc.cache;
    gi.tlas = desc.tlas;
    for (uint32_t s = 0; s < kFramesInFlight; ++s) gi.alias.push_back(m_restir->aliasTable(s));
    for (const ViewTargets& t : m_targets) {
        gi.images.push_back(t.restir_gi.view());
        gi.image_handles.push_back(t.restir_gi.handle());
    }
    gi.motion = desc.motion;
    gi.sampler = desc.sampler;
    gi.geometries = desc.geometries;
    gi.indices = desc.indices;
    gi.vertices = desc.vertices;
    gi.triangles = desc.triangles;
    gi.triangle_count = uint32_t(desc.triangle_weights.size());
    gi.max_width = desc.max_width;
    gi.max_height = desc.max_height;
    gi.image_readers = desc.image_readers;
    gi.debug_readback = desc.debug_readback;
    m_restir_gi = std::make_unique<RestirGiPass>(m_device, gi);
}

void Renderer::recordRestirGi(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v,
                              const ViewRequest& r) {
    RestirGiSettings settings;
    settings.temporal = m_toggles.restir_gi_temporal;
    settings.spatial_passes = m_toggles.restir_gi_spatial_passes;
    settings.brute_force = m_toggles.restir_gi_brute_force;
    settings.sky = m_toggles.restir_gi_sky;
    m_restir_gi->record(cmd, uint32_t(slot.frame % m_frames_in_flight), slot.set, m_gbuffer_set, v,
                        r.view_id, r.width, r.height, settings, r.read_restir_gi);
}

void Renderer::recordRestir(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v,
                            const ViewRequest& r) {
    RestirSettings settings;
    settings.temporal = m_toggles.restir_temporal;
    settings.spatial_passes = m_toggles.restir_spatial_passes;
    settings.brute_force = m_toggles.restir_brute_force;
    settings.brute_flags = m_toggles.restir_brute_flags;
    settings.unbiased = m_toggles.restir_unbiased;
    settings.count_rays = m_toggles.restir_count_rays;
    settings.final_visibility = m_toggles.restir_final_visibility;
    settings.neighbour_m_ref = m_toggles.restir_neighbour_m_ref;
    m_restir->record(cmd, uint32_t(slot.frame % m_frames_in_flight), slot.set, m_gbuffer_set, v,
                     r.view_id, r.width, r.height, settings, r.read_restir, [&] {
                         mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                              viewQuery(v, kViewRestirInitialDone));
                     });
}

void Renderer::collectRestir(const FrameSlot& slot, CompletedFrame& done) const {
    if (!slot.restir || !m_desc.debug_restir_readback) return;
    const uint32_t s = uint32_t(slot.frame % m_frames_in_flight);
    for (uint32_t v = 0; v < slot.requests.size(); ++v) {
        const ViewRequest& r = slot.requests[v];
        if (r.read_restir) {
            MotionImage image{v, r.view_id, r.width, r.height, {}};
            image.texels = m_restir->readback(s, v, r.width, r.height);
            done.restir.push_back(std::move(image));
        }
        if (r.read_restir_gi && slot.restir_gi) {
            MotionImage image{v, r.view_id, r.width, r.height, {}};
            image.texels = m_restir_gi->readback(s, v, r.width, r.height);
            done.restir_gi.push_back(std::move(image));
        }
    }
}

}  // namespace lantern::render
