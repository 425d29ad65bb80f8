// The deferred lighting of one pixel, shared by DeferredLighting.comp (GPUs) and
// DeferredLighting.frag (CPU devices): the G-buffer's bindings (set 1) and shade().
#include "Common.glsl"
#include "Pbr.glsl"
#include "Lighting.glsl"
#include "Gbuffer.glsl"
#include "Lens.glsl"

layout(set = 1, binding = 0) uniform sampler2D gbuffer_depth[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 1) uniform sampler2D gbuffer_albedo[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 2) uniform sampler2D gbuffer_normals[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 3) uniform sampler2D gbuffer_material[LANTERN_MAX_VIEWS];
// rt-shadows (draw.pad & LANTERN_LIGHTING_RT_SHADOWS): the view's shadow mask, written by
// RtShadowQuery.comp or RtShadow.rgen; x: the sun, yzw: the cluster's first lights.
layout(set = 1, binding = 4) uniform sampler2D shadow_masks[LANTERN_MAX_VIEWS];
// restir-di (draw.pad & LANTERN_LIGHTING_RESTIR): the view's ReSTIR image, the point lights'
// light from each pixel's reservoir sample, its shadow ray traced (runtime/render/RestirPass.h).
layout(set = 1, binding = 5) uniform sampler2D restir_images[LANTERN_MAX_VIEWS];
// restir-gi (draw.pad & LANTERN_LIGHTING_RESTIR_GI): the view's GI image, one bounce of diffuse
// indirect light per unit albedo (runtime/render/RestirGiPass.h). It replaces the SH
// irradiance in the ambient's diffuse term (its rays that miss bring the sky, and they are
// occluded where the SH is not, so no occlusion texture either); the specular ambient stays.
layout(set = 1, binding = 6) uniform sampler2D restir_gi_images[LANTERN_MAX_VIEWS];

// shade(): every pixel the G-buffer holds gets the sky's ambient, the sun and its clustered point
// lights, added onto its emissive; pixels nothing covered get the sky.
vec3 shade(ViewGpu v, ivec2 p) {
    float depth = texelFetch(gbuffer_depth[draw.view], p, 0).r;
    vec2 uv = (vec2(p) + 0.5) / v.viewport.zw;
    if (depth >= 1.0) return textureLod(env_radiance, equirectUv(lensRay(v, uv)), 0.0).rgb;
    vec3 world = lensPosition(v, uv, depth);
    vec4 normals = texelFetch(gbuffer_normals[draw.view], p, 0);
    vec4 material = texelFetch(gbuffer_material[draw.view], p, 0);
    Surface s;
    s.albedo = texelFetch(gbuffer_albedo[draw.view], p, 0).rgb;
    s.metallic = material.x;
    s.roughness = material.y;
    s.f0 = mix(vec3(0.04), s.albedo, s.metallic);
    s.n = octDecode(normals.xy);
    s.v = normalize(v.camera_position.xyz - world);
    vec3 color;
    if ((draw.pad & LANTERN_LIGHTING_RESTIR_GI) != 0u) {
        vec3 f = ambientFresnel(s);
        vec3 gi = texelFetch(restir_gi_images[draw.view], p, 0).rgb;
        color = (1.0 - f) * (1.0 - s.metallic) * s.albedo * gi +
                ambientSpecular(s, f) * material.z * frame.env_params.y;
    } else {
        color = shadeAmbient(s, material.z);
    }
    vec4 mask = vec4(1.0);
    float sun = 1.0;
    if ((draw.pad & LANTERN_LIGHTING_RT_SHADOWS) != 0u) {
        mask = texelFetch(shadow_masks[draw.view], p, 0);
        sun = mask.x;
    } else {
        sun = sunShadow(world, octDecode(normals.zw));
    }
    color += shadeLight(s, frame.sun_direction.xyz, frame.sun_radiance.rgb) * sun;
    if ((draw.pad & LANTERN_LIGHTING_RESTIR) != 0u)
        color += texelFetch(restir_images[draw.view], p, 0).rgb;
    else
        color += pointLights(s, world, mask.yzw, vec2(p) + 0.5);
    return color;
}

