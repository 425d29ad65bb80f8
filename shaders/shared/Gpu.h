// Gpu.h: every struct the CPU hands the GPU, one definition for C++ and GLSL.
// Contract: std430/std140-safe layout (vec4-aligned members only, no vec3 arrays);
// each struct has a static_assert on its size on the C++ side, so a change here that
// would break the shaders' view of memory fails to compile.
#ifndef LANTERN_SHADERS_SHARED_GPU_H
#define LANTERN_SHADERS_SHARED_GPU_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace lantern::gpu {
using vec2 = glm::vec2;
using vec4 = glm::vec4;
using ivec4 = glm::ivec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
using uint = uint32_t;
#define LANTERN_GPU_SIZE(type, bytes) static_assert(sizeof(type) == (bytes), #type " layout")
#else
#define LANTERN_GPU_SIZE(type, bytes)
#endif

// Limits shared by both sides.
#define LANTERN_MAX_VIEWS 8
#define LANTERN_TILE_SIZE 32
// Clustered lights (runtime/render/LightClusters.h): depth slices per screen tile; slice
// 0 is [0, NEAR) metres, slices 1 .. SLICES-2 are log-spaced in [NEAR, FAR), the last
// one is everything beyond.
#define LANTERN_CLUSTER_SLICES 24
#define LANTERN_CLUSTER_NEAR 1.0
#define LANTERN_CLUSTER_FAR 160.0
#define LANTERN_MAX_TEXTURES 1024
#define LANTERN_HUD_CHARS 64  // per view, one character per uint in the HUD buffer

// rt-shadows: point lights per pixel that get a shadow ray (the first ones of the pixel's
// cluster list, brightest first, whose range reaches it), and the flag the deferred
// lighting pass gets in DrawPush.pad when the shadow mask replaces the shadow map.
#define LANTERN_RT_SHADOW_LIGHTS 3
#define LANTERN_LIGHTING_RT_SHADOWS 1u
// The shadow mask pass's flag (DrawPush.pad): the sun's ray only (restir-di traces the point
// lights' rays itself); the mask's yzw stay 1.
#define LANTERN_RT_SHADOW_SUN_ONLY 1u
// A shadow ray to a point light stops this far (metres) short of it: the lamp around a
// light casts no shadow of its own light. The arena's post lamps are 0.24 m wide with an
// opaque cap and base plate 0.16 m from the light: at 0.08 m their frames cut the walls'
// glow into hard wedges (seen on the H200 at 1280x720), which no lamp in a game does.
#define LANTERN_RT_LIGHT_CLEARANCE 0.25
// TLAS instance masks: shadow casters (every shadow and GI ray's cull mask), and instances
// only the camera rays see (ray-traced primary visibility: fireflies, which cast no shadow).
#define LANTERN_RT_MASK_SHADOW 0x01u
#define LANTERN_RT_MASK_PRIMARY 0x02u
// Local size of the ray-query shadow mask compute pass.
#define LANTERN_RT_GROUP 8
// The reference pass (shaders/Reference.comp), flags in DrawPush.pad: test hook, every
// shadow ray counts as unblocked (the raster path's unshadowed point lights, to compare with).
#define LANTERN_REFERENCE_NO_VISIBILITY 1u
// The reference pass's push constants (its own, not DrawPush): the view, LANTERN_REFERENCE_*
// flags, the emissive-light samples per pixel (`--spp N`: N points drawn from the triangles by
// power, uniform on the area, each with its own shadow ray; point lights and the sun are
// exact with one), a seed (the frame), and how many emissive triangles the buffer holds.
struct ReferencePush {
    uint view;
    uint flags;
    uint spp;
    uint seed;
    uint triangles;
    uint pad0;
    uint pad1;
    uint pad2;
};
LANTERN_GPU_SIZE(ReferencePush, 32);
// Local size (8x8) of the per-view compute passes: deferred lighting and tonemap.
#define LANTERN_PASS_GROUP 8

// Motion vectors (ViewGpu.tiles.z): the view id was drawn before (prev_view_proj holds
// its camera then), and that was the frame just before this one (so last frame's dynamic
// instance transforms are also this view's previous ones).
#define LANTERN_VIEW_HISTORY 1u
#define LANTERN_VIEW_HISTORY_LAST_FRAME 2u

// Debug mutations (FrameGpu.flags): deliberately wrong shading, so tests can prove
// the golden-image metric notices a broken term.
#define LANTERN_MUTATE_NO_FRESNEL 1u
#define LANTERN_MUTATE_NO_NORMAL_MAP 2u

// Alpha modes as in glTF (MaterialGpu.texture_b.y).
#define LANTERN_ALPHA_OPAQUE 0
#define LANTERN_ALPHA_MASK 1
#define LANTERN_ALPHA_BLEND 2

// Surface kinds (MaterialGpu.surface.x).
#define LANTERN_SURFACE_STANDARD 0
#define LANTERN_SURFACE_WATER 1

// Light types (LightGpu.direction_type.w).
#define LANTERN_LIGHT_POINT 0
#define LANTERN_LIGHT_SPOT 1

// Scene-wide values of one frame: the sun, its shadow map, the environment.
struct FrameGpu {
    mat4 shadow_view_proj;
    vec4 sun_direction;     // xyz: toward the sun (world), w: shadow map texel size (world)
    vec4 sun_radiance;      // rgb: illuminance (lux-like linear units), w: exposure
    vec4 irradiance_sh[9];  // SH9 of irradiance / pi (diffuse = albedo * eval)
    vec4 env_params;        // x: radiance mip count, y: ambient scale, z: shadow bias, w: time
    // x: light count, y: view count, z: flags (LANTERN_MUTATE_*), w: static instance count
    // (instances from w on are this frame's dynamic ones)
    uvec4 counts;
};
LANTERN_GPU_SIZE(FrameGpu, 64 + 16 * 4 + 16 * 9);

// A view's lens (shaders/Lens.glsl: lensRay / lensProject, the one place that maps pixels to
// rays and back). Pinhole: the view's projection matrix says everything (f unused). Fisheye
// (equidistant, `--lens fisheye:DEG`, only with ray-traced primary visibility): a pixel at
// distance r from the view's centre, in units of the view's width, sees the ray at angle
// theta = r / f off the view axis (r = f theta), so f = 0.5 / (DEG / 2 in radians): the width
// spans DEG degrees, the corners a little more. near/far: the camera's clip distances (rays
// start and end there).
#define LANTERN_LENS_PINHOLE 0u
#define LANTERN_LENS_FISHEYE 1u
struct LensGpu {
    uint kind;  // LANTERN_LENS_*
    float f;    // fisheye: view widths per radian
    float near;
    float far;
};
LANTERN_GPU_SIZE(LensGpu, 16);

// One camera. Its light clusters start at cluster tiles.w of the cluster buffer.
// prev_view_proj: the camera of the same view id (ViewRequest::view_id, not the index in
// this frame's list) the last time it was drawn; meaningful where tiles.z has
// LANTERN_VIEW_HISTORY (runtime/render/MotionHistory.h keeps it).
struct ViewGpu {
    mat4 view;
    mat4 proj;
    mat4 view_proj;
    mat4 inv_view_proj;
    vec4 camera_position;  // xyz world, w: 0
    vec4 viewport;         // x, y, width, height in pixels of the view's sub-rectangle
    uvec4 tiles;  // x: tiles across, y: tiles down, z: LANTERN_VIEW_* flags, w: first cluster
    mat4 prev_view_proj;
    // The same view id's world-to-view matrix and lens then (a fisheye reprojects through
    // them: Lens.glsl); with no history, this frame's.
    mat4 prev_view;
    LensGpu lens;
    LensGpu prev_lens;
};
LANTERN_GPU_SIZE(ViewGpu, 64 * 6 + 16 * 5);

// Binding 10 of the scene set holds, per instance (same index), its world matrix in the
// previous frame: static instances their own (they never move), dynamic ones last
// frame's matrix of the same DynamicInstance::key, or the zero matrix (w.w == 0) when
// there is none. Written only on frames drawn with motion vectors.
struct InstanceGpu {
    mat4 world;
    mat4 normal_world;  // inverse transpose of world's upper 3x3
    vec4 tint;          // multiplies the material's base colour (player colours)
};
LANTERN_GPU_SIZE(InstanceGpu, 144);

// Texture slots are indices into the bindless texture array, -1 when absent.
struct MaterialGpu {
    vec4 base_color;  // linear RGBA factor
    vec4 emissive;    // rgb: emissive factor * strength, a: alpha cutoff
    vec4 params;      // x: metallic, y: roughness, z: normal scale, w: occlusion strength
    ivec4 texture_a;  // base colour, metallic-roughness, normal, occlusion
    ivec4 texture_b;  // x: emissive, y: alpha mode, z: double sided, w: UV-set bits (bit i: slot i
                      // reads TEXCOORD_1; slots 0..4 in the order above)
    vec4 surface;     // x: LANTERN_SURFACE_*, y: transmission factor
};
LANTERN_GPU_SIZE(MaterialGpu, 96);

// rt-shadows: one geometry (glTF primitive) of a BLAS, what a shadow ray needs to alpha-test
// a candidate hit on it (shaders/RtAlpha.glsl). An instance's custom index is its mesh's
// first entry; the BLAS geometry index counts from there (runtime/render/RtScene.h).
struct RtGeometryGpu {
    uint first_index;    // into the scene index buffer
    uint vertex_offset;  // added to each index (the primitive's first vertex)
    uint material;       // into the material buffer
    uint pad;
};
LANTERN_GPU_SIZE(RtGeometryGpu, 16);
// Floats per scene Vertex (runtime/scene/SceneData.h, 72 bytes) and where its UV sets start,
// for shaders reading the vertex buffer as a float array.
#define LANTERN_VERTEX_FLOATS 18
#define LANTERN_VERTEX_UV0 10
#define LANTERN_VERTEX_UV1 12

struct LightGpu {
    vec4 position_range;   // xyz world, w: range (radius of influence)
    vec4 color_intensity;  // rgb linear colour, w: intensity (candela)
    vec4 direction_type;   // xyz: direction the light travels (spot), w: LANTERN_LIGHT_*
    vec4 cone;             // x: cos(outer), y: 1 / max(cos(inner) - cos(outer), 1e-4)
};
LANTERN_GPU_SIZE(LightGpu, 64);

// restir-di (runtime/render/RestirPass.h, shaders/RestirCommon.glsl).
// The deferred lighting pass's flag (DrawPush.pad): the point lights come from the view's
// ReSTIR image (one reservoir sample per pixel, shaded, visibility traced) instead of the
// cluster lists.
#define LANTERN_LIGHTING_RESTIR 2u
#define LANTERN_RESTIR_CANDIDATES 32      // RIS candidates per pixel
#define LANTERN_RESTIR_TEMPORAL_CAP 20    // temporal M at most this many times the current M
#define LANTERN_RESTIR_NEIGHBOURS 5       // per spatial pass
#define LANTERN_RESTIR_RADIUS_1080P 30.0  // spatial radius in pixels at a 1080-pixel height
#define LANTERN_RESTIR_NO_LIGHT 0xffffffffu
// RestirPush.flags
#define LANTERN_RESTIR_TEMPORAL 1u    // the initial pass merges the slot's previous reservoirs
#define LANTERN_RESTIR_SHADE 2u       // the pass writes the view's ReSTIR image
#define LANTERN_RESTIR_VISIBILITY 4u  // the initial pass traces its sample's shadow ray
// The (first) spatial pass also copies its input — the temporal result — into the view's
// history region (RestirPush.history_region): the next frame reuses the temporal reservoirs,
// never the spatial ones, so the spatial merge's bias and M do not feed back frame after frame.
#define LANTERN_RESTIR_STORE_HISTORY 8u
// Spatial reuse normalised by visibility (RestirSettings::unbiased): the kept sample's MIS
// weight (RestirSpatial.comp: the generalized balance heuristic over the merged reservoirs)
// counts a neighbour only where a shadow ray from it to the sample is unblocked; one shadow
// ray per merged neighbour.
#define LANTERN_RESTIR_UNBIASED 16u
// restir-di's brute force only (RestirSettings::brute_flags: the bench's error map draws it
// four ways to class pixels): no shadow rays, no point lights, no emissive triangles.
#define LANTERN_RESTIR_BRUTE_NO_VISIBILITY 32u
#define LANTERN_RESTIR_BRUTE_NO_POINTS 64u
#define LANTERN_RESTIR_BRUTE_NO_TRIANGLES 128u
// The bench's ray count (RestirSettings::count_rays): every shadow ray a restir-di pass traces
// adds one to set 2's binding 10 (RestirPass::raysTraced).
#define LANTERN_RESTIR_COUNT_RAYS 256u
// One shadow ray a pixel (RestirSettings::final_visibility): the initial pass stores its
// temporal merge's fallback beside the history, and the last pass writes what its one ray
// found back into the history (RestirCommon.glsl's shadeOneRay).
#define LANTERN_RESTIR_WRITE_BACK 512u

// One entry of the frame's light alias table (Vose), built on the CPU each frame over every
// light of the frame, weights = power (runtime/render/AliasTable.h). Pick i uniformly; keep
// it where a uniform u < prob, else take alias. pdf: light i's probability (power / total).
struct AliasEntryGpu {
    float prob;
    uint alias;
    float pdf;
    uint pad;
};
LANTERN_GPU_SIZE(AliasEntryGpu, 16);

// One pixel's reservoir: the chosen light sample — the light by id (a point light: its
// index in the frame's light buffer; an emissive triangle: LANTERN_RESTIR_TRIANGLE_BIT | its
// index in the scene's triangle buffer) and, for a triangle, the point on it (barycentrics of
// p1 and p2) —, re-evaluated wherever it is reused, so a moving light stays right; the
// unbiased contribution weight W (0: the sample's shadow ray was blocked); the candidates it
// stands for (M); and the surface it was made at (view depth in metres, the world normal
// octahedron-encoded as two snorm16) for the reuse passes' disocclusion tests.
struct ReservoirGpu {
    uint light;
    float weight;
    float m;
    float depth;
    vec2 bary;    // a triangle's sample point: p0 + bary.x * (p1 - p0) + bary.y * (p2 - p0)
    uint normal;  // packSnorm2x16(octEncode(n)): the interpolated normal, toward the camera
    uint pad;
};
LANTERN_GPU_SIZE(ReservoirGpu, 32);

// Emissive triangles as lights (runtime/render/EmissiveTriangles.h): a light id with this bit
// is a triangle of the scene's emissive triangle buffer. Their alias-table entries follow the
// point lights'.
#define LANTERN_RESTIR_TRIANGLE_BIT 0x80000000u
// restir-di's brute-force mode: samples per emissive triangle per pixel (stratified 4 x 4).
#define LANTERN_RESTIR_BRUTE_TRIANGLE_SAMPLES 16

// One emissive triangle of the static scene, world space, collected at scene upload: where
// it is, how much it emits. Front face: cross(e1, e2) (the instance's mirroring undone).
struct EmissiveTriangleGpu {
    vec4 p0_area;   // xyz: first corner, w: area (m^2)
    vec4 e1;        // xyz: p1 - p0, w: the power CDF over the triangles (through this one)
    vec4 e2;        // xyz: p2 - p0
    vec4 emission;  // rgb: emitted radiance (emissive factor x strength), w: 1 two-sided
};
LANTERN_GPU_SIZE(EmissiveTriangleGpu, 64);

// Reservoir regions (one storage buffer each: a history slot per view, then two scratch; one
// buffer of them all would pass lavapipe's 128 MiB maxStorageBufferRange).
#define LANTERN_RESTIR_REGIONS (LANTERN_MAX_VIEWS + 2)

// Pushed per ReSTIR dispatch. Regions index LANTERN_RESTIR_REGIONS' buffers.
struct RestirPush {
    uint view;
    uint flags;       // LANTERN_RESTIR_*
    uint frame;       // seeds the random numbers
    uint pass;        // seeds too: 0 initial, 1.. spatial
    uint in_region;   // spatial: the reservoirs read; initial: the slot's previous ones
    uint out_region;  // the reservoirs written
    uint prev_width;  // the previous reservoirs' view size (temporal)
    uint prev_height;
    float radius;           // spatial radius, pixels
    uint history_region;    // with LANTERN_RESTIR_STORE_HISTORY: where the input is copied
    uint triangles;         // emissive triangles in the alias table (after frame.counts.x lights)
    float neighbour_m_ref;  // spatial: RestirSettings::neighbour_m_ref (0: plain M)
};
LANTERN_GPU_SIZE(RestirPush, 48);

// restir-gi (runtime/render/RestirGiPass.h, shaders/RestirGiCommon.glsl): one indirect
// bounce by ReSTIR GI (Ouyang et al. 2021). The deferred lighting pass's flag (DrawPush.pad):
// the view's GI image (diffuse indirect light per unit albedo) replaces the SH irradiance in
// the ambient's diffuse term.
#define LANTERN_LIGHTING_RESTIR_GI 4u
#define LANTERN_RESTIR_GI_TEMPORAL_CAP 20  // temporal M at most this many times the current M
#define LANTERN_RESTIR_GI_NEIGHBOURS 5     // per spatial pass
#define LANTERN_RESTIR_GI_BRUTE_RAYS 32    // brute force: cosine rays per pixel per frame
// RestirPush.flags of the GI passes, beside LANTERN_RESTIR_TEMPORAL and LANTERN_RESTIR_SHADE:
// test hook, a ray that leaves the scene brings no sky light.
#define LANTERN_RESTIR_GI_NO_SKY 8u

// One pixel's GI reservoir: the sample point a ray from the pixel found (a surface hit, or a
// point 1e4 m away along a ray that missed: the sky), its outgoing radiance toward the pixel
// that traced it (kept for reuse: the hit's shading is treated as view-independent), W and M,
// and the surface of the pixel it belongs to (disocclusion tests of the reuse passes).
struct GiReservoirGpu {
    vec4 position;  // xyz: the sample point (world), w: W
    vec4 normal;    // xyz: the sample point's normal (toward the pixel), w: M
    vec4 radiance;  // rgb: outgoing radiance at the sample point, a: 0
    vec4 surface;   // xyz: the pixel's geometric normal, w: its view depth (metres; 0: none)
};
LANTERN_GPU_SIZE(GiReservoirGpu, 64);

// One draw: which instance, material and view. Pushed per draw. `pad` is 0 for scene
// draws; the deferred lighting pass gets LANTERN_LIGHTING_* flags in it.
struct DrawPush {
    uint instance;
    uint material;
    uint view;
    uint pad;
};
LANTERN_GPU_SIZE(DrawPush, 16);

#ifdef __cplusplus
}  // namespace lantern::gpu
#endif

#endif
