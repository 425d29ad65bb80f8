#include "render/EnvironmentGpu.h"

#include <vector>

#include <glm/gtc/packing.hpp>

#include "render/Upload.h"

namespace lantern::render {

EnvironmentGpu::EnvironmentGpu(const vk::Device& device, vk::ImmediateCommands& commands,
                               const SkyParams& sky) {
    const EnvironmentMaps maps = buildEnvironment(sky);
    m_sh = maps.irradiance_sh;
    m_radiance_mips = maps.mip_count;
    // Half floats: RGBA16F is filterable on every device, RGBA32F is not.
    std::vector<std::vector<uint16_t>> halves(maps.mip_count);
    std::vector<const void*> mips;
    for (uint32_t i = 0; i < maps.mip_count; ++i) {
        for (const glm::vec4& texel : maps.radiance_mips[i]) {
            halves[i].push_back(glm::packHalf1x16(texel.r));
            halves[i].push_back(glm::packHalf1x16(texel.g));
            halves[i].push_back(glm::packHalf1x16(texel.b));
            halves[i].push_back(glm::packHalf1x16(1.0f));
        }
        mips.push_back(halves[i].data());
    }
    m_radiance = uploadMips(device, commands, VK_FORMAT_R16G16B16A16_SFLOAT, maps.base_width,
                            maps.base_height, mips.data(), maps.mip_count, 8);
    std::vector<uint16_t> lut;
    for (const glm::vec2& v : maps.brdf_lut) {
        lut.push_back(glm::packHalf1x16(v.x));
        lut.push_back(glm::packHalf1x16(v.y));
    }
    const void* lut_mip = lut.data();
    m_brdf_lut = uploadMips(device, commands, VK_FORMAT_R16G16_SFLOAT, maps.brdf_lut_size,
                            maps.brdf_lut_size, &lut_mip, 1, 4);
}

}  // namespace lantern::render
