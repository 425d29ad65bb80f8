// The body of Gbuffer.frag and GbufferMasked.frag, and of their motion-vector variants
// GbufferMotion.frag and GbufferMaskedMotion.frag (one source, four variants).
#include "Common.glsl"
#include "Pbr.glsl"
#include "Material.glsl"
#include "Gbuffer.glsl"

// Opaque and alpha-masked surfaces into the G-buffer. Only the masked variant
// (GbufferMasked.frag) may discard: a shader that can discard loses the rasterizer's
// early depth test, so opaque draws, front to back, keep it.
layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv0;
layout(location = 4) in vec2 in_uv1;
layout(location = 5) in vec4 in_color;
layout(location = 6) flat in vec4 in_tint;
#ifdef LANTERN_GBUFFER_MOTION
layout(location = 7) in vec4 in_clip;
layout(location = 8) in vec4 in_prev_clip;
layout(location = 9) flat in uint in_history;
#endif

layout(location = 0) out vec4 out_hdr;
layout(location = 1) out vec4 out_albedo;
layout(location = 2) out vec4 out_normals;
layout(location = 3) out vec4 out_material;
#ifdef LANTERN_GBUFFER_MOTION
layout(location = 4) out vec4 out_motion;
#endif

void main() {
    MaterialGpu m = materials[draw.material];
    MaterialSample ms = evalMaterial(m, in_normal, in_tangent, in_uv0, in_uv1, in_color, in_tint,
                                     gl_FrontFacing);
#ifdef LANTERN_GBUFFER_MASKED
    if (ms.alpha < m.emissive.a) discard;
#endif
    out_hdr = vec4(ms.emissive, 1.0);
    out_albedo = vec4(ms.albedo, 1.0);
    out_normals = vec4(octEncode(ms.n), octEncode(normalize(in_normal)));
    out_material = vec4(ms.metallic, ms.roughness, ms.occlusion, 0.0);
#ifdef LANTERN_GBUFFER_MOTION
    out_motion = motionVector(in_clip, in_prev_clip, in_history != 0u, views[draw.view].viewport.zw);
#endif
}
