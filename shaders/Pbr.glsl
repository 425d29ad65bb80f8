// Cook-Torrance specular (GGX distribution, Smith-Schlick visibility,
// Fresnel-Schlick) plus Lambert diffuse, weighted so energy is conserved:
// the diffuse share is (1 - F) (1 - metallic).

// GGX distribution times Smith-Schlick visibility (k = alpha / 2, Karis 2013) folded
// with the 1/(4 NL NV) term: a2 / (pi d^2) * NV / G(NV) * NL / G(NL) / max(4 NV NL, 1e-4),
// as one divide (a CPU device pays per divide, and this runs per light per pixel).
float specularGgxSmith(float n_dot_h, float n_dot_v, float n_dot_l, float alpha) {
    const float a2 = alpha * alpha;
    const float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    const float k = alpha * 0.5;
    const float g = (n_dot_v * (1.0 - k) + k) * (n_dot_l * (1.0 - k) + k);
    const float nvl = n_dot_v * n_dot_l;
    return a2 * nvl / (kPi * d * d * g * max(4.0 * nvl, 1e-4));
}

// (1 - cos)^5 by multiplies: pow() is exp2(log2()) on llvmpipe, and this runs per light
// per pixel (the sun, every point light of the cluster, the ambient).
float schlickWeight(float cos_theta) {
    const float m = 1.0 - clamp(cos_theta, 0.0, 1.0);
    const float m2 = m * m;
    return m2 * m2 * m;
}

vec3 fresnelSchlick(vec3 f0, float cos_theta) {
    if ((frame.counts.z & LANTERN_MUTATE_NO_FRESNEL) != 0u) return f0;
    return f0 + (1.0 - f0) * schlickWeight(cos_theta);
}

vec3 fresnelSchlickRoughness(vec3 f0, float cos_theta, float roughness) {
    if ((frame.counts.z & LANTERN_MUTATE_NO_FRESNEL) != 0u) return f0;
    return f0 + (max(vec3(1.0 - roughness), f0) - f0) * schlickWeight(cos_theta);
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
    vec3 specular = f * specularGgxSmith(max(dot(s.n, h), 0.0), n_dot_v, n_dot_l, alpha);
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
