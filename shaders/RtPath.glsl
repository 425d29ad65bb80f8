// The ray path of a pass that is built both ways from one source (shaders/CMakeLists.txt's
// LANTERN_RT_PIPELINE_PASSES): as the .comp it is, tracing by ray query, and once more as a
// ray generation shader with LANTERN_RT_PIPELINE defined, tracing by traceRayEXT for
// devices with RT pipelines but no ray query (the H100's driver). Included before anything
// else (it names the extension); the pass then declares its compute group size only
// #ifndef LANTERN_RT_PIPELINE, takes its pixel from LANTERN_PIXEL_ID, its shadow ray from
// RtVisibility.glsl and its closest hits from RtClosest.glsl. Everything between (sampling,
// shading) is the same code on both.
#ifdef LANTERN_RT_PIPELINE
#extension GL_EXT_ray_tracing : require
#define LANTERN_PIXEL_ID ivec2(gl_LaunchIDEXT.xy)
#else
#extension GL_EXT_ray_query : require
#define LANTERN_PIXEL_ID ivec2(gl_GlobalInvocationID.xy)
#endif
