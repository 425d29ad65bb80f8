#version 460
#extension GL_GOOGLE_include_directive : require
#include "Common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 3) in vec2 in_uv0;
layout(location = 4) in vec2 in_uv1;

layout(location = 0) out vec2 out_uv0;
layout(location = 1) out vec2 out_uv1;

void main() {
    vec4 world = instances[draw.instance].world * vec4(in_position, 1.0);
    out_uv0 = in_uv0;
    out_uv1 = in_uv1;
    gl_Position = frame.shadow_view_proj * world;
}
