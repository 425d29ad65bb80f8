// Whether a closest-hit ray keeps a candidate triangle (RtHit.glsl's tests): the ray-query
// loop of RtClosest.glsl and the RT pipeline's any-hit shaders (RtShadow.rahit for ALPHA,
// RtPrimary.rahit for PRIMARY) call this one function, so both paths see the same surfaces.
// Needs Common.glsl, RtAlpha.glsl and RtHit.glsl first.
vec3 rtVertexPosition(uint vertex) {
    uint at = vertex * uint(LANTERN_VERTEX_FLOATS);
    return vec3(rt_vertex_floats[at], rt_vertex_floats[at + 1u], rt_vertex_floats[at + 2u]);
}

// Front facing as the rasterizer decides it: counter-clockwise (glTF) seen from the eye, i.e.
// the world-space winding of the transformed triangle faces the ray's origin.
bool rtFrontFacing(uint table, uint primitive, mat4x3 o2w, vec3 dir) {
    RtGeometryGpu g = rt_geometries[table];
    uint i = g.first_index + primitive * 3u;
    vec3 p0 = o2w * vec4(rtVertexPosition(rt_indices[i] + g.vertex_offset), 1.0);
    vec3 p1 = o2w * vec4(rtVertexPosition(rt_indices[i + 1u] + g.vertex_offset), 1.0);
    vec3 p2 = o2w * vec4(rtVertexPosition(rt_indices[i + 2u] + g.vertex_offset), 1.0);
    return dot(cross(p1 - p0, p2 - p0), dir) < 0.0;
}

// `base`: the instance's custom index; `bary`: the candidate's barycentrics of vertices 1, 2.
bool rtCandidateSolid(uint test, uint base, uint geometry, uint primitive, vec2 bary, mat4x3 o2w,
                      vec3 dir) {
    // ALPHA rays see only non-opaque (masked) geometry here: the rest commits by itself.
    if (test == LANTERN_RT_HIT_ALPHA) return rtAlphaSolid(base, geometry, primitive, bary);
    MaterialGpu m = materials[rt_geometries[base + geometry].material];
    if (m.texture_b.z == 0 && !rtFrontFacing(base + geometry, primitive, o2w, dir)) return false;
    return m.texture_b.y != LANTERN_ALPHA_MASK || rtAlphaSolid(base, geometry, primitive, bary);
}
