#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_tracing : require
// Closest-hit rays by RT pipeline (RtClosest.glsl): the closest-hit shader of the SBT's hit
// groups LANTERN_RT_HIT_ALPHA and _PRIMARY; the hit, as a ray query would report it.
#include "RtHit.glsl"

layout(location = 1) rayPayloadInEXT RtHit rt_hit;
hitAttributeEXT vec2 bary;

void main() {
    rt_hit.t = gl_HitTEXT;
    rt_hit.table = uint(gl_InstanceCustomIndexEXT) + uint(gl_GeometryIndexEXT);
    rt_hit.primitive = uint(gl_PrimitiveID);
    rt_hit.instance = uint(gl_InstanceID);
    rt_hit.bary = bary;
    rt_hit.o2w = gl_ObjectToWorldEXT;
    rt_hit.w2o = gl_WorldToObjectEXT;
}
