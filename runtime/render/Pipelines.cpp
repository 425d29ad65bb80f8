#include "render/Pipelines.h"

#include <vector>

#include "scene/SceneData.h"
#include "vk/Commands.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

VkPipelineVertexInputStateCreateInfo sceneVertexInput(
    VkVertexInputBindingDescription& binding, std::vector<VkVertexInputAttributeDescription>& attrs,
    bool position_uv_only) {
    binding = {0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    attrs = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
        {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, tangent)},
        {3, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv0)},
        {4, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv1)},
        {5, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, color)},
    };
    if (position_uv_only) attrs = {attrs[0], attrs[3], attrs[4]};
    VkPipelineVertexInputStateCreateInfo info{
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    info.vertexBindingDescriptionCount = 1;
    info.pVertexBindingDescriptions = &binding;
    info.vertexAttributeDescriptionCount = static_cast<uint32_t>(attrs.size());
    info.pVertexAttributeDescriptions = attrs.data();
    return info;
}

uint32_t colorCount(const GraphicsPipelineDesc& desc) {
    uint32_t n = 0;
    while (n < kMaxColorTargets && desc.color_formats[n] != VK_FORMAT_UNDEFINED) ++n;
    return n;
}

struct FixedState {
    VkPipelineInputAssemblyStateCreateInfo assembly{
        VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    VkPipelineViewportStateCreateInfo viewport{
        VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    VkPipelineRasterizationStateCreateInfo raster{
        VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    VkPipelineMultisampleStateCreateInfo multisample{
        VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    VkPipelineDepthStencilStateCreateInfo depth{
        VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    std::array<VkPipelineColorBlendAttachmentState, kMaxColorTargets> blend{};
    VkPipelineColorBlendStateCreateInfo blend_state{
        VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    std::vector<VkDynamicState> dynamic;
    VkPipelineDynamicStateCreateInfo dynamic_state{
        VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
};

// Viewport, scissor and cull mode are dynamic so one pipeline serves every view size
// and both single- and double-sided materials.
void fillFixedState(const GraphicsPipelineDesc& desc, FixedState& f) {
    f.assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    f.viewport.viewportCount = 1;
    f.viewport.scissorCount = 1;
    f.raster.polygonMode = VK_POLYGON_MODE_FILL;
    f.raster.cullMode = VK_CULL_MODE_NONE;
    f.raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    f.raster.lineWidth = 1.0f;
    f.raster.depthBiasEnable = desc.depth_bias ? VK_TRUE : VK_FALSE;
    f.multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    f.depth.depthTestEnable = desc.depth_test ? VK_TRUE : VK_FALSE;
    f.depth.depthWriteEnable = desc.depth_write ? VK_TRUE : VK_FALSE;
    f.depth.depthCompareOp = desc.depth_compare;
    for (auto& b : f.blend) {
        b.colorWriteMask = desc.color_writes
                               ? VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                                     VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT
                               : 0;
    }
    VkPipelineColorBlendAttachmentState& b = f.blend[0];
    if (desc.blend == BlendMode::Alpha) {
        b.blendEnable = VK_TRUE;
        b.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
        b.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        b.colorBlendOp = VK_BLEND_OP_ADD;
        b.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        b.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        b.alphaBlendOp = VK_BLEND_OP_ADD;
    } else if (desc.blend == BlendMode::Additive) {
        b.blendEnable = VK_TRUE;
        b.srcColorBlendFactor = b.dstColorBlendFactor = VK_BLEND_FACTOR_ONE;
        b.srcAlphaBlendFactor = b.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        b.colorBlendOp = b.alphaBlendOp = VK_BLEND_OP_ADD;
    }
    f.blend_state.attachmentCount = colorCount(desc);
    f.blend_state.pAttachments = f.blend.data();
    f.dynamic = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_CULL_MODE};
    if (desc.depth_bias) f.dynamic.push_back(VK_DYNAMIC_STATE_DEPTH_BIAS);
    f.dynamic_state.dynamicStateCount = static_cast<uint32_t>(f.dynamic.size());
    f.dynamic_state.pDynamicStates = f.dynamic.data();
}

}  // namespace

vk::Owned<VkPipeline> createGraphicsPipeline(VkDevice device, const GraphicsPipelineDesc& desc) {
    vk::Owned<VkShaderModule> vs(
        device, vk::createShaderModule(device, desc.vertex.code, desc.vertex.size_bytes));
    const bool has_fragment = desc.fragment.code != nullptr;
    vk::Owned<VkShaderModule> fs;
    if (has_fragment) {
        fs = vk::Owned<VkShaderModule>(
            device, vk::createShaderModule(device, desc.fragment.code, desc.fragment.size_bytes));
    }
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0,
         VK_SHADER_STAGE_VERTEX_BIT, vs.get(), "main", nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0,
         VK_SHADER_STAGE_FRAGMENT_BIT, fs.get(), "main", nullptr},
    };
    VkVertexInputBindingDescription binding{};
    std::vector<VkVertexInputAttributeDescription> attrs;
    VkPipelineVertexInputStateCreateInfo vertex_input{
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    if (desc.scene_vertices) vertex_input = sceneVertexInput(binding, attrs, desc.position_uv_only);
    FixedState f;
    fillFixedState(desc, f);
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = colorCount(desc);
    rendering.pColorAttachmentFormats = desc.color_formats.data();
    rendering.depthAttachmentFormat = desc.depth_format;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
    info.stageCount = has_fragment ? 2 : 1;
    info.pStages = stages;
    info.pVertexInputState = &vertex_input;
    info.pInputAssemblyState = &f.assembly;
    info.pViewportState = &f.viewport;
    info.pRasterizationState = &f.raster;
    info.pMultisampleState = &f.multisample;
    info.pDepthStencilState = &f.depth;
    info.pColorBlendState = &f.blend_state;
    info.pDynamicState = &f.dynamic_state;
    info.layout = desc.layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(vkCreateGraphicsPipelines(device, desc.cache, 1, &info, nullptr, &pipeline));
    return vk::Owned<VkPipeline>(device, pipeline);
}

vk::Owned<VkPipeline> createComputePipeline(VkDevice device, VkPipelineLayout layout,
                                            VkPipelineCache cache, ShaderCode shader) {
    vk::Owned<VkShaderModule> module(
        device, vk::createShaderModule(device, shader.code, shader.size_bytes));
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module.get();
    info.stage.pName = "main";
    info.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(vkCreateComputePipelines(device, cache, 1, &info, nullptr, &pipeline));
    return {device, pipeline};
}

}  // namespace lantern::render
