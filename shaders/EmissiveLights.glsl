// Emissive triangles as lights (runtime/render/EmissiveTriangles.h), shared by restir-di
// (RestirCommon.glsl) and the reference (Reference.comp): a point on a triangle from two
// uniforms (uniform on its area), and what one point sends to a surface — unshadowed BRDF ·
// Le · cos_light / d² (the geometry term without the area, so a sample's weight is in area
// measure: a point's source pdf is its triangle's pick probability / area, and a sample
// reused at another pixel needs no Jacobian). One-sided (the front face, cross(e1, e2)) unless
// the material is double-sided. Needs Pbr.glsl.

// Barycentrics (of p1, p2) of a point uniform on the triangle's area.
vec2 uniformTriangleBary(float u1, float u2) {
    float su = sqrt(u1);
    return vec2(su * (1.0 - u2), su * u2);
}

vec3 trianglePoint(EmissiveTriangleGpu t, vec2 bary) {
    return t.p0_area.xyz + bary.x * t.e1.xyz + bary.y * t.e2.xyz;
}

// The light reflected toward s.v from the point `bary` of `t` at `world`, per unit area of t.
vec3 triangleContribution(Surface s, vec3 world, EmissiveTriangleGpu t, vec2 bary) {
    vec3 to_light = trianglePoint(t, bary) - world;
    float d2 = dot(to_light, to_light);
    if (d2 <= 1e-10) return vec3(0.0);
    vec3 l = to_light * inversesqrt(d2);
    float cos_light = -dot(normalize(cross(t.e1.xyz, t.e2.xyz)), l);
    if (t.emission.w > 0.5) cos_light = abs(cos_light);
    if (cos_light <= 0.0) return vec3(0.0);
    return shadeLight(s, l, t.emission.rgb * (cos_light / d2));
}

// A shadow ray toward a point on an emitter stops this much short of it, so it does not hit
// the emitter itself (relative, as the point may be metres away).
float emitterRayLength(float d) { return d * (1.0 - 1e-3) - 1e-3; }
