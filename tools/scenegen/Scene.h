// Scene: the default night courtyard (metres, Y up, about 30 m across), built
// into a GltfWriter. Contract: single-threaded; everything it draws comes from
// the seed, so one seed always gives the same calls in the same order.
#pragma once

#include <cstdint>

#include "GltfWriter.h"

namespace lantern::scenegen {

constexpr std::uint64_t kDefaultSeed = 20240611;

void buildCourtyard(GltfWriter& writer, std::uint64_t seed);

}  // namespace lantern::scenegen
