#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_query : require
// rt-shadows by ray query: one invocation per pixel of one view writes its shadow mask.
#define LANTERN_RT_SHADER
#include "Common.glsl"
#include "Pbr.glsl"
#include "Lighting.glsl"
#include "Gbuffer.glsl"
#include "RtAlpha.glsl"

layout(local_size_x = LANTERN_RT_GROUP, local_size_y = LANTERN_RT_GROUP) in;
layout(set = 2, binding = 0) uniform accelerationStructureEXT tlas;

// The first confirmed hit ends the ray: only whether the light is blocked matters. Opaque
// geometry (VK_GEOMETRY_OPAQUE_BIT_KHR) commits by itself; alpha-masked geometry comes back
// as a candidate, confirmed where the alpha test says solid (RtAlpha.glsl). Alpha-blended
// surfaces are not in the TLAS at all (RtScene.h).
bool occluded(vec3 origin, vec3 dir, float tmax) {
    rayQueryEXT q;
    rayQueryInitializeEXT(q, tlas, gl_RayFlagsTerminateOnFirstHitEXT, 0xFF, origin, 0.0, dir,
                          tmax);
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

#include "RtShadow.glsl"

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ViewGpu v = views[draw.view];
    if (p.x >= int(v.viewport.z) || p.y >= int(v.viewport.w)) return;
    imageStore(shadow_masks[draw.view], p, shadowMask(draw.view, p));
}
