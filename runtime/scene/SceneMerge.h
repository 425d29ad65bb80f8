// appendMeshes: adds another scene's meshes (with their materials, images and
// samplers) to a scene without placing them, so the game can instance them every
// frame (avatars, fireflies, hand lanterns). Contract: pure function on plain data,
// loading thread. The other scene's instances, lights and cameras are not copied.
#pragma once

#include <cstdint>
#include <string>

#include "scene/SceneData.h"

namespace lantern {

// Returns the index in scene.meshes of `extra`'s first mesh.
uint32_t appendMeshes(SceneData& scene, const SceneData& extra);

// The first mesh of that name, or -1.
int32_t findMesh(const SceneData& scene, const std::string& name);

}  // namespace lantern
