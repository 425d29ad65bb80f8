#version 460
#extension GL_GOOGLE_include_directive : require
// Ray-traced primary visibility by ray query (runtime/render/RtGbufferPass.h): one full-screen
// triangle per view whose fragments trace their camera rays (RtGbuffer.glsl) and write the
// raster G-buffer's targets themselves. A fragment shader rather than compute: the targets
// stay colour / depth attachments (D32 depth and the sRGB albedo cannot be storage images) and
// every reader and barrier stays the raster's.
#include "RtPath.glsl"
#define LANTERN_TEXTURE_GRADIENTS
#include "RtGbuffer.glsl"

layout(location = 0) out vec4 out_hdr;
layout(location = 1) out vec4 out_albedo;
layout(location = 2) out vec4 out_normals;
layout(location = 3) out vec4 out_material;
layout(location = 4) out vec4 out_motion;

void main() {
    RtGbufferTexel o = rtGbufferTexel(views[draw.view], gl_FragCoord.xy);
    out_hdr = o.hdr;
    out_albedo = o.albedo;
    out_normals = o.normals;
    out_material = o.material;
    out_motion = o.motion;
    gl_FragDepth = o.depth;
}
