#version 460
#extension GL_GOOGLE_include_directive : require
#include "RtPath.glsl"  // ray query, or a ray generation shader (LANTERN_RT_PIPELINE)
// The reference of the direct light (runtime/render/ReferencePass.h), one invocation per
// pixel of one view's G-buffer: no tiles, no clusters, no cap, no reuse. Every light of the
// frame (static and dynamic, frame.counts.x of them) with DeferredLighting.glsl's BRDF and
// Lighting.glsl's attenuation, each behind its own shadow ray, the sun behind one, the
// sky's ambient (SH irradiance + pre-filtered radiance, unshadowed) as the deferred pass
// has it, added onto the emissive the G-buffer pass left in hdr. The rays start where
// RtShadow.glsl's do (off the surface along the turned geometric normal) and stop
// LANTERN_RT_LIGHT_CLEARANCE short of a point light, so a pixel both passes trace sees the
// same occluders. Delta lights (points, spots, the sun) are exact with one sample; the
// emissive triangles get ref.spp points per pixel (`--spp N`), each a triangle drawn by power
// and a point uniform on it (EmissiveLights.glsl, as restir-di samples them), each behind its
// own ray that stops just short of the emitter: unbiased, N rays whatever the triangle count.
#define LANTERN_RT_SHADER  // Lighting.glsl without the cluster loop
#define LANTERN_OWN_PUSH   // ReferencePush
#include "Common.glsl"
#include "Pbr.glsl"
#include "Lighting.glsl"
#include "Gbuffer.glsl"
#include "Lens.glsl"
#include "RtAlpha.glsl"
#include "EmissiveLights.glsl"

layout(push_constant) uniform ReferenceBlock { ReferencePush ref; };

#ifndef LANTERN_RT_PIPELINE
layout(local_size_x = LANTERN_RT_GROUP, local_size_y = LANTERN_RT_GROUP) in;
#endif
layout(set = 1, binding = 0) uniform sampler2D gbuffer_depth[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 1) uniform sampler2D gbuffer_albedo[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 2) uniform sampler2D gbuffer_normals[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 3) uniform sampler2D gbuffer_material[LANTERN_MAX_VIEWS];
layout(set = 2, binding = 0) uniform accelerationStructureEXT tlas;
layout(set = 2, binding = 5, std430) readonly buffer EmissiveBlock {
    EmissiveTriangleGpu emissive_triangles[];
};
// The view's HDR target: its emissive in, emissive + light out.
layout(set = 3, binding = 0, rgba16f) uniform image2D hdr;

uint g_rng;
uint pcg(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
float random01() {
    g_rng = pcg(g_rng);
    return float(g_rng >> 8u) * (1.0 / 16777216.0);
}

#include "RtVisibility.glsl"

// 1 where the surface faces `dir` (geometric normal `ng`, RtShadow.glsl's test) and nothing
// blocks it up to tmax (no ray where tmax <= 0: the light is closer than its clearance), else
// 0; always 1 with the test hook LANTERN_REFERENCE_NO_VISIBILITY.
float visible(vec3 origin, vec3 ng, vec3 dir, float tmax) {
    if ((ref.flags & LANTERN_REFERENCE_NO_VISIBILITY) != 0u) return 1.0;
    if (dot(ng, dir) <= 0.0) return 0.0;
    if (tmax <= 0.0) return 1.0;
    return occluded(origin, dir, tmax) ? 0.0 : 1.0;
}

vec3 referenceShade(ViewGpu v, ivec2 p) {
    float depth = texelFetch(gbuffer_depth[ref.view], p, 0).r;
    vec2 uv = (vec2(p) + 0.5) / v.viewport.zw;
    if (depth >= 1.0) return textureLod(env_radiance, equirectUv(lensRay(v, uv)), 0.0).rgb;
    vec3 world = lensPosition(v, uv, depth);
    vec4 normals = texelFetch(gbuffer_normals[ref.view], p, 0);
    vec4 material = texelFetch(gbuffer_material[ref.view], p, 0);
    Surface s;
    s.albedo = texelFetch(gbuffer_albedo[ref.view], p, 0).rgb;
    s.metallic = material.x;
    s.roughness = material.y;
    s.f0 = mix(vec3(0.04), s.albedo, s.metallic);
    s.n = octDecode(normals.xy);
    s.v = normalize(v.camera_position.xyz - world);
    vec3 color = shadeAmbient(s, material.z);

    // Ray origin and the facing test as RtShadow.glsl has them.
    vec3 eye = v.camera_position.xyz - world;
    vec3 ng = octDecode(normals.zw);
    if (dot(ng, eye) < 0.0) ng = -ng;
    vec3 origin = world + ng * (0.01 + 0.002 * length(eye));

    vec3 sun = frame.sun_direction.xyz;
    vec3 sun_light = shadeLight(s, sun, frame.sun_radiance.rgb);
    if (any(greaterThan(sun_light, vec3(0.0)))) color += sun_light * visible(origin, ng, sun, 1.0e4);

    for (uint i = 0u; i < frame.counts.x; ++i) {
        LightGpu light = lights[i];
        vec3 to_light = light.position_range.xyz - world;
        float d2 = max(dot(to_light, to_light), 1e-4);
        // Lighting.glsl's pointLights: inverse square in a smooth window to zero at the range.
        float ratio = d2 / (light.position_range.w * light.position_range.w);
        if (ratio >= 1.0) continue;
        float d = sqrt(d2);
        vec3 l = to_light / d;
        float window = clamp(1.0 - ratio * ratio, 0.0, 1.0);
        float atten = window * window / d2;
        if (int(light.direction_type.w) == LANTERN_LIGHT_SPOT) {
            float cd = dot(light.direction_type.xyz, -l);
            float t = clamp((cd - light.cone.x) * light.cone.y, 0.0, 1.0);
            atten *= t * t;
        }
        vec3 c = shadeLight(s, l, light.color_intensity.rgb * light.color_intensity.w * atten);
        if (!any(greaterThan(c, vec3(0.0)))) continue;  // no ray where the light adds nothing
        color += c * visible(origin, ng, l, d - float(LANTERN_RT_LIGHT_CLEARANCE));
    }

    // The emissive triangles: ref.spp points, a triangle drawn by power (binary search of the
    // CDF in e1.w), the point uniform on it; estimate f · V · area / P(triangle). The test hook
    // compares with the raster path, which has no area lights: none then.
    g_rng = pcg(uint(p.x) + pcg(uint(p.y) + pcg(ref.seed)));
    uint spp = max(ref.spp, 1u);
    uint n = (ref.flags & LANTERN_REFERENCE_NO_VISIBILITY) != 0u ? 0u : ref.triangles;
    if (n > 0u && emissive_triangles[n - 1u].e1.w > 0.0) {
        vec3 sum = vec3(0.0);
        for (uint k = 0u; k < spp; ++k) {
            float u = random01();
            uint lo = 0u, hi = n - 1u;
            while (lo < hi) {
                uint mid = (lo + hi) / 2u;
                if (emissive_triangles[mid].e1.w > u)
                    hi = mid;
                else
                    lo = mid + 1u;
            }
            EmissiveTriangleGpu tri = emissive_triangles[lo];
            float pick = tri.e1.w - (lo > 0u ? emissive_triangles[lo - 1u].e1.w : 0.0);
            float u1 = random01();
            vec2 bary = uniformTriangleBary(u1, random01());
            vec3 c = triangleContribution(s, world, tri, bary);
            if (pick <= 0.0 || !any(greaterThan(c, vec3(0.0)))) continue;
            vec3 to_light = trianglePoint(tri, bary) - origin;
            float d = length(to_light);
            sum += c * (tri.p0_area.w / pick) *
                   visible(origin, ng, to_light / d, emitterRayLength(d));
        }
        color += sum / float(spp);
    }
    return color;
}

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[ref.view];
    if (p.x >= int(v.viewport.z) || p.y >= int(v.viewport.w)) return;
    vec4 emissive = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(emissive.rgb + referenceShade(v, p), emissive.a));
}
