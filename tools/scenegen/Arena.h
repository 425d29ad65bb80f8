// Arena: the default night courtyard, written from game::makeArenaLayout so that
// every solid the game collides with is drawn exactly where it stands, plus what
// only the renderer needs (floor, pool and water, lantern posts and their lights,
// the moon, ivy, a material chart). Contract: single-threaded; everything drawn
// comes from (seed, scale), so they always give the same calls in the same order.
#pragma once

#include <cstdint>

#include "Architecture.h"
#include "GltfWriter.h"

namespace lantern::scenegen {

constexpr std::uint64_t kDefaultSeed = 20240611;

// Scale multiplies the layout's props; from scale 4 on, curved parts are also cut
// finer so that scale 8 passes a million triangles (a benchmark scene).
Detail detailForScale(std::uint32_t scale);

// The scene's extras record {"lantern_arena": {"seed", "scale"}}: the layout the
// game must rebuild to collide with what this file draws.
void buildArena(GltfWriter& writer, std::uint64_t seed, std::uint32_t scale);

}  // namespace lantern::scenegen
