// GltfInternal: the pieces of loadGltf() shared between its .cpp files.
// Contract: private to runtime/scene. Every function reads the tinygltf model
// through a LoadContext (borrowed, valid for one loadGltf() call) and appends to
// the SceneData it is given; any failure comes back as an Error that already
// names the file and the glTF field.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/Result.h"
#include "scene/SceneData.h"
#include "scene/TinyGltf.h"

namespace lantern::gltf {

struct LoadContext {
    std::string file;  // as the caller named it, the prefix of every message
    const tinygltf::Model& model;

    Error fail(std::string_view field, std::string_view reason) const;
    void warn(std::string_view message) const;
};

// "name[index]", the way glTF fields are named in messages.
std::string indexed(std::string_view name, size_t index);

// "index N out of range (M name)" when index is not in [0, size); empty if fine.
std::string rangeProblem(int index, size_t size, std::string_view name);

// --- Accessors.cpp --------------------------------------------------------

// Every element as floats, `components` per element. Integer components are
// normalised when the accessor says so or force_normalized is set (COLOR_0).
struct FloatAccessor {
    std::vector<float> values;
    uint32_t components = 0;
    size_t count = 0;
};

// allowed_components: bit n set = an n-component type is accepted.
// usage names the reader in messages, e.g. "POSITION of meshes[0].primitives[1]".
Result<FloatAccessor> readFloatAccessor(const LoadContext& ctx, int index, std::string_view usage,
                                        uint32_t allowed_components, bool force_normalized);

// SCALAR u8/u16/u32 indices, each checked against vertex_count.
Result<std::vector<uint32_t>> readIndexAccessor(const LoadContext& ctx, int index,
                                                std::string_view usage, size_t vertex_count);

// The bytes of a bufferView, after checking that it lies inside its buffer.
struct ByteSpan {
    const uint8_t* data = nullptr;
    size_t size = 0;
};
Result<ByteSpan> bufferViewBytes(const LoadContext& ctx, int view_index, std::string_view field);

// --- Images.cpp -----------------------------------------------------------

// Installed on the tinygltf loader: keeps the encoded bytes of uri images so
// that only the images materials use get decoded, each once per colour space.
bool keepEncodedImage(tinygltf::Image* image, int image_index, std::string* err, std::string* warn,
                      int req_width, int req_height, const unsigned char* bytes, int size,
                      void* user_data);

// Decodes glTF images on first use; one ImageData per (image, srgb) pair.
class ImageTable {
public:
    explicit ImageTable(const LoadContext& ctx) : m_ctx(ctx) {}

    // Index into scene.images; decodes and appends on first use.
    Result<int32_t> imageFor(int gltf_image, bool srgb, SceneData& scene);

private:
    const LoadContext& m_ctx;
    std::map<std::pair<int, bool>, int32_t> m_emitted;
};

// Every image must have its bytes: a missing file is an error even if unused,
// because the asset is broken and would render wrong elsewhere.
Result<void> checkImagesPresent(const LoadContext& ctx, const std::string& base_dir);

// --- Materials.cpp --------------------------------------------------------

// glTF samplers, one SamplerData each, same indices.
void convertSamplers(const LoadContext& ctx, SceneData& scene);
// glTF materials, one MaterialData each, same indices; decodes their images.
Result<void> convertMaterials(const LoadContext& ctx, ImageTable& images, SceneData& scene);

// --- Meshes.cpp -----------------------------------------------------------

// glTF meshes, one MeshData each, same indices; needs scene.materials (the
// normal map's UV set decides which UVs generated tangents follow).
Result<void> convertMeshes(const LoadContext& ctx, SceneData& scene);

// --- Tangents.cpp ---------------------------------------------------------

// Flat normals: every triangle gets its own three vertices (glTF spec, 3.7.2.1).
void unweldWithFlatNormals(std::vector<Vertex>& vertices, std::vector<uint32_t>& indices);

// Per-vertex tangents from UV set uv_set (0 or 1) with handedness in w;
// vertices without usable UVs get any unit tangent orthogonal to the normal.
void generateTangents(std::vector<Vertex>& vertices, const std::vector<uint32_t>& indices,
                      uint32_t uv_set);

// A unit vector orthogonal to n (n must be unit length).
glm::vec3 anyOrthogonal(const glm::vec3& n);

}  // namespace lantern::gltf
