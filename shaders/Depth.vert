#version 460
#extension GL_GOOGLE_include_directive : require
#include "Common.glsl"

// The view depth pre-pass. gl_Position is computed by the same expression as in
// Forward.vert and declared invariant in both, so the shading pass's EQUAL depth test
// matches exactly the fragments this pass kept.
layout(location = 0) in vec3 in_position;
layout(location = 3) in vec2 in_uv0;
layout(location = 4) in vec2 in_uv1;

layout(location = 0) out vec2 out_uv0;
layout(location = 1) out vec2 out_uv1;

invariant gl_Position;

void main() {
    InstanceGpu inst = instances[draw.instance];
    vec4 world = inst.world * vec4(in_position, 1.0);
    out_uv0 = in_uv0;
    out_uv1 = in_uv1;
    gl_Position = views[draw.view].view_proj * world;
}
