#version 460
// Ray-traced primary visibility by RT pipeline (runtime/render/RtGbufferPass.h): inside the
// view's G-buffer rendering pass, one full-screen triangle copies what RtGbuffer.rgen stored
// into the G-buffer's five colour targets and its depth, so every later reader sees the
// targets, layouts and barriers of the raster and of the ray-query path.
layout(set = 2, binding = 6, rgba16f) uniform readonly image2D rt_hdr;
layout(set = 2, binding = 7, rgba32f) uniform readonly image2D rt_albedo;
layout(set = 2, binding = 8, rgba16f) uniform readonly image2D rt_normals;
layout(set = 2, binding = 9, rgba8) uniform readonly image2D rt_material;
layout(set = 2, binding = 10, rgba16f) uniform readonly image2D rt_motion;
layout(set = 2, binding = 11, r32f) uniform readonly image2D rt_depth;

layout(location = 0) out vec4 out_hdr;
layout(location = 1) out vec4 out_albedo;
layout(location = 2) out vec4 out_normals;
layout(location = 3) out vec4 out_material;
layout(location = 4) out vec4 out_motion;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    out_hdr = imageLoad(rt_hdr, p);
    out_albedo = imageLoad(rt_albedo, p);
    out_normals = imageLoad(rt_normals, p);
    out_material = imageLoad(rt_material, p);
    out_motion = imageLoad(rt_motion, p);
    gl_FragDepth = imageLoad(rt_depth, p).r;
}
