#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_query : require
// Ray-traced primary visibility (runtime/render/RtGbufferPass.h): one full-screen triangle per
// view whose fragments trace the camera ray through the view's lens (Lens.glsl: pinhole or
// fisheye) and write the raster G-buffer's targets with its encodings (Gbuffer.glsl) and
// material (Material.glsl's evalMaterial, the same call as GbufferMain.glsl's). A fragment
// shader rather than compute: the targets stay colour / depth attachments (D32 depth and the
// sRGB albedo cannot be storage images) and every reader and barrier stays the raster's.
// Texture LOD: ray differentials — the rays of the next pixel right and down meet the hit
// triangle's plane, and their UVs minus this pixel's are the derivatives textureGrad gets
// (LANTERN_TEXTURE_GRADIENTS), what a raster's quad gives on that triangle. (The quad's own
// derivatives were wrong in whole 2x2 blocks wherever it straddled a UV seam.)
//
// The hit: the closest triangle of the TLAS, every candidate tested in the loop
// (gl_RayFlagsNoOpaqueEXT) by the raster pass's rules: a back face of a single-sided material
// is skipped (the raster culls it; the face is the world-space winding of the transformed
// vertices, as the rasterizer sees it), an alpha-masked one is tested by RtAlpha.glsl (the
// shadow rays' test: factor alpha × texture alpha at mip 0 vs the cutoff; the raster
// G-buffer tests evalMaterial's alpha, which also has the vertex colour and the tint).
// Nothing hit: the raster's clear values (the sky).
#define LANTERN_TEXTURE_GRADIENTS
#include "Common.glsl"
#include "Pbr.glsl"
#include "Material.glsl"
#include "Gbuffer.glsl"
#include "Lens.glsl"

layout(set = 2, binding = 0) uniform accelerationStructureEXT tlas;
#include "RtAlpha.glsl"
// Per TLAS instance (gl_InstanceID of the hit), its index in the scene's instance buffer.
layout(set = 2, binding = 5, std430) readonly buffer RtInstanceBlock { uint rt_instances[]; };

layout(location = 0) out vec4 out_hdr;
layout(location = 1) out vec4 out_albedo;
layout(location = 2) out vec4 out_normals;
layout(location = 3) out vec4 out_material;
layout(location = 4) out vec4 out_motion;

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

// Front facing as the rasterizer decides it: counter-clockwise (glTF) seen from the eye,
// i.e. the world-space winding of the transformed triangle faces the ray's origin.
bool frontFacing(Tri t, mat4x3 o2w, vec3 dir) {
    vec3 p0 = o2w * vec4(vertexFloats4(t.v0, 0u).xyz, 1.0);
    vec3 p1 = o2w * vec4(vertexFloats4(t.v1, 0u).xyz, 1.0);
    vec3 p2 = o2w * vec4(vertexFloats4(t.v2, 0u).xyz, 1.0);
    return dot(cross(p1 - p0, p2 - p0), dir) < 0.0;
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

void writeSky() {
    out_hdr = vec4(0.0);
    out_albedo = vec4(0.0);
    out_normals = vec4(0.0);
    out_material = vec4(0.0);
    out_motion = vec4(0.0);
    gl_FragDepth = 1.0;
}

void main() {
    ViewGpu v = views[draw.view];
    vec2 uv = gl_FragCoord.xy / v.viewport.zw;
    vec3 dir = lensRay(v, uv);
    vec3 origin = v.camera_position.xyz;
    // The raster's clip planes: a pinhole's near and far are view depths, a fisheye's
    // distances.
    vec3 forward = -vec3(v.view[0][2], v.view[1][2], v.view[2][2]);
    float along = v.lens.kind == LANTERN_LENS_FISHEYE ? 1.0 : max(dot(dir, forward), 1e-4);
    float tmin = v.lens.near / along;
    float tmax = v.lens.far / along;

    rayQueryEXT q;
    rayQueryInitializeEXT(q, tlas, gl_RayFlagsNoOpaqueEXT, 0xFF, origin, tmin, dir, tmax);
    while (rayQueryProceedEXT(q)) {
        if (rayQueryGetIntersectionTypeEXT(q, false) != gl_RayQueryCandidateIntersectionTriangleEXT)
            continue;
        uint base = uint(rayQueryGetIntersectionInstanceCustomIndexEXT(q, false));
        uint geometry = uint(rayQueryGetIntersectionGeometryIndexEXT(q, false));
        uint primitive = uint(rayQueryGetIntersectionPrimitiveIndexEXT(q, false));
        Tri t = triangleOf(base + geometry, primitive);
        MaterialGpu m = materials[t.g.material];
        if (m.texture_b.z == 0 &&
            !frontFacing(t, rayQueryGetIntersectionObjectToWorldEXT(q, false), dir))
            continue;
        if (m.texture_b.y == LANTERN_ALPHA_MASK &&
            !rtAlphaSolid(base, geometry, primitive, rayQueryGetIntersectionBarycentricsEXT(q, false)))
            continue;
        rayQueryConfirmIntersectionEXT(q);
    }
    if (rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT) {
        writeSky();
        return;
    }
    Tri t = triangleOf(uint(rayQueryGetIntersectionInstanceCustomIndexEXT(q, true)) +
                           uint(rayQueryGetIntersectionGeometryIndexEXT(q, true)),
                       uint(rayQueryGetIntersectionPrimitiveIndexEXT(q, true)));
    uint instance = rt_instances[rayQueryGetIntersectionInstanceIdEXT(q, true)];
    vec2 b = rayQueryGetIntersectionBarycentricsEXT(q, true);
    vec3 w = vec3(1.0 - b.x - b.y, b.x, b.y);
    bool front = frontFacing(t, rayQueryGetIntersectionObjectToWorldEXT(q, true), dir);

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
    out_hdr = vec4(ms.emissive, 1.0);
    out_albedo = vec4(ms.albedo, 1.0);
    out_normals = vec4(octEncode(ms.n), octEncode(world_normal));
    out_material = vec4(ms.metallic, ms.roughness, ms.occlusion, 0.0);
    gl_FragDepth = lensStoreDepth(v, world);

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
    out_motion = vec4(0.0);
    if (known && lensProject(v.prev_lens, lensPrevCamera(v), v.viewport.w / v.viewport.z, prev_pos,
                             before, prev_depth))
        out_motion = vec4((before - uv) * v.viewport.zw, 1.0, prev_depth);
}
