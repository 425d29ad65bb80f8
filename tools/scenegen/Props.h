// Props: the meshes of the game's dynamic objects, written to their own asset
// (props.gltf) that the runtime loads next to the scene and places every frame.
// Contract: single-threaded; adds to an empty writer, no randomness (the same bytes
// always). One root node per mesh, named like it, at the origin:
//   "avatar"  a player, 1.7 m tall, origin at the feet, facing -Z (two materials);
//   "firefly" a small emissive sphere, 6 cm radius, centred;
//   "lantern" a hand lantern, 0.25 m tall, origin at its handle (it hangs below).
#pragma once

#include "GltfWriter.h"

namespace lantern::scenegen {

void buildProps(GltfWriter& writer);

}  // namespace lantern::scenegen
