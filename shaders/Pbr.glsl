// Cook-Torrance specular (GGX distribution, Smith-Schlick visibility,
// Fresnel-Schlick) plus Lambert diffuse, weighted so energy is conserved:
// the diffuse share is (1 - F) (1 - metallic).

float distributionGgx(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (kPi * d * d);
}

// Smith-Schlick with k = alpha / 2 (Karis 2013), folded with the 1/(4 NL NV) term.
float visibilitySmithSchlick(float n_dot_v, float n_dot_l, float alpha) {
    float k = alpha * 0.5;
    float gv = n_dot_v / (n_dot_v * (1.0 - k) + k);
    float gl = n_dot_l / (n_dot_l * (1.0 - k) + k);
    return gv * gl / max(4.0 * n_dot_v * n_dot_l, 1e-4);
}

vec3 fresnelSchlick(vec3 f0, float cos_theta) {
    if ((frame.counts.z & LANTERN_MUTATE_NO_FRESNEL) != 0u) return f0;
    return f0 + (1.0 - f0) * pow(1.0 - clamp(cos_theta, 0.0, 1.0), 5.0);
}

vec3 fresnelSchlickRoughness(vec3 f0, float cos_theta, float roughness) {
    if ((frame.counts.z & LANTERN_MUTATE_NO_FRESNEL) != 0u) return f0;
    return f0 + (max(vec3(1.0 - roughness), f0) - f0) * pow(1.0 - clamp(cos_theta, 0.0, 1.0), 5.0);
}

struct Surface {
    vec3 albedo;
    vec3 f0;
    float metallic;
    float roughness;  // perceptual
    vec3 n;
    vec3 v;
};

// Radiance reflected toward v from light arriving along l with irradiance e (n.l applied here).
vec3 shadeLight(Surface s, vec3 l, vec3 e) {
    float n_dot_l = dot(s.n, l);
    if (n_dot_l <= 0.0) return vec3(0.0);
    vec3 h = normalize(l + s.v);
    float n_dot_v = max(dot(s.n, s.v), 1e-4);
    float alpha = max(s.roughness * s.roughness, 0.002);
    vec3 f = fresnelSchlick(s.f0, dot(h, s.v));
    vec3 specular = f * distributionGgx(max(dot(s.n, h), 0.0), alpha) *
                    visibilitySmithSchlick(n_dot_v, n_dot_l, alpha);
    vec3 diffuse = (1.0 - f) * (1.0 - s.metallic) * s.albedo / kPi;
    return (diffuse + specular) * e * n_dot_l;
}

vec3 evalShIrradiance(vec3 n) {
    // Real SH basis order: 00, 1-1, 10, 11, 2-2, 2-1, 20, 21, 22 (coefficients carry
    // the band constants and the cosine convolution: see runtime/render/Ibl.h).
    vec4 c[9] = frame.irradiance_sh;
    vec3 r = c[0].rgb;
    r += c[1].rgb * n.y + c[2].rgb * n.z + c[3].rgb * n.x;
    r += c[4].rgb * (n.x * n.y) + c[5].rgb * (n.y * n.z) + c[6].rgb * (3.0 * n.z * n.z - 1.0);
    r += c[7].rgb * (n.x * n.z) + c[8].rgb * (n.x * n.x - n.y * n.y);
    return max(r, vec3(0.0));
}

// The ambient's Fresnel term (its diffuse share is (1 - f) (1 - metallic)).
vec3 ambientFresnel(Surface s) {
    return fresnelSchlickRoughness(s.f0, max(dot(s.n, s.v), 1e-4), s.roughness);
}

// The ambient's specular: pre-filtered radiance + split-sum BRDF LUT (no occlusion, no scale).
vec3 ambientSpecular(Surface s, vec3 f) {
    float n_dot_v = max(dot(s.n, s.v), 1e-4);
    vec3 r = reflect(-s.v, s.n);
    float lod = s.roughness * (frame.env_params.x - 1.0);
    vec3 prefiltered = textureLod(env_radiance, equirectUv(r), lod).rgb;
    vec2 lut = texture(brdf_lut, vec2(n_dot_v, s.roughness)).rg;
    return prefiltered * (f * lut.x + lut.y);
}

// Image-based ambient: SH irradiance for diffuse, pre-filtered radiance + split-sum
// BRDF LUT for specular.
vec3 shadeAmbient(Surface s, float occlusion) {
    vec3 f = ambientFresnel(s);
    vec3 diffuse = (1.0 - f) * (1.0 - s.metallic) * s.albedo * evalShIrradiance(s.n);
    return (diffuse + ambientSpecular(s, f)) * occlusion * frame.env_params.y;
}
