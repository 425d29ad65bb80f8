// Bindings of the scene descriptor set, shared by every scene shader.
#extension GL_EXT_nonuniform_qualifier : require
#include "shared/Gpu.h"

layout(set = 0, binding = 0, std140) uniform FrameBlock { FrameGpu frame; };
layout(set = 0, binding = 1, std430) readonly buffer ViewBlock { ViewGpu views[]; };
layout(set = 0, binding = 2, std430) readonly buffer InstanceBlock { InstanceGpu instances[]; };
layout(set = 0, binding = 3, std430) readonly buffer MaterialBlock { MaterialGpu materials[]; };
layout(set = 0, binding = 4, std430) readonly buffer LightBlock { LightGpu lights[]; };
// Light clusters: (offset, count) per cluster, the offsets index this same buffer's
// light index lists (runtime/render/LightClusters.h).
layout(set = 0, binding = 5, std430) readonly buffer ClusterBlock { uint clusters[]; };
layout(set = 0, binding = 6) uniform sampler2DShadow shadow_map;
layout(set = 0, binding = 7) uniform sampler2D env_radiance;
layout(set = 0, binding = 8) uniform sampler2D brdf_lut;
layout(set = 0, binding = 9) uniform sampler2D textures[];
// Per instance, its world matrix in the previous frame (shared/Gpu.h, above InstanceGpu).
layout(set = 0, binding = 10, std430) readonly buffer PrevWorldBlock { mat4 prev_worlds[]; };

// A pass with push constants of its own (restir-di's RestirPush) defines LANTERN_OWN_PUSH.
#ifndef LANTERN_OWN_PUSH
layout(push_constant) uniform DrawBlock { DrawPush draw; };
#endif

const float kPi = 3.14159265358979;

// Equirect convention of runtime/render/Ibl.h: u = atan(x, -z) / 2pi + 0.5,
// v = acos(y) / pi, v = 0 looks straight up.
vec2 equirectUv(vec3 dir) {
    return vec2(atan(dir.x, -dir.z) / (2.0 * kPi) + 0.5, acos(clamp(dir.y, -1.0, 1.0)) / kPi);
}

// LANTERN_TEXTURE_GRADIENTS (the ray-traced G-buffer, RtGbuffer.frag): the caller sets each UV
// set's screen-space derivatives (ray differentials on the hit's triangle) and the material's
// textures are sampled with them, as a raster's helper lanes would give them.
#ifdef LANTERN_TEXTURE_GRADIENTS
vec2 g_uv_dx[2], g_uv_dy[2];
#endif
vec4 sampleMaterialTexture(int slot, int index, vec2 uv0, vec2 uv1, int uv_bits) {
    int set = (uv_bits >> slot) & 1;
    vec2 uv = set != 0 ? uv1 : uv0;
#ifdef LANTERN_TEXTURE_GRADIENTS
    return textureGrad(textures[nonuniformEXT(index)], uv, g_uv_dx[set], g_uv_dy[set]);
#else
    return texture(textures[nonuniformEXT(index)], uv);
#endif
}
