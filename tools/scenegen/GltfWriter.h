// GltfWriter: collects meshes, materials, textures, nodes and lights and writes
// one glTF 2.0 asset (<stem>.gltf + <stem>.bin + one PNG per image). Several
// writers may write into one folder if their stems and image names differ.
// Contract: single-threaded builder; add*() return glTF indices that stay valid
// for the writer's lifetime; it owns copies of all vertex and pixel data until
// write(). Misuse (an attribute array of the wrong length, a duplicate image
// name) is a bug in the generator and throws std::logic_error. Output is a pure
// function of the calls made: no time stamps, no paths, fixed key order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "Meshes.h"
#include "Textures.h"
#include "core/Result.h"

namespace lantern::scenegen {

// Insertion-ordered keys read like the spec's examples; float numbers are
// printed in their shortest float form (0.35, not 0.3499999940395355).
using Json = nlohmann::basic_json<nlohmann::ordered_map, std::vector, std::string, bool,
                                  std::int64_t, std::uint64_t, float>;

// Accessor indices of one uploaded MeshData; -1 = attribute absent.
struct Geometry {
    int position = -1;
    int normal = -1;
    int tangent = -1;
    int uv0 = -1;
    int uv1 = -1;
    int color = -1;
    int indices = -1;
};

struct Primitive {
    Geometry geometry;
    int material = -1;
};

struct NodeDesc {
    std::string name;
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm order: w, x, y, z
    glm::vec3 scale{1.0f};
    int mesh = -1;
    int light = -1;  // KHR_lights_punctual light index
};

class GltfWriter {
public:
    // stem names the .gltf and .bin files; scene_name names the one scene.
    explicit GltfWriter(std::string stem = "scene", std::string scene_name = "scene")
        : m_stem(std::move(stem)), m_scene_name(std::move(scene_name)) {}

    int addSampler(Json sampler);
    // The image becomes name + ".png" next to scene.gltf.
    int addTexture(Image image, int sampler);
    int addMaterial(Json material);
    int addLight(Json light);
    Geometry addGeometry(const MeshData& mesh);
    int addMesh(const std::string& name, const std::vector<Primitive>& primitives);
    // parent -1 makes the node a root of the (only) scene.
    int addNode(const NodeDesc& node, int parent = -1);
    // Listed in extensionsUsed; never required, so viewers without it still load.
    void useExtension(const std::string& name);
    // Application data on the scene (glTF `extras`), e.g. what the asset was made from.
    void setSceneExtras(Json extras) { m_scene_extras = std::move(extras); }

    Result<void> write(const std::filesystem::path& dir) const;

private:
    int addBufferView(const void* data, std::size_t bytes, int target);
    int addAccessor(int view, int component_type, std::size_t count, const char* type);
    template <typename T>
    int addAttribute(const std::vector<T>& values, std::size_t vertex_count, const char* type);
    int addIndices(const std::vector<std::uint32_t>& indices, std::size_t vertex_count);
    Json document() const;

    std::string m_stem;
    std::string m_scene_name;
    Json m_scene_extras;
    std::vector<std::uint8_t> m_bin;
    std::vector<Image> m_images;
    std::vector<std::string> m_extensions;
    Json m_samplers = Json::array();
    Json m_textures = Json::array();
    Json m_materials = Json::array();
    Json m_lights = Json::array();
    Json m_accessors = Json::array();
    Json m_buffer_views = Json::array();
    Json m_meshes = Json::array();
    Json m_nodes = Json::array();
    Json m_roots = Json::array();
};

}  // namespace lantern::scenegen
