#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_tracing : require
// Closest-hit rays by RT pipeline (RtClosest.glsl): miss shader LANTERN_RT_HIT_MISS; nothing hit.
#include "RtHit.glsl"

layout(location = 1) rayPayloadInEXT RtHit rt_hit;

void main() {
    rt_hit.t = -1.0;
}
