// GltfLoader: reads a glTF 2.0 file (.gltf with its .bin and images, or .glb)
// into a flattened, validated SceneData.
// Contract: a free function, no shared state; call it on the loading thread
// (several threads may load different files at once). The result owns all of
// its data and refers to nothing in the file or in tinygltf. On any problem it
// returns only an error naming the file and the glTF field, never a partly
// loaded scene. Non-fatal oddities (skipped point/line primitives, ignored
// extensions) are reported as warnings on stderr.
// Hostile files: everything a file can make us allocate or read is bounded by
// GltfLimits and checked before the work is done; external files (uris) are read
// only from inside the scene's folder.
#pragma once

#include <cstdint>
#include <filesystem>

#include "core/Result.h"
#include "scene/SceneData.h"

namespace lantern {

// What one scene may cost. The defaults hold the arena and every Khronos sample
// with room to spare; each refusal names the file, the field and the limit.
struct GltfLimits {
    // Nesting of JSON arrays and objects, counted by a scan before tinygltf parses:
    // its recursive parser overflows the stack on deep input (20 000 levels of
    // `extras` crashed it).
    uint32_t max_json_depth = 64;
    // Width and height of any image, read from its header before it is decoded. A
    // caller that knows the device passes its maxImageDimension2D.
    uint32_t max_image_side = 8192;
    // Decoded texels over all images of the scene, checked before each decode (an
    // image used as both sRGB and linear data counts twice): 64 Mi = 256 MiB of RGBA8.
    uint64_t max_scene_pixels = uint64_t(64) << 20;
    // Elements (`count`) of any one accessor, and of its sparse substitution: 4 Mi.
    uint64_t max_accessor_elements = uint64_t(1) << 22;
    // Vertices and indices of the whole scene after conversion: 8 Mi vertices of
    // 72 bytes (576 MiB) and 32 Mi indices (128 MiB).
    uint64_t max_scene_vertices = uint64_t(1) << 23;
    uint64_t max_scene_indices = uint64_t(1) << 25;
};

Result<SceneData> loadGltf(const std::filesystem::path& path, const GltfLimits& limits = {});

}  // namespace lantern
