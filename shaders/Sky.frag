#version 460
#extension GL_GOOGLE_include_directive : require
#include "Common.glsl"

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

void main() {
    ViewGpu v = views[draw.view];
    vec4 far_point = v.inv_view_proj * vec4(in_uv * 2.0 - 1.0, 1.0, 1.0);
    vec3 dir = normalize(far_point.xyz / far_point.w - v.camera_position.xyz);
    out_color = vec4(textureLod(env_radiance, equirectUv(dir), 0.0).rgb, 1.0);
}
