// restir-gi, shared by its compute passes (RestirGiInitial.comp, RestirGiSpatial.comp,
// RestirGiBruteForce.comp): one indirect bounce per G-buffer pixel by ReSTIR GI (Ouyang et
// al. 2021). The pixel's surface, the alias table, light sampling, the shadow ray and the
// random numbers are restir-di's (RestirCommon.glsl; set 2 has the same bindings, binding 1
// being the view's GI image and binding 9 the GI reservoirs). Built both ways as restir-di
// (RtPath.glsl: compute + ray query, or ray generation shaders of one RT pipeline); the
// bounce's closest hit is RtClosest.glsl's traceClosest, the shadow rays RtVisibility.glsl's.
//
// The sample: a cosine-weighted ray from the pixel (closest hit, alpha-tested); at the hit its
// outgoing radiance toward the pixel = emission + ONE point light drawn from the alias table
// (shadow ray) + the sun (shadow ray), shaded by Pbr.glsl's BRDF with the hit's material
// factors and base colour texture (mip 0); no further bounce. A miss takes the sky (the
// environment's radiance at mip 0, times the ambient scale).
// Target p̂ = luminance(L) · cos at the receiving pixel; the image is L · cos / π · W: the
// diffuse indirect light per unit albedo, which DeferredLighting.glsl multiplies by the
// diffuse weight.
#define LANTERN_RESTIR_GI_PASS
#include "RestirCommon.glsl"
#include "RtClosest.glsl"

layout(set = 2, binding = 9, std430) buffer GiReservoirBlock {
    GiReservoirGpu r[];
} gi_regions[LANTERN_RESTIR_REGIONS];

const float kSkyDistance = 1.0e4;

struct GiSample {
    vec3 position;
    vec3 normal;
    vec3 radiance;
};

vec3 rtVertexVec3(uint vertex, uint first) {
    uint at = vertex * uint(LANTERN_VERTEX_FLOATS) + first;
    return vec3(rt_vertex_floats[at], rt_vertex_floats[at + 1u], rt_vertex_floats[at + 2u]);
}

vec4 rtVertexVec4(uint vertex, uint first) {
    uint at = vertex * uint(LANTERN_VERTEX_FLOATS) + first;
    return vec4(rt_vertex_floats[at], rt_vertex_floats[at + 1u], rt_vertex_floats[at + 2u],
                rt_vertex_floats[at + 3u]);
}

// A direction about `n` with pdf cos θ / π (Malley: a uniform disc point lifted).
vec3 cosineDirection(vec3 n) {
    float r = sqrt(random01());
    float phi = 2.0 * kPi * random01();
    vec3 t = normalize(abs(n.y) < 0.999 ? cross(n, vec3(0.0, 1.0, 0.0)) : cross(n, vec3(1.0, 0.0, 0.0)));
    vec3 b = cross(n, t);
    return normalize(t * (r * cos(phi)) + b * (r * sin(phi)) + n * sqrt(max(0.0, 1.0 - r * r)));
}

vec3 skyRadiance(vec3 dir) {
    if ((rp.flags & LANTERN_RESTIR_GI_NO_SKY) != 0u) return vec3(0.0);
    return textureLod(env_radiance, equirectUv(dir), 0.0).rgb * frame.env_params.y;
}

// The hit point as a Pixel (RestirCommon.glsl's lightContribution / visible take one): seen
// from the ray's origin, normals turned toward it.
Pixel hitSurface(vec3 origin, vec3 dir, RtHit hit, out vec3 emission) {
    float t = hit.t;
    vec2 bary = hit.bary;
    mat4x3 w2o = hit.w2o;
    RtGeometryGpu g = rt_geometries[hit.table];
    MaterialGpu m = materials[g.material];
    uint i = g.first_index + hit.primitive * 3u;
    uint v0 = rt_indices[i] + g.vertex_offset, v1 = rt_indices[i + 1u] + g.vertex_offset,
         v2 = rt_indices[i + 2u] + g.vertex_offset;
    vec3 w = vec3(1.0 - bary.x - bary.y, bary.x, bary.y);
    vec3 p0 = rtVertexVec3(v0, 0u), p1 = rtVertexVec3(v1, 0u), p2 = rtVertexVec3(v2, 0u);
    // Object → world for normals: the inverse transpose, i.e. n · (world-to-object).
    vec3 ng = normalize(cross(p1 - p0, p2 - p0) * mat3(w2o));
    vec3 n = rtVertexVec3(v0, 3u) * w.x + rtVertexVec3(v1, 3u) * w.y + rtVertexVec3(v2, 3u) * w.z;
    n = normalize(n * mat3(w2o));
    if (dot(ng, dir) > 0.0) ng = -ng;
    if (dot(n, ng) < 0.0) n = -n;
    uint uv_set = (m.texture_b.w & 1) != 0 ? uint(LANTERN_VERTEX_UV1) : uint(LANTERN_VERTEX_UV0);
    vec2 uv = rtVertexUv(v0, uv_set) * w.x + rtVertexUv(v1, uv_set) * w.y + rtVertexUv(v2, uv_set) * w.z;
    vec4 colour = rtVertexVec4(v0, 14u) * w.x + rtVertexVec4(v1, 14u) * w.y + rtVertexVec4(v2, 14u) * w.z;
    vec3 albedo = m.base_color.rgb * colour.rgb;
    // Mip 0: rays have no derivatives.
    if (m.texture_a.x >= 0) albedo *= textureLod(textures[nonuniformEXT(m.texture_a.x)], uv, 0.0).rgb;
    emission = m.emissive.rgb;
    if (m.texture_b.x >= 0) emission *= textureLod(textures[nonuniformEXT(m.texture_b.x)], uv, 0.0).rgb;
    Pixel h;
    h.world = origin + dir * t;
    h.s.albedo = albedo;
    h.s.metallic = m.params.x;
    h.s.roughness = m.params.y;
    h.s.f0 = mix(vec3(0.04), albedo, h.s.metallic);
    h.s.n = n;
    h.s.v = -dir;
    h.ng = ng;
    h.origin = h.world + ng * (0.01 + 0.002 * t);
    h.depth = t;
    return h;
}

// The sun behind its shadow ray.
vec3 sunAt(Pixel h) {
    vec3 c = shadeLight(h.s, frame.sun_direction.xyz, frame.sun_radiance.rgb);
    if (luminance(c) <= 0.0 || occluded(h.origin, frame.sun_direction.xyz, kSkyDistance)) return vec3(0.0);
    return c;
}

// One light drawn from restir-di's alias table (point lights, then its emissive triangles;
// pdf = the power share), behind its shadow ray. A drawn triangle brings nothing: the hits are
// lit by point lights and the sun only (an emitter that a ray hits brings its emission).
vec3 oneLightAt(Pixel h) {
    uint points = frame.counts.x;
    uint n = points + rp.triangles;
    if (n == 0u) return vec3(0.0);
    uint i = min(uint(random01() * float(n)), n - 1u);
    AliasEntryGpu e = alias_table[i];
    if (random01() >= e.prob) i = e.alias;
    float pdf = alias_table[i].pdf;
    if (pdf <= 0.0 || i >= points) return vec3(0.0);
    vec3 c = lightContribution(h, i, vec2(0.0));
    if (luminance(c) <= 0.0 || !visible(h, i, vec2(0.0))) return vec3(0.0);
    return c / pdf;
}

// Every point light behind its own shadow ray (the brute-force pass).
vec3 allLightsAt(Pixel h) {
    vec3 sum = vec3(0.0);
    for (uint i = 0u; i < frame.counts.x; ++i) {
        vec3 c = lightContribution(h, i, vec2(0.0));
        if (luminance(c) > 0.0 && visible(h, i, vec2(0.0))) sum += c;
    }
    return sum;
}

// The sample along `dir` from pixel `px`: the hit and its outgoing radiance, or the sky.
GiSample traceSample(Pixel px, vec3 dir, bool every_light) {
    GiSample s;
    RtHit hit;
    // Closest hit, alpha-masked geometry tested as shadow rays are.
    if (!traceClosest(px.origin, 0.0, dir, kSkyDistance, LANTERN_RT_MASK_SHADOW,
                      LANTERN_RT_HIT_ALPHA, hit)) {
        s.position = px.origin + dir * kSkyDistance;
        s.normal = -dir;
        s.radiance = skyRadiance(dir);
        return s;
    }
    vec3 emission;
    Pixel h = hitSurface(px.origin, dir, hit, emission);
    s.position = h.world;
    s.normal = h.ng;
    s.radiance = emission + sunAt(h) + (every_light ? allLightsAt(h) : oneLightAt(h));
    return s;
}

// ---- GI reservoirs.
struct GiBuilder {
    GiSample s;
    float w_sum;
    float m;
    float p_hat;  // of the kept sample at this pixel
};

GiBuilder emptyGiBuilder() {
    GiSample none = GiSample(vec3(0.0), vec3(0.0), vec3(0.0));
    return GiBuilder(none, 0.0, 0.0, 0.0);
}

// The direction from pixel `px` to a sample, from the ray origin (off the surface): for the
// pixel's own sample exactly the direction it was drawn in, so the cosine in p̂ and in the
// image is the sampling pdf's (from the surface point instead, a grazing ray's cosine grew by
// offset / distance and the estimate with it).
vec3 giDirection(Pixel px, GiSample s) {
    return s.position - px.origin;
}

// The target at pixel `px` of a sample: its radiance's luminance times the cosine at the pixel,
// 0 where the sample's surface faces away from the pixel.
float giTarget(Pixel px, GiSample s) {
    vec3 d = giDirection(px, s);
    float len = length(d);
    if (len <= 1e-4) return 0.0;
    d /= len;
    if (dot(s.normal, -d) <= 0.0) return 0.0;
    return luminance(s.radiance) * max(dot(px.s.n, d), 0.0);
}

void addGiSample(inout GiBuilder b, GiSample s, float w, float m, float p_hat) {
    b.m += m;
    if (w <= 0.0) return;
    b.w_sum += w;
    if (random01() * b.w_sum < w) {
        b.s = s;
        b.p_hat = p_hat;
    }
}

GiSample reservoirSample(GiReservoirGpu r) {
    return GiSample(r.position.xyz, r.normal.xyz, r.radiance.rgb);
}

// Another pixel's (or frame's) reservoir merged in, its sample re-targeted here. `jacobian`:
// the reconnection's solid-angle change from that pixel to this one (1 for temporal reuse).
void mergeGi(inout GiBuilder b, Pixel px, GiReservoirGpu r, float m, float jacobian) {
    GiSample s = reservoirSample(r);
    float p_hat = r.position.w > 0.0 ? giTarget(px, s) : 0.0;
    addGiSample(b, s, p_hat * r.position.w * m * jacobian, m, p_hat);
}

GiReservoirGpu finishGi(GiBuilder b, Pixel px) {
    float w = b.p_hat > 0.0 && b.m > 0.0 ? b.w_sum / (b.m * b.p_hat) : 0.0;
    GiReservoirGpu r;
    r.position = vec4(b.s.position, w);
    r.normal = vec4(b.s.normal, b.m);
    r.radiance = vec4(b.s.radiance, 0.0);
    r.surface = vec4(px.ng, px.depth);
    return r;
}

GiReservoirGpu emptyGiReservoir() {
    return GiReservoirGpu(vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
}

// The reconnection Jacobian of moving sample `s` from receiver `from` to receiver `to`
// (Ouyang et al. eq. 11): cos at the sample and squared distance ratios; 0 where it does not
// face `to`, clamped so a grazing neighbour cannot blow one pixel up.
float reconnectionJacobian(vec3 from, vec3 to, GiSample s) {
    vec3 a = from - s.position, c = to - s.position;
    float la = dot(a, a), lc = dot(c, c);
    if (la <= 1e-8 || lc <= 1e-8) return 0.0;
    float cos_a = dot(s.normal, a) * inversesqrt(la);
    float cos_c = dot(s.normal, c) * inversesqrt(lc);
    if (cos_a <= 1e-4 || cos_c <= 0.0) return 0.0;
    return clamp((cos_c / cos_a) * (la / lc), 0.0, 10.0);
}

// The sample point can be seen from the pixel (a reused sample's ray; the pixel's own fresh
// sample needs none).
bool giVisible(Pixel px, GiSample s) {
    vec3 d = s.position - px.origin;
    float len = length(d);
    float tmax = len - (0.02 + 0.002 * len);
    if (tmax <= 0.0) return true;
    return !occluded(px.origin, d / len, tmax);
}

// The last pass: the pixel's diffuse indirect light per unit albedo from its final reservoir,
// L · cos / π · W. `check`: trace the reused sample's visibility first (blocked: 0).
void shadeGi(ivec2 p, Pixel px, GiReservoirGpu r, bool surface, bool check) {
    vec3 c = vec3(0.0);
    if (surface && r.position.w > 0.0) {
        GiSample s = reservoirSample(r);
        vec3 d = normalize(giDirection(px, s));
        if (!check || giVisible(px, s))
            c = s.radiance * (max(dot(px.s.n, d), 0.0) / kPi) * r.position.w;
    }
    imageStore(restir_images[rp.view], p, vec4(c, 1.0));
}
