#version 460
#extension GL_GOOGLE_include_directive : require
#include "Common.glsl"
#include "Pbr.glsl"
#include "Lighting.glsl"
#include "Material.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv0;
layout(location = 4) in vec2 in_uv1;
layout(location = 5) in vec4 in_color;
layout(location = 6) flat in vec4 in_tint;

layout(location = 0) out vec4 out_color;

#include "Water.glsl"

// Blended surfaces (water, glass) only: opaque and masked ones go through the G-buffer
// and the deferred lighting pass.
void main() {
    MaterialGpu m = materials[draw.material];
    if (int(m.surface.x) == LANTERN_SURFACE_WATER) {
        out_color = shadeWater(m, in_world, sunShadow(in_world, vec3(0.0, 1.0, 0.0)));
        return;
    }
    MaterialSample ms = evalMaterial(m, in_normal, in_tangent, in_uv0, in_uv1, in_color, in_tint,
                                     gl_FrontFacing);
    Surface s = surfaceOf(ms, normalize(views[draw.view].camera_position.xyz - in_world));
    vec3 color = shadeAmbient(s, ms.occlusion);
    color += shadeLight(s, frame.sun_direction.xyz, frame.sun_radiance.rgb) *
             sunShadow(in_world, normalize(in_normal));
    color += pointLights(s, in_world, vec3(1.0), gl_FragCoord.xy);
    color += ms.emissive;
    float alpha = ms.alpha;
    if (m.surface.y > 0.0 && m.texture_b.y == LANTERN_ALPHA_BLEND) {
        // Transmission without a refraction pass: see through in proportion to the
        // factor, but keep reflections where Fresnel says the surface is a mirror.
        float f = fresnelSchlick(vec3(0.04), dot(s.n, s.v)).r;
        alpha = clamp(alpha * (1.0 - 0.8 * m.surface.y) + f, 0.0, 1.0);
    }
    out_color = vec4(color, alpha);
}
