// Architecture: the arena's shaped parts as meshes in metres, Y up, counter-
// clockwise front faces: turned columns and posts, an arched lintel, and the
// lantern (frame, glass, glow). Contract: pure functions returning values, safe
// from any thread. Each mesh's bounds are exactly the box or cylinder it stands in
// for, so the game's collision shape and what is drawn agree at the extremes.
#pragma once

#include "Meshes.h"

namespace lantern::scenegen {

// How finely curved parts are cut; 1 is the play arena, heavier benchmark scenes
// raise it. Only tessellation changes with it, never the bounds.
struct Detail {
    int around = 1;  // multiplies segments around an axis
    int along = 1;   // multiplies rows along a profile
};

// A fluted column with a round plinth, torus base, entasis and a cushion capital,
// centred on the origin: radius `radius` (plinth, torus and abacus reach it exactly),
// from y = -half_height to +half_height. uv0 tiles uv_scale per metre.
MeshData makeColumn(float radius, float half_height, Detail detail, float uv_scale);

// A lamp post on y = 0: a flared foot of radius `radius` (the widest part), a
// slimmer pole with a collar, and a cone finial that ends at y = height.
MeshData makePost(float radius, float height, Detail detail, float uv_scale);

// A lintel block centred on the origin with half extents `half`, whose underside
// is cut into a segmental arch over |x| < opening_half rising `rise` above its
// bottom face, so it spans the piers below as an arch and not a beam.
MeshData makeArchedLintel(glm::vec3 half, float opening_half, float rise, Detail detail,
                          float uv_scale);

// A small lantern hanging from its hook at the origin: size 1 is 0.12 m wide and
// 0.25 m tall, everything below y = 0 and centred on the Y axis. Untextured.
struct LanternParts {
    MeshData frame;  // handle, cap, corner posts and base plate (iron)
    MeshData glass;  // the glazing, inside the frame
    MeshData glow;   // the flame's glowing core, inside the glass
    float height = 0.0f;
};
LanternParts makeLanternParts(float size);

}  // namespace lantern::scenegen
