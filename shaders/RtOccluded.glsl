// A shadow ray by ray query, shared by the rt-shadows mask pass (RtShadowQuery.comp), the
// reference pass (Reference.comp) and ReSTIR (RestirCommon.glsl), so all see the same
// occluders. The first confirmed hit ends the ray: only whether the light is blocked
// matters. Opaque geometry
// (VK_GEOMETRY_OPAQUE_BIT_KHR) commits by itself; alpha-masked geometry comes back as a
// candidate, confirmed where the alpha test says solid (RtAlpha.glsl). Alpha-blended
// surfaces are not in the TLAS at all (RtScene.h). Needs GL_EXT_ray_query, RtAlpha.glsl and
// `tlas` declared first.
bool occluded(vec3 origin, vec3 dir, float tmax) {
    rayQueryEXT q;
    rayQueryInitializeEXT(q, tlas, gl_RayFlagsTerminateOnFirstHitEXT, LANTERN_RT_MASK_SHADOW,
                          origin, 0.0, dir, tmax);
    while (rayQueryProceedEXT(q)) {
        if (rayQueryGetIntersectionTypeEXT(q, false) != gl_RayQueryCandidateIntersectionTriangleEXT)
            continue;
        if (rtAlphaSolid(rayQueryGetIntersectionInstanceCustomIndexEXT(q, false),
                         rayQueryGetIntersectionGeometryIndexEXT(q, false),
                         rayQueryGetIntersectionPrimitiveIndexEXT(q, false),
                         rayQueryGetIntersectionBarycentricsEXT(q, false)))
            rayQueryConfirmIntersectionEXT(q);
    }
    return rayQueryGetIntersectionTypeEXT(q, true) != gl_RayQueryCommittedIntersectionNoneEXT;
}
