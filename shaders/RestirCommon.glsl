// restir-di, shared by its compute passes (RestirInitial.comp, RestirSpatial.comp,
// RestirBruteForce.comp): set 2's bindings, the pixel's surface from the G-buffer, the
// target function p̂ (unshadowed BRDF · Li · cos: Lighting.glsl's attenuation for point
// lights, EmissiveLights.glsl's for a point on an emissive triangle), reservoirs, random
// numbers and the shadow ray (visible(): RtVisibility.glsl's occluded(), whatever traces it).
// A light sample is (light id, barycentrics): a point light's id is its index in the frame's
// light buffer, a triangle's LANTERN_RESTIR_TRIANGLE_BIT | its index in emissive_triangles.
// Built both ways (RtPath.glsl): compute + ray query, or ray generation shaders of one RT
// pipeline (runtime/render/RestirPass.h); only the shadow ray differs (RtVisibility.glsl).
#include "RtPath.glsl"
#define LANTERN_RT_SHADER
#define LANTERN_OWN_PUSH
#include "Common.glsl"
#include "Pbr.glsl"
#include "Lighting.glsl"
#include "Gbuffer.glsl"
#include "Lens.glsl"
#include "RtAlpha.glsl"
#include "EmissiveLights.glsl"

#ifndef LANTERN_RT_PIPELINE
layout(local_size_x = LANTERN_PASS_GROUP, local_size_y = LANTERN_PASS_GROUP) in;
#endif

layout(set = 1, binding = 0) uniform sampler2D gbuffer_depth[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 1) uniform sampler2D gbuffer_albedo[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 2) uniform sampler2D gbuffer_normals[LANTERN_MAX_VIEWS];
layout(set = 1, binding = 3) uniform sampler2D gbuffer_material[LANTERN_MAX_VIEWS];
layout(set = 2, binding = 0) uniform accelerationStructureEXT tlas;
// The view's ReSTIR image: the point lights' light at the pixel (RGBA16F, GENERAL layout).
layout(set = 2, binding = 1, rgba16f) uniform writeonly image2D restir_images[LANTERN_MAX_VIEWS];
layout(set = 2, binding = 5, std430) buffer ReservoirBlock {
    ReservoirGpu r[];
} reservoir_regions[LANTERN_RESTIR_REGIONS];
layout(set = 2, binding = 6, std430) readonly buffer AliasBlock { AliasEntryGpu alias_table[]; };
layout(set = 2, binding = 7) uniform sampler2D motion_targets[LANTERN_MAX_VIEWS];
layout(set = 2, binding = 8, std430) readonly buffer EmissiveBlock {
    EmissiveTriangleGpu emissive_triangles[];
};
layout(push_constant) uniform RestirBlock { RestirPush rp; };
#ifndef LANTERN_RESTIR_GI_PASS
layout(set = 2, binding = 10, std430) buffer RayCountBlock { uint restir_rays[]; };
void countRay() {
    if ((rp.flags & LANTERN_RESTIR_COUNT_RAYS) != 0u) atomicAdd(restir_rays[0], 1u);
}
#else
void countRay() {}  // restir-gi's set 2 has no counter
#endif

// ---- random numbers: a PCG hash per pixel, frame and pass, then a counter.
uint g_rng;
uint pcg(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
void seedRandom(ivec2 p, uint salt) {
    g_rng = pcg(uint(p.x) + pcg(uint(p.y) + pcg(rp.frame * 16u + rp.pass + salt * 4096u)));
}
float random01() {
    g_rng = pcg(g_rng);
    return float(g_rng >> 8u) * (1.0 / 16777216.0);
}

// ---- the pixel's surface.
struct Pixel {
    Surface s;
    vec3 world;
    vec3 ng;      // interpolated surface normal, toward the camera
    vec3 origin;  // shadow rays start here
    float depth;  // view depth, metres
};

bool loadPixel(uint view, ivec2 p, out Pixel px) {
    ViewGpu v = views[view];
    float depth = texelFetch(gbuffer_depth[view], p, 0).r;
    if (depth >= 1.0) return false;  // the sky
    px.world = lensPosition(v, (vec2(p) + 0.5) / v.viewport.zw, depth);
    vec4 normals = texelFetch(gbuffer_normals[view], p, 0);
    vec4 material = texelFetch(gbuffer_material[view], p, 0);
    px.s.albedo = texelFetch(gbuffer_albedo[view], p, 0).rgb;
    px.s.metallic = material.x;
    px.s.roughness = material.y;
    px.s.f0 = mix(vec3(0.04), px.s.albedo, px.s.metallic);
    px.s.n = octDecode(normals.xy);
    vec3 eye = v.camera_position.xyz - px.world;
    float dist = length(eye);
    px.s.v = eye / max(dist, 1e-6);
    px.ng = octDecode(normals.zw);
    if (dot(px.ng, eye) < 0.0) px.ng = -px.ng;
    px.origin = px.world + px.ng * (0.01 + 0.002 * dist);  // as RtShadow.glsl
    px.depth = lensViewDepth(v, px.world);
    return true;
}

bool isTriangle(uint id) { return (id & LANTERN_RESTIR_TRIANGLE_BIT) != 0u; }

// ---- the target function: sample (id, bary)'s unshadowed contribution at the pixel: a point
// light's exactly Lighting.glsl's pointLights() term; a triangle's per unit area.
vec3 lightContribution(Pixel px, uint id, vec2 bary) {
    if (id == LANTERN_RESTIR_NO_LIGHT) return vec3(0.0);
    if (isTriangle(id)) {
        uint t = id & ~LANTERN_RESTIR_TRIANGLE_BIT;
        if (t >= rp.triangles) return vec3(0.0);
        return triangleContribution(px.s, px.world, emissive_triangles[t], bary);
    }
    if (id >= frame.counts.x) return vec3(0.0);
    LightGpu light = lights[id];
    vec3 to_light = light.position_range.xyz - px.world;
    float d2 = max(dot(to_light, to_light), 1e-4);
    vec3 l = to_light * inversesqrt(d2);
    float ratio = d2 / (light.position_range.w * light.position_range.w);
    if (ratio >= 1.0) return vec3(0.0);
    float window = clamp(1.0 - ratio * ratio, 0.0, 1.0);
    float atten = window * window / d2;
    if (int(light.direction_type.w) == LANTERN_LIGHT_SPOT) {
        float cd = dot(light.direction_type.xyz, -l);
        float t = clamp((cd - light.cone.x) * light.cone.y, 0.0, 1.0);
        atten *= t * t;
    }
    return shadeLight(px.s, l, light.color_intensity.rgb * light.color_intensity.w * atten);
}

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }
bool shadowRay(Pixel px, uint id, vec2 bary, out vec3 dir, out float tmax);
// p̂ takes the part of visibility that costs no ray: 0 where the geometric face has the light
// behind it (visible() says blocked there without tracing), so such a light is never kept, or
// reused, to shade 0.
float targetPdf(Pixel px, uint id, vec2 bary) {
    float y = luminance(lightContribution(px, id, bary));  // 0 for an id out of range
    vec3 dir;
    float tmax;
    return y > 0.0 && shadowRay(px, id, bary, dir, tmax) ? y : 0.0;
}

bool sameSample(uint a, vec2 a_bary, uint b, vec2 b_bary) {
    return a == b && (!isTriangle(a) || a_bary == b_bary);
}

// ---- the shadow ray toward sample (id, bary) (a point light: RtShadow.glsl's rule, stops
// LANTERN_RT_LIGHT_CLEARANCE short of the light; a triangle: stops just short of the point,
// so the emitter does not shadow itself; the first confirmed hit ends it; masked geometry
// alpha-tested).
#include "RtVisibility.glsl"

// The ray is the reference's and rt-shadows' own (Reference.comp, RtShadow.glsl): toward a
// point light along the direction from the surface point (not from the offset origin) for the
// light's distance from it less the clearance, and nothing where the geometric face has the
// light behind it. Aimed from the origin instead, rays beside the arena's lanterns (a light
// a few cm from its housing) passed where the reference's are blocked: 12 pixels lit 5-10x
// too bright held 88 % of restir-di's relMSE there, RIS alone and brute force alike.
// The ray's direction and length (tmax <= 0: nothing between); false where the geometric face
// has the light behind it (no ray: unlit, as the reference).
bool shadowRay(Pixel px, uint id, vec2 bary, out vec3 dir, out float tmax) {
    if (isTriangle(id)) {
        vec3 to_light =
            trianglePoint(emissive_triangles[id & ~LANTERN_RESTIR_TRIANGLE_BIT], bary) - px.origin;
        float d = length(to_light);
        dir = to_light / max(d, 1e-6);
        tmax = emitterRayLength(d);
    } else {
        vec3 to_light = lights[id].position_range.xyz - px.world;
        float d = max(length(to_light), 1e-3);
        dir = to_light / d;
        tmax = d - float(LANTERN_RT_LIGHT_CLEARANCE);
    }
    return dot(px.ng, dir) > 0.0;
}

bool visible(Pixel px, uint id, vec2 bary) {
    vec3 dir;
    float tmax;
    if (!shadowRay(px, id, bary, dir, tmax)) return false;
    if (tmax <= 0.0) return true;
    countRay();
    return !occluded(px.origin, dir, tmax);
}

// ---- reservoirs (weighted reservoir sampling; w_sum lives only while one is built).
struct Builder {
    uint light;
    vec2 bary;
    float w_sum;
    float m;
    float p_hat;  // of the kept sample at this pixel
};

Builder emptyBuilder() { return Builder(LANTERN_RESTIR_NO_LIGHT, vec2(0.0), 0.0, 0.0, 0.0); }

// Returns whether the sample was kept.
bool addSample(inout Builder b, uint id, vec2 bary, float w, float m, float p_hat) {
    b.m += m;
    if (w <= 0.0) return false;
    b.w_sum += w;
    if (random01() * b.w_sum < w) {
        b.light = id;
        b.bary = bary;
        b.p_hat = p_hat;
        return true;
    }
    return false;
}

// Another reservoir (temporal or a neighbour's) merged in: its sample re-evaluated here.
bool mergeReservoir(inout Builder b, Pixel px, ReservoirGpu r, float m) {
    float p_hat = targetPdf(px, r.light, r.bary);
    return addSample(b, r.light, r.bary, p_hat * r.weight * m, m, p_hat);
}

// W = w_sum / (m_norm · p̂): m_norm is b.m (biased 1/M) or the unbiased mode's Z.
ReservoirGpu finishWith(Builder b, Pixel px, float m_norm) {
    ReservoirGpu r;
    r.light = b.light;
    r.bary = b.bary;
    r.weight = b.p_hat > 0.0 && m_norm > 0.0 ? b.w_sum / (m_norm * b.p_hat) : 0.0;
    if (r.weight == 0.0) r.light = LANTERN_RESTIR_NO_LIGHT;
    r.m = b.m;
    r.depth = px.depth;
    r.normal = packSnorm2x16(octEncode(px.ng));
    r.pad = 0u;
    return r;
}
ReservoirGpu finish(Builder b, Pixel px) { return finishWith(b, px, b.m); }

// A history region (twice the largest view) holds the view's history reservoirs, then from
// this offset each pixel's fallback: the temporal merge's result had its winner been blocked
// (RestirInitial.comp), which the last pass's ray puts in the history where it is.
uint fallbackOffset(ViewGpu v) {
    return max(uint(v.viewport.z) * uint(v.viewport.w), rp.prev_width * rp.prev_height);
}

vec3 reservoirNormal(ReservoirGpu r) { return octDecode(unpackSnorm2x16(r.normal)); }

ReservoirGpu skyReservoir() {
    return ReservoirGpu(LANTERN_RESTIR_NO_LIGHT, 0.0, 0.0, 0.0, vec2(0.0), 0u, 0u);
}

// Another pixel's surface is the same surface: view depth within 10 %, normals within 25°.
bool similarSurface(float depth, vec3 normal, float other_depth, vec3 other_normal) {
    if (other_depth <= 0.0) return false;
    if (abs(other_depth - depth) > 0.1 * depth) return false;
    return dot(normal, other_normal) >= 0.906307787;  // cos 25°
}

// The last pass: the pixel's shaded light from its final reservoir. A sample reused from
// another pixel gets its own shadow ray here (`traced`, `traced_bary`: the sample this
// pixel's initial pass already tested visible, or LANTERN_RESTIR_NO_LIGHT); blocked, it
// shades 0.
void shadeOut(ivec2 p, Pixel px, inout ReservoirGpu r, bool surface, uint traced,
              vec2 traced_bary) {
    vec3 c = vec3(0.0);
    if (surface && r.light != LANTERN_RESTIR_NO_LIGHT && r.weight > 0.0) {
        if (!sameSample(r.light, r.bary, traced, traced_bary) && !visible(px, r.light, r.bary))
            r.weight = 0.0;
        else
            c = lightContribution(px, r.light, r.bary) * r.weight;
    }
    imageStore(restir_images[rp.view], p, vec4(c, 1.0));
}

// `hist` (the temporal merge's result) without the merge's candidate, which no ray tested:
// its weight and its M leave it. `fallback` is the merge's loser alone over both M (pad bit 2:
// the history won, the loser is the candidate).
void dropCandidate(Pixel px, inout ReservoirGpu hist, ReservoirGpu fallback) {
    float m_c = float(LANTERN_RESTIR_CANDIDATES);
    float keep = hist.m / (hist.m - m_c);
    if ((hist.pad & 4u) == 0u) {  // the candidate won: the history's sample alone
        float m = hist.m;
        hist = fallback;
        hist.weight *= keep;
        hist.m = m - m_c;
        return;
    }
    float p_hist = targetPdf(px, hist.light, hist.bary);
    if (p_hist <= 0.0) return;
    float w_c = fallback.weight > 0.0
                    ? fallback.weight * targetPdf(px, fallback.light, fallback.bary) / p_hist
                    : 0.0;
    hist.weight = max(hist.weight - w_c, 0.0) * keep;
    hist.m -= m_c;
}

// One shadow ray a pixel (LANTERN_RESTIR_WRITE_BACK on the last pass): shades `r`, the pixel's
// final reservoir, and keeps what the ray learnt in `hist`, the pixel's temporal result as
// stored for the next frame (ReservoirGpu.pad: bit 0 its sample was traced visible here this
// frame, bit 1 last frame), `fallback` the temporal merge's loser alone (RestirInitial.comp).
// The final sample traced last frame and found visible here is shaded without a ray, which
// tests the merge's candidate instead (it lost): blocked, its weight leaves the history's, so
// the history's W counts visible candidates only, as the three-ray design's did. Otherwise
// the final sample is traced; blocked and the history's own, the history takes the fallback;
// another pixel's (a spatial reuse), the untested candidate leaves the history (dropCandidate).
// Returns whether `hist` changed.
bool shadeOneRay(ivec2 p, Pixel px, inout ReservoirGpu r, inout ReservoirGpu hist,
                 ReservoirGpu fallback) {
    bool own = r.weight > 0.0 && hist.weight > 0.0 &&
               sameSample(hist.light, hist.bary, r.light, r.bary);
    if (own && (hist.pad & 2u) != 0u) {
        vec3 c = lightContribution(px, r.light, r.bary) * r.weight;
        imageStore(restir_images[rp.view], p, vec4(c, 1.0));
        if (fallback.weight > 0.0 && !visible(px, fallback.light, fallback.bary)) {
            float p_hist = targetPdf(px, hist.light, hist.bary);
            float p_c = targetPdf(px, fallback.light, fallback.bary);
            if (p_hist > 0.0) hist.weight = max(hist.weight - fallback.weight * p_c / p_hist, 0.0);
        }
        hist.pad = 0u;
        return true;
    }
    shadeOut(p, px, r, true, LANTERN_RESTIR_NO_LIGHT, vec2(0.0));
    if (!own) {
        // The ray went to a reused sample: neither the history's sample nor the merge's
        // candidate was tested here, so the candidate stays out of the history (its weight and
        // its M), whichever won. Kept in, blocked or not, it stayed in W for the M cap's ~20
        // frames: on the arena restir-di 0.00141 with it, 0.00088 without (penumbra 0.027 ->
        // 0.017). Only here: leaving out every loser no ray tested (also where the ray went to
        // the history's own sample) starves the history (0.00140, lit pixels 0.0071 -> 0.0100
        // with temporal reuse alone). M above one frame's candidates: a temporal merge made it.
        if (hist.m > float(LANTERN_RESTIR_CANDIDATES) && hist.weight > 0.0) {
            dropCandidate(px, hist, fallback);
            hist.pad = 0u;
            return true;
        }
        if (hist.pad == 0u) return false;
        hist.pad = 0u;
        return true;
    }
    if (r.weight == 0.0)
        hist = fallback;
    else
        hist.pad = 1u;
    return true;
}
