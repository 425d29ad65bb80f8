// EnvironmentGpu: the procedural sky's image-based lighting on the GPU: pre-filtered
// radiance (equirect, one mip per GGX roughness step), the split-sum BRDF LUT, and
// SH9 irradiance coefficients that go into every frame's FrameGpu.
// Contract: built once on the render thread (CPU precompute + upload, waits);
// read-only after.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "render/Ibl.h"
#include "vk/Resources.h"

namespace lantern::vk {
class Device;
class ImmediateCommands;
}  // namespace lantern::vk

namespace lantern::render {

class EnvironmentGpu {
public:
    EnvironmentGpu(const vk::Device& device, vk::ImmediateCommands& commands, const SkyParams& sky);

    VkImageView radianceView() const { return m_radiance.view(); }
    VkImageView brdfLutView() const { return m_brdf_lut.view(); }
    uint32_t radianceMips() const { return m_radiance_mips; }
    const std::array<glm::vec4, 9>& irradianceSh() const { return m_sh; }

private:
    vk::Image m_radiance;
    vk::Image m_brdf_lut;
    uint32_t m_radiance_mips = 0;
    std::array<glm::vec4, 9> m_sh{};
};

}  // namespace lantern::render
