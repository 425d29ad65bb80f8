// The closest hit along a ray, `bool traceClosest(origin, tmin, dir, tmax, cull_mask, test,
// out RtHit)`, on whichever path the shader is built for (RtPath.glsl), keeping candidates by
// `test` (RtHit.glsl: ALPHA or PRIMARY, RtCandidate.glsl). By ray query: a candidate loop
// that confirms what the test keeps. By RT pipeline: one traceRayEXT with the RtHit payload
// (location 1; the shadow rays' is 0), hit group `test` of the SBT (the closest-hit shader
// RtClosest.rchit + the test's any-hit shader) and miss shader LANTERN_RT_HIT_MISS
// (RtClosest.rmiss). Needs `tlas`, Common.glsl and RtAlpha.glsl declared first.
#include "RtHit.glsl"
#include "RtCandidate.glsl"

#ifdef LANTERN_RT_PIPELINE
layout(location = 1) rayPayloadEXT RtHit rt_hit;

bool traceClosest(vec3 origin, float tmin, vec3 dir, float tmax, uint cull_mask, uint test,
                  out RtHit hit) {
    rt_hit.t = -1.0;
    uint flags = test == LANTERN_RT_HIT_PRIMARY ? gl_RayFlagsNoOpaqueEXT : gl_RayFlagsNoneEXT;
    traceRayEXT(tlas, flags, cull_mask, test, 0, LANTERN_RT_HIT_MISS, origin, tmin, dir, tmax, 1);
    hit = rt_hit;
    return hit.t >= 0.0;
}
#else
bool traceClosest(vec3 origin, float tmin, vec3 dir, float tmax, uint cull_mask, uint test,
                  out RtHit hit) {
    uint flags = test == LANTERN_RT_HIT_PRIMARY ? gl_RayFlagsNoOpaqueEXT : gl_RayFlagsNoneEXT;
    rayQueryEXT q;
    rayQueryInitializeEXT(q, tlas, flags, cull_mask, origin, tmin, dir, tmax);
    while (rayQueryProceedEXT(q)) {
        if (rayQueryGetIntersectionTypeEXT(q, false) != gl_RayQueryCandidateIntersectionTriangleEXT)
            continue;
        if (rtCandidateSolid(test, uint(rayQueryGetIntersectionInstanceCustomIndexEXT(q, false)),
                             uint(rayQueryGetIntersectionGeometryIndexEXT(q, false)),
                             uint(rayQueryGetIntersectionPrimitiveIndexEXT(q, false)),
                             rayQueryGetIntersectionBarycentricsEXT(q, false),
                             rayQueryGetIntersectionObjectToWorldEXT(q, false), dir))
            rayQueryConfirmIntersectionEXT(q);
    }
    hit.t = -1.0;
    if (rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT)
        return false;
    hit.t = rayQueryGetIntersectionTEXT(q, true);
    hit.table = uint(rayQueryGetIntersectionInstanceCustomIndexEXT(q, true)) +
                uint(rayQueryGetIntersectionGeometryIndexEXT(q, true));
    hit.primitive = uint(rayQueryGetIntersectionPrimitiveIndexEXT(q, true));
    hit.instance = uint(rayQueryGetIntersectionInstanceIdEXT(q, true));
    hit.bary = rayQueryGetIntersectionBarycentricsEXT(q, true);
    hit.o2w = rayQueryGetIntersectionObjectToWorldEXT(q, true);
    hit.w2o = rayQueryGetIntersectionWorldToObjectEXT(q, true);
    return true;
}
#endif
