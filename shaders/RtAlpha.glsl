// The alpha test of a shadow ray's candidate hit on an alpha-masked triangle, shared by the
// ray-query pass (RtShadowQuery.comp, its candidate loop) and the RT pipeline's any-hit
// shader (RtShadow.rahit), so both paths let light through the same holes. The test is the
// shadow map's (AlphaCutout.frag): base colour factor alpha times the base colour
// texture's alpha against the material's cutoff; vertex colours and instance tints are
// not part of it there either. Opaque geometry never gets here (VK_GEOMETRY_OPAQUE_BIT_KHR).
// Needs Common.glsl first (materials, textures).
layout(set = 2, binding = 2, std430) readonly buffer RtGeometryBlock { RtGeometryGpu rt_geometries[]; };
layout(set = 2, binding = 3, std430) readonly buffer RtIndexBlock { uint rt_indices[]; };
layout(set = 2, binding = 4, std430) readonly buffer RtVertexBlock { float rt_vertex_floats[]; };

vec2 rtVertexUv(uint vertex, uint first) {
    uint at = vertex * uint(LANTERN_VERTEX_FLOATS) + first;
    return vec2(rt_vertex_floats[at], rt_vertex_floats[at + 1u]);
}

// `table_base`: the instance's custom index; `bary`: the hit's barycentrics of vertices 1, 2.
bool rtAlphaSolid(uint table_base, uint geometry, uint primitive, vec2 bary) {
    RtGeometryGpu g = rt_geometries[table_base + geometry];
    MaterialGpu m = materials[g.material];
    float alpha = m.base_color.a;
    if (m.texture_a.x >= 0) {
        uint uv_set = (m.texture_b.w & 1) != 0 ? uint(LANTERN_VERTEX_UV1) : uint(LANTERN_VERTEX_UV0);
        uint i = g.first_index + primitive * 3u;
        vec2 uv = rtVertexUv(rt_indices[i] + g.vertex_offset, uv_set) * (1.0 - bary.x - bary.y) +
                  rtVertexUv(rt_indices[i + 1u] + g.vertex_offset, uv_set) * bary.x +
                  rtVertexUv(rt_indices[i + 2u] + g.vertex_offset, uv_set) * bary.y;
        // Mip 0: rays have no derivatives (the shadow map's texels are about that fine).
        alpha *= textureLod(textures[nonuniformEXT(m.texture_a.x)], uv, 0.0).a;
    }
    float cutoff = m.texture_b.y == LANTERN_ALPHA_MASK ? m.emissive.a : 0.5;
    return alpha >= cutoff;
}
