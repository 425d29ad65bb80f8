// The body of Forward.vert and GbufferMotion.vert (one source, two variants): the motion
// variant also hands the fragment shader the surface point's clip position in this and
// in the previous frame (Gbuffer.glsl's motionVector), and whether the previous one is known.
#include "Common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv0;
layout(location = 4) in vec2 in_uv1;
layout(location = 5) in vec4 in_color;

layout(location = 0) out vec3 out_world;
layout(location = 1) out vec3 out_normal;
layout(location = 2) out vec4 out_tangent;
layout(location = 3) out vec2 out_uv0;
layout(location = 4) out vec2 out_uv1;
layout(location = 5) out vec4 out_color;
layout(location = 6) flat out vec4 out_tint;
#ifdef LANTERN_GBUFFER_MOTION
layout(location = 7) out vec4 out_clip;
layout(location = 8) out vec4 out_prev_clip;
layout(location = 9) flat out uint out_history;
#endif

void main() {
    InstanceGpu inst = instances[draw.instance];
    vec4 world = inst.world * vec4(in_position, 1.0);
    out_world = world.xyz;
    out_normal = normalize(mat3(inst.normal_world) * in_normal);
    out_tangent = vec4(normalize(mat3(inst.world) * in_tangent.xyz), in_tangent.w);
    out_uv0 = in_uv0;
    out_uv1 = in_uv1;
    out_color = in_color;
    out_tint = inst.tint;
    gl_Position = views[draw.view].view_proj * world;
#ifdef LANTERN_GBUFFER_MOTION
    // Static instances never move; a dynamic one's previous matrix is last frame's, so it
    // is this view's previous one only if the view was drawn last frame too.
    const uint flags = views[draw.view].tiles.z;
    const mat4 prev_world = prev_worlds[draw.instance];
    const bool dynamic = draw.instance >= frame.counts.w;
    const bool known = (flags & LANTERN_VIEW_HISTORY) != 0u && prev_world[3][3] != 0.0 &&
                       (!dynamic || (flags & LANTERN_VIEW_HISTORY_LAST_FRAME) != 0u);
    out_clip = gl_Position;
    out_prev_clip = views[draw.view].prev_view_proj * (prev_world * vec4(in_position, 1.0));
    out_history = known ? 1u : 0u;
#endif
}
