// The closest hit of a ray (RtClosest.glsl's traceClosest) and, on the RT-pipeline path, the
// ray payload that the closest-hit shader (RtClosest.rchit) fills and the closest-hit rays'
// miss shader (RtClosest.rmiss) marks as a miss. No descriptors: those shaders read built-ins.
struct RtHit {
    float t;         // < 0: nothing hit
    uint table;      // geometry table entry: the instance's custom index + the geometry index
    uint primitive;  // triangle index in the geometry
    uint instance;   // the TLAS instance (RtScene::sceneInstances maps it to the scene's)
    vec2 bary;       // of vertices 1 and 2
    mat4x3 o2w;
    mat4x3 w2o;
};

// Which candidates a closest-hit ray keeps (RtCandidate.glsl), each also the offset of its hit
// group in the RT pipeline's SBT (runtime/render/ShadowRayPipeline.h; group 0: shadow rays).
// ALPHA: alpha-masked geometry alpha-tested as shadow rays do (GI bounces). PRIMARY: every
// candidate comes (no opaque shortcut) and is kept by the raster's rules: a back face of a
// single-sided material skipped, a masked one alpha-tested (camera rays).
#define LANTERN_RT_HIT_ALPHA 1u
#define LANTERN_RT_HIT_PRIMARY 2u
// The miss shader index of closest-hit rays (0: the shadow rays' RtShadow.rmiss).
#define LANTERN_RT_HIT_MISS 1u
