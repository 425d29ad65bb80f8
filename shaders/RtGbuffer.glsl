// Ray-traced primary visibility (runtime/render/RtGbufferPass.h), one texel: the camera ray
// of a pixel through the view's lens (Lens.glsl: pinhole or fisheye) and what the raster
// G-buffer would hold there, with its encodings (Gbuffer.glsl) and material (Material.glsl's
// evalMaterial, the same call as GbufferMain.glsl's). The one description of the RT G-buffer,
// shared by both ray paths: RtGbuffer.frag (ray query, writing the attachments itself) and
// RtGbuffer.rgen (RT pipeline, writing storage images that RtGbufferCopy.frag copies into the
// attachments). Texture LOD: ray differentials — the rays of the next pixel right and down meet
// the hit triangle's plane, and their UVs minus this pixel's are the derivatives textureGrad
// gets (LANTERN_TEXTURE_GRADIENTS), what a raster's quad gives on that triangle. (The quad's
// own derivatives were wrong in whole 2x2 blocks wherever it straddled a UV seam.)
//
// The hit: RtClosest.glsl's traceClosest with LANTERN_RT_HIT_PRIMARY — the closest triangle of
// the TLAS, every candidate tested by the raster pass's rules (RtCandidate.glsl: a back face of
// a single-sided material skipped, an alpha-masked one tested by RtAlpha.glsl, the shadow
// rays' test; the raster G-buffer tests evalMaterial's alpha, which also has the vertex colour
// and the tint). Nothing hit: the raster's clear values (the sky). Needs RtPath.glsl first and
// LANTERN_TEXTURE_GRADIENTS defined.
#include "Common.glsl"
#include "Pbr.glsl"
#include "Material.glsl"
#include "Gbuffer.glsl"
#include "Lens.glsl"

layout(set = 2, binding = 0) uniform accelerationStructureEXT tlas;
#include "RtAlpha.glsl"
#include "RtClosest.glsl"
// Per TLAS instance (gl_InstanceID of the hit), its index in the scene's instance buffer.
layout(set = 2, binding = 5, std430) readonly buffer RtInstanceBlock { uint rt_instances[]; };

// The G-buffer pass's five colour targets and depth at one pixel.
struct RtGbufferTexel {
    vec4 hdr;
    vec4 albedo;  // linear (the attachment is sRGB)
    vec4 normals;
    vec4 material;
    vec4 motion;
    float depth;
};

vec4 vertexFloats4(uint vertex, uint first) {
    uint at = vertex * uint(LANTERN_VERTEX_FLOATS) + first;
    return vec4(rt_vertex_floats[at], rt_vertex_floats[at + 1u], rt_vertex_floats[at + 2u],
                rt_vertex_floats[at + 3u]);
}

struct Tri {
    uint v0, v1, v2;
    RtGeometryGpu g;
};

Tri triangleOf(uint table, uint primitive) {
    Tri t;
    t.g = rt_geometries[table];
    uint i = t.g.first_index + primitive * 3u;
    t.v0 = rt_indices[i] + t.g.vertex_offset;
    t.v1 = rt_indices[i + 1u] + t.g.vertex_offset;
    t.v2 = rt_indices[i + 2u] + t.g.vertex_offset;
    return t;
}

// The barycentric weights (of p0, p0 + e1, p0 + e2) where the ray meets the triangle's
// plane; `own` (no derivative: mip 0) where the ray runs along it.
vec3 planeBarycentrics(vec3 origin, vec3 dir, vec3 p0, vec3 e1, vec3 e2, vec3 own) {
    vec3 n = cross(e1, e2);
    float along = dot(dir, n);
    if (abs(along) < 1e-12) return own;
    vec3 p = origin + dir * (dot(p0 - origin, n) / along) - p0;
    float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2);
    float d20 = dot(p, e1), d21 = dot(p, e2);
    float denom = d00 * d11 - d01 * d01;
    if (abs(denom) < 1e-20) return own;
    float b1 = (d11 * d20 - d01 * d21) / denom, b2 = (d00 * d21 - d01 * d20) / denom;
    return vec3(1.0 - b1 - b2, b1, b2);
}

RtGbufferTexel rtGbufferSky() {
    return RtGbufferTexel(vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), 1.0);
}

// `pixel`: the pixel's centre in the view (gl_FragCoord.xy).
RtGbufferTexel rtGbufferTexel(ViewGpu v, vec2 pixel) {
    vec2 uv = pixel / v.viewport.zw;
    vec3 dir = lensRay(v, uv);
    vec3 origin = v.camera_position.xyz;
    // The raster's clip planes: a pinhole's near and far are view depths, a fisheye's
    // distances.
    vec3 forward = -vec3(v.view[0][2], v.view[1][2], v.view[2][2]);
    float along = v.lens.kind == LANTERN_LENS_FISHEYE ? 1.0 : max(dot(dir, forward), 1e-4);
    float tmin = v.lens.near / along;
    float tmax = v.lens.far / along;

    RtHit hit;
    if (!traceClosest(origin, tmin, dir, tmax, 0xFFu, LANTERN_RT_HIT_PRIMARY, hit))
        return rtGbufferSky();
    Tri t = triangleOf(hit.table, hit.primitive);
    uint instance = rt_instances[hit.instance];
    vec2 b = hit.bary;
    vec3 w = vec3(1.0 - b.x - b.y, b.x, b.y);
    bool front = rtFrontFacing(hit.table, hit.primitive, hit.o2w, dir);

    // The vertex stage's outputs (ForwardVert.glsl), interpolated at the hit.
    vec3 position = vertexFloats4(t.v0, 0u).xyz * w.x + vertexFloats4(t.v1, 0u).xyz * w.y +
                    vertexFloats4(t.v2, 0u).xyz * w.z;
    vec3 normal = vertexFloats4(t.v0, 3u).xyz * w.x + vertexFloats4(t.v1, 3u).xyz * w.y +
                  vertexFloats4(t.v2, 3u).xyz * w.z;
    vec4 tangent = vertexFloats4(t.v0, 6u) * w.x + vertexFloats4(t.v1, 6u) * w.y +
                   vertexFloats4(t.v2, 6u) * w.z;
    vec4 uvs = vertexFloats4(t.v0, uint(LANTERN_VERTEX_UV0)) * w.x +
               vertexFloats4(t.v1, uint(LANTERN_VERTEX_UV0)) * w.y +
               vertexFloats4(t.v2, uint(LANTERN_VERTEX_UV0)) * w.z;
    vec4 colour = vertexFloats4(t.v0, 14u) * w.x + vertexFloats4(t.v1, 14u) * w.y +
                  vertexFloats4(t.v2, 14u) * w.z;
    InstanceGpu inst = instances[instance];
    // Ray differentials: this pixel's neighbours' rays on the triangle's (world) plane.
    vec3 p0 = (inst.world * vec4(vertexFloats4(t.v0, 0u).xyz, 1.0)).xyz;
    vec3 e1 = (inst.world * vec4(vertexFloats4(t.v1, 0u).xyz, 1.0)).xyz - p0;
    vec3 e2 = (inst.world * vec4(vertexFloats4(t.v2, 0u).xyz, 1.0)).xyz - p0;
    vec2 step = 1.0 / v.viewport.zw;
    vec3 wx = planeBarycentrics(origin, lensRay(v, uv + vec2(step.x, 0.0)), p0, e1, e2, w);
    vec3 wy = planeBarycentrics(origin, lensRay(v, uv + vec2(0.0, step.y)), p0, e1, e2, w);
    vec4 uv_v0 = vertexFloats4(t.v0, uint(LANTERN_VERTEX_UV0));
    vec4 uv_v1 = vertexFloats4(t.v1, uint(LANTERN_VERTEX_UV0));
    vec4 uv_v2 = vertexFloats4(t.v2, uint(LANTERN_VERTEX_UV0));
    vec4 uvs_x = uv_v0 * wx.x + uv_v1 * wx.y + uv_v2 * wx.z;
    vec4 uvs_y = uv_v0 * wy.x + uv_v1 * wy.y + uv_v2 * wy.z;
    vec3 world = (inst.world * vec4(position, 1.0)).xyz;
    vec3 world_normal = normalize(mat3(inst.normal_world) * normal);
    vec4 world_tangent = vec4(normalize(mat3(inst.world) * tangent.xyz), tangent.w);

    g_uv_dx[0] = uvs_x.xy - uvs.xy;
    g_uv_dx[1] = uvs_x.zw - uvs.zw;
    g_uv_dy[0] = uvs_y.xy - uvs.xy;
    g_uv_dy[1] = uvs_y.zw - uvs.zw;
    MaterialGpu m = materials[t.g.material];
    MaterialSample ms = evalMaterial(m, world_normal, world_tangent, uvs.xy, uvs.zw, colour,
                                     inst.tint, front);
    RtGbufferTexel o;
    o.hdr = vec4(ms.emissive, 1.0);
    o.albedo = vec4(ms.albedo, 1.0);
    o.normals = vec4(octEncode(ms.n), octEncode(world_normal));
    o.material = vec4(ms.metallic, ms.roughness, ms.occlusion, 0.0);
    o.depth = lensStoreDepth(v, world);

    // Motion (Gbuffer.glsl's encoding): the point's previous position (the instance's previous
    // matrix, ForwardVert.glsl's rule for when it is known) through the previous lens.
    uint flags = v.tiles.z;
    mat4 prev_world = prev_worlds[instance];
    bool dynamic = instance >= frame.counts.w;
    bool known = (flags & LANTERN_VIEW_HISTORY) != 0u && prev_world[3][3] != 0.0 &&
                 (!dynamic || (flags & LANTERN_VIEW_HISTORY_LAST_FRAME) != 0u);
    vec2 before;
    float prev_depth;
    vec3 prev_pos = (prev_world * vec4(position, 1.0)).xyz;
    o.motion = vec4(0.0);
    if (known && lensProject(v.prev_lens, lensPrevCamera(v), v.viewport.w / v.viewport.z, prev_pos,
                             before, prev_depth))
        o.motion = vec4((before - uv) * v.viewport.zw, 1.0, prev_depth);
    return o;
}
