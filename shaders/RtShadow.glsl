// The rt-shadows tier's shadow mask of one pixel, shared by the ray-query compute pass
// (RtShadowQuery.comp) and the RT pipeline's ray generation shader (RtShadow.rgen), so both
// paths trace the same rays. The includer defines `bool occluded(vec3 origin, vec3 dir,
// float tmax)` first. Needs Common.glsl, Lighting.glsl and Gbuffer.glsl.
//
// Rays: one to the sun; one to each of the first LANTERN_RT_SHADOW_LIGHTS lights of the
// pixel's cluster list (brightest first, LightClusters.cpp) whose range reaches the pixel
// — the same lights, in the same order, that the deferred lighting pass multiplies by the
// mask's y, z, w. A surface that faces away from a light gets 0 without a ray.
#include "Lens.glsl"

layout(set = 1, binding = 0) uniform sampler2D gbuffer_depth[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 2) uniform sampler2D gbuffer_normals[LANTERN_MAX_VIEWS];
layout(set = 2, binding = 1, rgba8) uniform writeonly image2D shadow_masks[LANTERN_MAX_VIEWS];

vec4 shadowMask(uint view, ivec2 p) {
    ViewGpu v = views[view];
    float depth = texelFetch(gbuffer_depth[view], p, 0).r;
    if (depth >= 1.0) return vec4(1.0);  // the sky
    vec3 world = lensPosition(v, (vec2(p) + 0.5) / v.viewport.zw, depth);
    vec3 eye = v.camera_position.xyz - world;
    float dist = length(eye);
    // The interpolated surface normal, turned toward the camera (double-sided surfaces).
    vec3 ng = octDecode(texelFetch(gbuffer_normals[view], p, 0).zw);
    if (dot(ng, eye) < 0.0) ng = -ng;
    // Off the surface by more than the depth buffer's error at this distance.
    vec3 origin = world + ng * (0.01 + 0.002 * dist);
    vec4 mask = vec4(1.0);
    vec3 sun = frame.sun_direction.xyz;
    mask.x = dot(ng, sun) <= 0.0 ? 0.0 : (occluded(origin, sun, 1.0e4) ? 0.0 : 1.0);
    if ((draw.pad & LANTERN_RT_SHADOW_SUN_ONLY) != 0u) return mask;

    uint cluster = clusterAt(v, vec2(p) + 0.5, world);
    uint first = clusters[cluster * 2u];
    uint count = clusters[cluster * 2u + 1u];
    uint reached = 0u;
    for (uint i = 0u; i < count && reached < uint(LANTERN_RT_SHADOW_LIGHTS); ++i) {
        LightGpu light = lights[clusters[first + i]];
        vec3 to_light = light.position_range.xyz - world;
        float d2 = max(dot(to_light, to_light), 1e-4);
        if (d2 >= light.position_range.w * light.position_range.w) continue;  // as pointLights
        float d = sqrt(d2);
        vec3 l = to_light / d;
        float tmax = d - float(LANTERN_RT_LIGHT_CLEARANCE);
        float lit = dot(ng, l) <= 0.0 ? 0.0 : 1.0;
        if (lit > 0.0 && tmax > 0.0) lit = occluded(origin, l, tmax) ? 0.0 : 1.0;
        mask[1 + reached] = lit;
        ++reached;
    }
    return mask;
}
