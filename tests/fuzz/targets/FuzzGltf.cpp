// Fuzz target `gltf`: runtime/scene loadGltf, CPU side only (no Vulkan), over a file
// written to a private temp folder: `.glb` when the input starts with the GLB magic,
// `.gltf` otherwise. Buffers and images come from data: uris or the GLB's BIN chunk;
// the folder holds nothing else, so a uri that climbs out finds nothing to read.
// The limits are lower than the defaults so that one input stays cheap (the defaults
// themselves are GltfLimitsTest's business); each is still far above the seeds.
// Checked: a loaded scene is consistent (indices within its vertices, instances and
// materials within their tables); an error names the file.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "FuzzUtil.h"
#include "scene/GltfLoader.h"

using namespace lantern;

namespace {

const std::filesystem::path& folder() {
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() /
                 ("lantern-fuzz-gltf-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

GltfLimits fuzzLimits() {
    GltfLimits limits;
    limits.max_image_side = 512;
    limits.max_scene_pixels = 1u << 20;
    limits.max_accessor_elements = 1u << 16;
    limits.max_scene_vertices = 1u << 18;
    limits.max_scene_indices = 1u << 19;
    return limits;
}

void checkScene(const SceneData& scene);

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::filesystem::path path = folder() / (glb ? "scene.glb" : "scene.gltf");
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    static const GltfLimits limits = fuzzLimits();
    Result<SceneData> scene = loadGltf(path, limits);
    if (scene.ok()) {
        checkScene(*scene);
    } else {
        LANTERN_FUZZ_CHECK(scene.error().find("scene.gl") != std::string::npos,
                           "error does not name the file: %s", scene.error().c_str());
    }
    return 0;
}

namespace {

// What SceneData promises the renderer, which uploads it without checking again.
void checkScene(const SceneData& s) {
    const auto inRange = [](int32_t i, size_t n) { return i == -1 || (i >= 0 && size_t(i) < n); };
    for (const PrimitiveData& p : s.primitives) {
        LANTERN_FUZZ_CHECK(size_t(p.first_index) + p.index_count <= s.indices.size(),
                           "primitive indices beyond the index array");
        LANTERN_FUZZ_CHECK(size_t(p.vertex_offset) + p.vertex_count <= s.vertices.size(),
                           "primitive vertices beyond the vertex array");
        for (uint32_t i = 0; i < p.index_count; ++i) {
            LANTERN_FUZZ_CHECK(s.indices[p.first_index + i] < p.vertex_count,
                               "index %u beyond the primitive's %u vertices",
                               s.indices[p.first_index + i], p.vertex_count);
        }
        LANTERN_FUZZ_CHECK(inRange(p.material, s.materials.size()), "material out of range");
    }
    for (const MeshData& m : s.meshes) {
        for (uint32_t p : m.primitives) {
            LANTERN_FUZZ_CHECK(p < s.primitives.size(), "mesh primitive out of range");
        }
    }
    for (const InstanceData& i : s.instances) {
        LANTERN_FUZZ_CHECK(i.mesh < s.meshes.size(), "instance mesh out of range");
    }
    for (const MaterialData& m : s.materials) {
        for (const TextureRef* t :
             {&m.base_color, &m.metallic_roughness, &m.normal, &m.occlusion, &m.emissive}) {
            LANTERN_FUZZ_CHECK(inRange(t->image, s.images.size()), "texture image out of range");
            LANTERN_FUZZ_CHECK(inRange(t->sampler, s.samplers.size()), "sampler out of range");
            LANTERN_FUZZ_CHECK(t->tex_coord <= 1, "tex_coord %u", t->tex_coord);
        }
    }
    for (const ImageData& i : s.images) {
        LANTERN_FUZZ_CHECK(i.rgba.size() == size_t(i.width) * i.height * 4,
                           "image of %zu bytes for %ux%u", i.rgba.size(), i.width, i.height);
    }
}

}  // namespace
