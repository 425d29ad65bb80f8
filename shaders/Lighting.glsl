// Direct light at a surface point, shared by the deferred lighting pass and the forward
// pass of blended surfaces: the sun through its 4-tap bilinear PCF shadow map and the clustered
// point/spot lights of the pixel's cluster. Needs Common.glsl and Pbr.glsl first; uses
// the pixel's centre (the cluster's tile) and draw.view.

float sunShadow(vec3 world, vec3 n) {
    // Normal offset by a shadow texel keeps acne away without peter-panning.
    vec3 p = world + n * frame.sun_direction.w * 1.5;
    vec4 clip = frame.shadow_view_proj * vec4(p, 1.0);
    vec3 ndc = clip.xyz / clip.w;
    vec2 uv = ndc.xy * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || ndc.z > 1.0) return 1.0;
    float ref = ndc.z - frame.env_params.z;
    vec2 texel = 1.0 / vec2(textureSize(shadow_map, 0));
    // Four bilinear compares one texel off centre cover the 4x4 texels that nine taps
    // on the texel grid did, at under half the samples (a CPU device pays per sample).
    float lit = texture(shadow_map, vec3(uv + vec2(-1.0, -1.0) * texel, ref));
    lit += texture(shadow_map, vec3(uv + vec2(1.0, -1.0) * texel, ref));
    lit += texture(shadow_map, vec3(uv + vec2(-1.0, 1.0) * texel, ref));
    lit += texture(shadow_map, vec3(uv + vec2(1.0, 1.0) * texel, ref));
    return lit * 0.25;
}

// The cluster of pixel `frag` (gl_FragCoord.xy or a compute / ray generation shader's pixel
// centre): its screen tile and the depth slice of its view distance (same formula as
// LightClusters.cpp's clusterSlice).
uint clusterAt(ViewGpu v, vec2 frag, vec3 world) {
    uvec2 tile = min(uvec2(frag - v.viewport.xy) / uint(LANTERN_TILE_SIZE), v.tiles.xy - 1u);
    float depth = -(v.view[0][2] * world.x + v.view[1][2] * world.y + v.view[2][2] * world.z + v.view[3][2]);
    uint slice = 0u;
    if (depth >= LANTERN_CLUSTER_NEAR) {
        const float scale = float(LANTERN_CLUSTER_SLICES - 2) / log2(LANTERN_CLUSTER_FAR / LANTERN_CLUSTER_NEAR);
        slice = min(1u + uint(log2(depth / LANTERN_CLUSTER_NEAR) * scale), uint(LANTERN_CLUSTER_SLICES - 1));
    }
    return v.tiles.w + (slice * v.tiles.y + tile.y) * v.tiles.x + tile.x;
}

#ifndef LANTERN_RT_SHADER  // the shadow ray passes take the cluster lookup alone
// `shadows`: the ray-traced visibility of the first LANTERN_RT_SHADOW_LIGHTS lights of
// the cluster that reach the pixel (RtShadow.glsl's rule), in order; 1 past them and
// without the rt-shadows tier.
// `frag`: the pixel's centre in the view (gl_FragCoord.xy in a fragment shader).
vec3 pointLights(Surface s, vec3 world, vec3 shadows, vec2 frag) {
    ViewGpu v = views[draw.view];
    uint cluster = clusterAt(v, frag, world);
    uint first = clusters[cluster * 2u];
    uint count = clusters[cluster * 2u + 1u];
    vec3 sum = vec3(0.0);
    uint reached = 0u;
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
        if (reached < uint(LANTERN_RT_SHADOW_LIGHTS)) atten *= shadows[reached];
        ++reached;
        if (int(light.direction_type.w) == LANTERN_LIGHT_SPOT) {
            float cd = dot(light.direction_type.xyz, -l);
            float t = clamp((cd - light.cone.x) * light.cone.y, 0.0, 1.0);
            atten *= t * t;
        }
        sum += shadeLight(s, l, light.color_intensity.rgb * light.color_intensity.w * atten);
    }
    return sum;
}
#endif
