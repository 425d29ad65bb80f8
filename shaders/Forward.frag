#version 460
#extension GL_GOOGLE_include_directive : require
#include "Common.glsl"
#include "Pbr.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv0;
layout(location = 4) in vec2 in_uv1;
layout(location = 5) in vec4 in_color;
layout(location = 6) flat in vec4 in_tint;

layout(location = 0) out vec4 out_color;

float sunShadow(vec3 world, vec3 n) {
    // Normal offset by a shadow texel keeps acne away without peter-panning.
    vec3 p = world + n * frame.sun_direction.w * 1.5;
    vec4 clip = frame.shadow_view_proj * vec4(p, 1.0);
    vec3 ndc = clip.xyz / clip.w;
    vec2 uv = ndc.xy * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || ndc.z > 1.0) return 1.0;
    float ref = ndc.z - frame.env_params.z;
    vec2 texel = 1.0 / vec2(textureSize(shadow_map, 0));
    float lit = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) lit += texture(shadow_map, vec3(uv + vec2(x, y) * texel, ref));
    }
    return lit / 9.0;
}

// The cluster of this pixel: its screen tile and the depth slice of its view distance
// (same formula as LightClusters.cpp's clusterSlice).
uint clusterOf(ViewGpu v, vec3 world) {
    uvec2 tile = min(uvec2(gl_FragCoord.xy - v.viewport.xy) / uint(LANTERN_TILE_SIZE), v.tiles.xy - 1u);
    float depth = -(v.view[0][2] * world.x + v.view[1][2] * world.y + v.view[2][2] * world.z + v.view[3][2]);
    uint slice = 0u;
    if (depth >= LANTERN_CLUSTER_NEAR) {
        const float scale = float(LANTERN_CLUSTER_SLICES - 2) / log2(LANTERN_CLUSTER_FAR / LANTERN_CLUSTER_NEAR);
        slice = min(1u + uint(log2(depth / LANTERN_CLUSTER_NEAR) * scale), uint(LANTERN_CLUSTER_SLICES - 1));
    }
    return v.tiles.w + (slice * v.tiles.y + tile.y) * v.tiles.x + tile.x;
}

vec3 pointLights(Surface s, vec3 world) {
    ViewGpu v = views[draw.view];
    uint cluster = clusterOf(v, world);
    uint first = clusters[cluster * 2u];
    uint count = clusters[cluster * 2u + 1u];
    vec3 sum = vec3(0.0);
    for (uint i = 0; i < count; ++i) {
        LightGpu light = lights[clusters[first + i]];
        vec3 to_light = light.position_range.xyz - world;
        float d2 = max(dot(to_light, to_light), 1e-4);
        vec3 l = to_light * inversesqrt(d2);
        // Inverse square with a smooth window to zero at the range (UE4 style).
        float ratio = d2 / (light.position_range.w * light.position_range.w);
        if (ratio >= 1.0) continue;  // clusters are conservative: some lights miss the pixel
        float window = clamp(1.0 - ratio * ratio, 0.0, 1.0);
        float atten = window * window / d2;
        if (int(light.direction_type.w) == LANTERN_LIGHT_SPOT) {
            float cd = dot(light.direction_type.xyz, -l);
            float t = clamp((cd - light.cone.x) * light.cone.y, 0.0, 1.0);
            atten *= t * t;
        }
        sum += shadeLight(s, l, light.color_intensity.rgb * light.color_intensity.w * atten);
    }
    return sum;
}

#include "Water.glsl"

void main() {
    MaterialGpu m = materials[draw.material];
    if (int(m.surface.x) == LANTERN_SURFACE_WATER) {
        out_color = shadeWater(m, in_world, sunShadow(in_world, vec3(0.0, 1.0, 0.0)));
        return;
    }
    int uv_bits = m.texture_b.w;
    vec4 base = m.base_color * in_color * in_tint;
    if (m.texture_a.x >= 0) base *= sampleMaterialTexture(0, m.texture_a.x, in_uv0, in_uv1, uv_bits);
    // No discard for alpha-masked texels: the depth pre-pass cut them and the EQUAL depth
    // test rejects them here, so this shader keeps the rasterizer's early depth tests.
    if (m.texture_b.y == LANTERN_ALPHA_OPAQUE) base.a = 1.0;

    float metallic = m.params.x;
    float roughness = m.params.y;
    if (m.texture_a.y >= 0) {
        vec4 mr = sampleMaterialTexture(1, m.texture_a.y, in_uv0, in_uv1, uv_bits);
        roughness *= mr.g;
        metallic *= mr.b;
    }
    roughness = clamp(roughness, 0.03, 1.0);
    metallic = clamp(metallic, 0.0, 1.0);

    vec3 n = normalize(in_normal);
    if (m.texture_b.z != 0 && !gl_FrontFacing) n = -n;
    if (m.texture_a.z >= 0 && (frame.counts.z & LANTERN_MUTATE_NO_NORMAL_MAP) == 0u) {
        vec3 t = normalize(in_tangent.xyz - n * dot(n, in_tangent.xyz));
        vec3 b = cross(n, t) * in_tangent.w;
        if (m.texture_b.z != 0 && !gl_FrontFacing) b = -b;
        vec3 tn = sampleMaterialTexture(2, m.texture_a.z, in_uv0, in_uv1, uv_bits).xyz * 2.0 - 1.0;
        tn.xy *= m.params.z;
        n = normalize(mat3(t, b, n) * tn);
    }
    float occlusion = 1.0;
    if (m.texture_a.w >= 0) {
        float ao = sampleMaterialTexture(3, m.texture_a.w, in_uv0, in_uv1, uv_bits).r;
        occlusion = 1.0 + m.params.w * (ao - 1.0);
    }
    vec3 emissive = m.emissive.rgb * in_tint.rgb;
    if (m.texture_b.x >= 0) emissive *= sampleMaterialTexture(4, m.texture_b.x, in_uv0, in_uv1, uv_bits).rgb;

    Surface s;
    s.albedo = base.rgb;
    s.metallic = metallic;
    s.roughness = roughness;
    s.f0 = mix(vec3(0.04), base.rgb, metallic);
    s.n = n;
    s.v = normalize(views[draw.view].camera_position.xyz - in_world);

    vec3 color = shadeAmbient(s, occlusion);
    vec3 l_sun = frame.sun_direction.xyz;
    color += shadeLight(s, l_sun, frame.sun_radiance.rgb) * sunShadow(in_world, normalize(in_normal));
    color += pointLights(s, in_world);
    color += emissive;
    if (m.surface.y > 0.0 && m.texture_b.y == LANTERN_ALPHA_BLEND) {
        // Transmission without a refraction pass: see through in proportion to the
        // factor, but keep reflections where Fresnel says the surface is a mirror.
        float f = fresnelSchlick(vec3(0.04), dot(s.n, s.v)).r;
        base.a = clamp(base.a * (1.0 - 0.8 * m.surface.y) + f, 0.0, 1.0);
    }
    out_color = vec4(color, base.a);
}
