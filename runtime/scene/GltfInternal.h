// GltfInternal: the pieces of loadGltf() shared between its .cpp files.
// Contract: private to runtime/scene. Every function reads the tinygltf model
// through a LoadContext (borrowed, valid for one loadGltf() call) and appends to
// the SceneData it is given; any failure comes back as an Error that already
// names the file and the glTF field.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/Result.h"
#include "scene/GltfLoader.h"
#include "scene/SceneData.h"
#include "scene/TinyGltf.h"

namespace lantern::gltf {

struct LoadContext {
    std::string file;  // as the caller named it, the prefix of every message
    const tinygltf::Model& model;
    const GltfLimits& limits;

    Error fail(std::string_view field, std::string_view reason) const;
    void warn(std::string_view message) const;
};

// "name[index]", the way glTF fields are named in messages.
std::string indexed(std::string_view name, size_t index);

// "index N out of range (M name)" when index is not in [0, size); empty if fine.
std::string rangeProblem(int index, size_t size, std::string_view name);

// --- Limits.cpp -----------------------------------------------------------

// Byte offset where the nesting of JSON arrays and objects first exceeds `limit`
// (brackets inside strings do not count), or npos. Not a validator: tinygltf
// parses afterwards; this only keeps it from recursing without bound.
size_t jsonTooDeepAt(std::string_view json, uint32_t limit);

// The JSON text of a file: all of it, or a .glb's JSON chunk (as much of it as the
// file holds; tinygltf refuses a chunk that does not fit).
std::string_view jsonText(const std::vector<unsigned char>& bytes, bool binary);

// tinygltf's own reading of a uri ('%XX' escapes, '+' as a space), so that a refused
// file can be found again by the uri the glTF writes.
std::string decodeUri(std::string_view uri);

// The filesystem tinygltf sees while parsing: every external uri (percent-decoded)
// is resolved inside the scene's folder, symlinks followed (weakly_canonical); an
// absolute path, a `..` escape or a link out of the folder is refused and remembered,
// and the current directory is never searched. Lives for one parse.
class UriGuard {
public:
    explicit UriGuard(const std::filesystem::path& scene_dir);
    UriGuard(const UriGuard&) = delete;
    UriGuard& operator=(const UriGuard&) = delete;

    // Hand both to tinygltf: the callbacks, and a base_dir marker that lets them see
    // each uri exactly as tinygltf decoded it.
    tinygltf::FsCallbacks callbacks();
    static const std::string& baseDir();
    // Why `decoded_uri` was refused ("absolute path", ...), or empty if it was not.
    std::string refusal(const std::string& decoded_uri) const;

private:
    static bool fileExists(const std::string& path, void* self);
    static std::string expand(const std::string& path, void* self);
    static bool readWholeFile(std::vector<unsigned char>* out, std::string* err,
                              const std::string& path, void* self);
    std::string confine(const std::string& uri);

    std::filesystem::path m_root;  // canonical
    std::map<std::string, std::string> m_refused;
};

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

// Decodes glTF images on first use; one ImageData per (image, srgb) pair. Before
// each decode the header's size is checked against limits.max_image_side and the
// scene's pixel budget (limits.max_scene_pixels).
class ImageTable {
public:
    explicit ImageTable(const LoadContext& ctx) : m_ctx(ctx) {}

    // Index into scene.images; decodes and appends on first use.
    Result<int32_t> imageFor(int gltf_image, bool srgb, SceneData& scene);

private:
    Result<void> checkSize(size_t index, const ByteSpan& bytes);

    const LoadContext& m_ctx;
    std::map<std::pair<int, bool>, int32_t> m_emitted;
    uint64_t m_pixels = 0;  // decoded so far
};

// Every image must have its bytes: a missing file is an error even if unused,
// because the asset is broken and would render wrong elsewhere. A uri the guard
// refused is named as such.
Result<void> checkImagesPresent(const LoadContext& ctx, const std::string& base_dir,
                                const UriGuard& guard);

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
