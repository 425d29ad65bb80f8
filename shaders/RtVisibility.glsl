// The shadow ray `bool occluded(vec3 origin, vec3 dir, float tmax)` of whichever path the
// shader is built for (RtPath.glsl): by ray query, RtOccluded.glsl (its candidate loop
// alpha-tests masked geometry); by RT pipeline, one traceRayEXT whose only shaders are the
// miss shader RtShadow.rmiss (sets the payload: nothing blocked) and the hit group's
// any-hit shader RtShadow.rahit (the same alpha test, RtAlpha.glsl). Both end the ray at the
// first accepted hit and see the same occluders. Needs `tlas` declared first, and, for
// the query path, RtAlpha.glsl.
#ifdef LANTERN_RT_PIPELINE
layout(location = 0) rayPayloadEXT uint rt_unblocked;

// No closest-hit shader runs; no gl_RayFlagsOpaqueEXT: alpha-masked geometry is non-opaque
// so the any-hit shader alpha-tests it, opaque geometry carries VK_GEOMETRY_OPAQUE_BIT_KHR.
bool occluded(vec3 origin, vec3 dir, float tmax) {
    rt_unblocked = 0u;
    traceRayEXT(tlas, gl_RayFlagsTerminateOnFirstHitEXT | gl_RayFlagsSkipClosestHitShaderEXT,
                LANTERN_RT_MASK_SHADOW, 0, 0, 0, origin, 0.0, dir, tmax, 0);
    return rt_unblocked == 0u;
}
#else
#include "RtOccluded.glsl"
#endif
