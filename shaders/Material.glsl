// The glTF metallic-roughness material at one fragment: all five maps with their
// factors and UV sets, the normal map in the interpolated tangent frame. Shared by the
// G-buffer pass and the forward pass of blended surfaces, so both see the same surface.
// Needs Common.glsl first.

struct MaterialSample {
    vec3 albedo;
    float alpha;
    float metallic;
    float roughness;
    float occlusion;
    vec3 n;         // shading normal (normal-mapped, facing the viewer for double-sided)
    vec3 emissive;  // radiance
};

MaterialSample evalMaterial(MaterialGpu m, vec3 normal, vec4 tangent, vec2 uv0, vec2 uv1,
                            vec4 color, vec4 tint, bool front_facing) {
    MaterialSample r;
    int uv_bits = m.texture_b.w;
    vec4 base = m.base_color * color * tint;
    if (m.texture_a.x >= 0) base *= sampleMaterialTexture(0, m.texture_a.x, uv0, uv1, uv_bits);
    if (m.texture_b.y == LANTERN_ALPHA_OPAQUE) base.a = 1.0;
    r.albedo = base.rgb;
    r.alpha = base.a;

    float metallic = m.params.x;
    float roughness = m.params.y;
    vec4 mr = vec4(1.0);
    if (m.texture_a.y >= 0) {
        mr = sampleMaterialTexture(1, m.texture_a.y, uv0, uv1, uv_bits);
        roughness *= mr.g;
        metallic *= mr.b;
    }
    r.roughness = clamp(roughness, 0.03, 1.0);
    r.metallic = clamp(metallic, 0.0, 1.0);

    vec3 n = normalize(normal);
    bool flip = m.texture_b.z != 0 && !front_facing;
    if (flip) n = -n;
    if (m.texture_a.z >= 0 && (frame.counts.z & LANTERN_MUTATE_NO_NORMAL_MAP) == 0u) {
        vec3 t = normalize(tangent.xyz - n * dot(n, tangent.xyz));
        vec3 b = cross(n, t) * tangent.w;
        if (flip) b = -b;
        vec3 tn = sampleMaterialTexture(2, m.texture_a.z, uv0, uv1, uv_bits).xyz * 2.0 - 1.0;
        tn.xy *= m.params.z;
        n = normalize(mat3(t, b, n) * tn);
    }
    r.n = n;
    r.occlusion = 1.0;
    if (m.texture_a.w >= 0) {
        // Occlusion in the metallic-roughness map's red (glTF's ORM packing, also what
        // SceneGpu packs separate maps into): the same slot and UV set reuse that fetch.
        const bool packed = m.texture_a.w == m.texture_a.y && ((uv_bits >> 1) & 1) == ((uv_bits >> 3) & 1);
        float ao = packed ? mr.r : sampleMaterialTexture(3, m.texture_a.w, uv0, uv1, uv_bits).r;
        r.occlusion = 1.0 + m.params.w * (ao - 1.0);
    }
    r.emissive = m.emissive.rgb * tint.rgb;
    if (m.texture_b.x >= 0) r.emissive *= sampleMaterialTexture(4, m.texture_b.x, uv0, uv1, uv_bits).rgb;
    return r;
}

Surface surfaceOf(MaterialSample ms, vec3 v) {
    Surface s;
    s.albedo = ms.albedo;
    s.metallic = ms.metallic;
    s.roughness = ms.roughness;
    s.f0 = mix(vec3(0.04), ms.albedo, ms.metallic);
    s.n = ms.n;
    s.v = v;
    return s;
}
