#version 460
#extension GL_GOOGLE_include_directive : require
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
}
