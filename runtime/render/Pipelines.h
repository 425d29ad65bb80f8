// Graphics pipeline creation from a GraphicsPipelineDesc with sensible defaults, for
// dynamic rendering (no render passes), and compute pipelines of one shader. Contract: render
// thread, at start-up; the shader modules live only as long as the call.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "vk/Owned.h"

namespace lantern::render {

struct ShaderCode {
    const uint32_t* code = nullptr;
    size_t size_bytes = 0;
};

inline constexpr uint32_t kMaxColorTargets = 5;

enum class BlendMode { None, Alpha, Additive };

struct GraphicsPipelineDesc {
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipelineCache cache = VK_NULL_HANDLE;  // vk::PipelineCache: kept on disk between runs
    ShaderCode vertex;
    ShaderCode fragment;  // empty: no fragment stage (depth-only passes keep early depth tests)
    bool scene_vertices = true;     // the Vertex layout of SceneData; false: no vertex input
    bool position_uv_only = false;  // only position and UVs (depth passes read no more)
    // Colour targets in order, the first UNDEFINED ends the list; none: depth-only.
    std::array<VkFormat, kMaxColorTargets> color_formats{};
    VkFormat depth_format = VK_FORMAT_UNDEFINED;
    bool depth_test = true;
    bool depth_write = true;
    VkCompareOp depth_compare = VK_COMPARE_OP_LESS_OR_EQUAL;
    BlendMode blend = BlendMode::None;  // of target 0; the others are written as they are
    bool color_writes = true;           // false: the targets are declared (to match the pass) only
    bool depth_bias = false;            // dynamic depth bias (shadow maps)
};

vk::Owned<VkPipeline> createGraphicsPipeline(VkDevice device, const GraphicsPipelineDesc& desc);
// A compute pipeline of one shader (entry point "main").
vk::Owned<VkPipeline> createComputePipeline(VkDevice device, VkPipelineLayout layout,
                                            VkPipelineCache cache, ShaderCode shader);

}  // namespace lantern::render

#define LANTERN_SHADER(ident)       \
    ::lantern::render::ShaderCode { \
        ident, sizeof(ident)        \
    }
