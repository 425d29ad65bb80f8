// GltfLoader: reads a glTF 2.0 file (.gltf with its .bin and images, or .glb)
// into a flattened, validated SceneData.
// Contract: a free function, no shared state; call it on the loading thread
// (several threads may load different files at once). The result owns all of
// its data and refers to nothing in the file or in tinygltf. On any problem it
// returns only an error naming the file and the glTF field, never a partly
// loaded scene. Non-fatal oddities (skipped point/line primitives, ignored
// extensions) are reported as warnings on stderr.
#pragma once

#include <filesystem>

#include "core/Result.h"
#include "scene/SceneData.h"

namespace lantern {

Result<SceneData> loadGltf(const std::filesystem::path& path);

}  // namespace lantern
