// Animated water: a sum of travelling sine waves perturbs the normal; the surface
// reflects the sky (and the sun) by Fresnel and lets the pool floor show through the
// rest, tinted by the water's colour. Needs Common.glsl and Pbr.glsl first.

vec3 waterNormal(vec2 p, float t) {
    const vec4 waves[4] = vec4[4](vec4(0.8, 0.6, 1.7, 1.1), vec4(-0.5, 0.9, 2.9, 1.6),
                                  vec4(0.2, -1.0, 4.3, 2.3), vec4(-0.9, -0.3, 6.1, 2.9));
    vec2 slope = vec2(0.0);
    for (int i = 0; i < 4; ++i) {
        vec2 dir = normalize(waves[i].xy);
        float k = waves[i].z;
        float amplitude = 0.012 / (1.0 + float(i));
        slope += dir * amplitude * k * cos(dot(dir, p) * k + t * waves[i].w);
    }
    return normalize(vec3(-slope.x, 1.0, -slope.y));
}

vec4 shadeWater(MaterialGpu m, vec3 world, float sun_visibility) {
    vec3 n = waterNormal(world.xz, frame.env_params.w);
    vec3 v = normalize(views[draw.view].camera_position.xyz - world);
    float n_dot_v = max(dot(n, v), 1e-3);
    float f = fresnelSchlick(vec3(0.02), n_dot_v).r;
    vec3 sky = textureLod(env_radiance, equirectUv(reflect(-v, n)), 0.0).rgb * frame.env_params.y;
    Surface s;
    s.albedo = vec3(0.0);
    s.metallic = 0.0;
    s.roughness = 0.06;
    s.f0 = vec3(0.02);
    s.n = n;
    s.v = v;
    vec3 glints = shadeLight(s, frame.sun_direction.xyz, frame.sun_radiance.rgb) * sun_visibility;
    glints += pointLights(s, world, vec3(1.0), gl_FragCoord.xy);
    // Blend so that result = reflection * F + (1 - F) * (murk * colour + (1 - murk) * floor).
    float murk = m.base_color.a;
    float alpha = f + (1.0 - f) * murk;
    vec3 colour = sky * f + glints + (1.0 - f) * murk * m.base_color.rgb;
    return vec4(colour / max(alpha, 1e-3), alpha);
}
