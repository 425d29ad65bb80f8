// SceneData: a loaded scene on the CPU, flattened and validated, ready to upload.
// Contract: plain data, no GPU handles; produced once by loadGltf() on the loading
// thread, then read-only. Everything the renderer needs is here, already checked:
// indices are in range, every texture index refers to textures[], every material
// index to materials[]. The renderer never re-validates.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace lantern {

// One interleaved vertex; the renderer's vertex layout (see shaders/shared/Gpu.h).
struct Vertex {
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 1.0f, 0.0f};
    glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};  // w = bitangent sign
    glm::vec2 uv0{0.0f};
    glm::vec2 uv1{0.0f};
    glm::vec4 color{1.0f};  // COLOR_0, linear, white when absent
};
static_assert(sizeof(Vertex) == 72);

enum class AlphaMode : uint32_t { Opaque = 0, Mask = 1, Blend = 2 };

enum class Filter : uint32_t { Nearest = 0, Linear = 1 };
enum class MipFilter : uint32_t { None = 0, Nearest = 1, Linear = 2 };
enum class Wrap : uint32_t { Repeat = 0, ClampToEdge = 1, MirroredRepeat = 2 };

struct SamplerData {
    Filter mag_filter = Filter::Linear;
    Filter min_filter = Filter::Linear;
    MipFilter mip_filter = MipFilter::Linear;
    Wrap wrap_s = Wrap::Repeat;
    Wrap wrap_t = Wrap::Repeat;
    bool operator==(const SamplerData&) const = default;
};

// Decoded pixels, always RGBA8. srgb says how the renderer must sample it: base
// colour and emissive textures are sRGB, every other map is linear data. An image
// that glTF uses both ways appears twice, once per colour space.
struct ImageData {
    std::string name;    // file name or "images[i]" for embedded ones
    std::string source;  // the glTF file it came from, and where in it ("images[3]
    std::string field;   // ('a.png')"): messages about this image name both
    uint32_t width = 0;
    uint32_t height = 0;
    bool srgb = false;
    std::vector<uint8_t> rgba;  // width * height * 4
};

// A glTF texture reference: image + sampler + which UV set it reads.
struct TextureRef {
    int32_t image = -1;      // index into SceneData::images, -1 = none
    int32_t sampler = -1;    // index into SceneData::samplers, -1 = default sampler
    uint32_t tex_coord = 0;  // 0 or 1
    float scale = 1.0f;      // normalTexture.scale or occlusionTexture.strength
};

struct MaterialData {
    std::string name;
    glm::vec4 base_color_factor{1.0f};
    glm::vec3 emissive_factor{0.0f};
    float emissive_strength = 1.0f;  // KHR_materials_emissive_strength
    float metallic_factor = 1.0f;
    float roughness_factor = 1.0f;
    float alpha_cutoff = 0.5f;
    AlphaMode alpha_mode = AlphaMode::Opaque;
    bool double_sided = false;
    float transmission = 0.0f;  // KHR_materials_transmission factor
    bool water = false;         // extras.lantern_water: animated waves, Fresnel reflection
    TextureRef base_color;
    TextureRef metallic_roughness;
    TextureRef normal;
    TextureRef occlusion;
    TextureRef emissive;
};

// A contiguous index range in SceneData::indices drawn with one material.
// Indices are relative to vertex_offset.
struct PrimitiveData {
    uint32_t first_index = 0;
    uint32_t index_count = 0;
    uint32_t vertex_offset = 0;
    uint32_t vertex_count = 0;
    int32_t material = -1;       // -1 = the default material (glTF spec)
    glm::vec3 bounds_min{0.0f};  // object space
    glm::vec3 bounds_max{0.0f};
};

struct MeshData {
    std::string name;
    std::vector<uint32_t> primitives;  // indices into SceneData::primitives
};

// One mesh placed in the world: the node hierarchy, flattened.
struct InstanceData {
    uint32_t mesh = 0;
    glm::mat4 world{1.0f};
    std::string node_name;
};

enum class LightType : uint32_t { Point = 0, Spot = 1, Directional = 2 };

// KHR_lights_punctual, placed in the world.
struct LightData {
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // world, the way light travels
    glm::vec3 color{1.0f};
    float intensity = 1.0f;  // candela (point/spot), lux (directional)
    float range = 0.0f;      // 0 = infinite (renderer picks a cutoff)
    float inner_cone = 0.0f;
    float outer_cone = 0.7853982f;
};

struct CameraData {
    std::string name;
    glm::mat4 world{1.0f};
    float yfov = 0.8f;  // radians
    float znear = 0.05f;
    float zfar = 0.0f;  // 0 = infinite
};

struct SceneData {
    std::string source;  // the file it came from
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
    std::vector<PrimitiveData> primitives;
    std::vector<MeshData> meshes;
    std::vector<InstanceData> instances;
    std::vector<MaterialData> materials;
    std::vector<ImageData> images;
    std::vector<SamplerData> samplers;
    std::vector<LightData> lights;
    std::vector<CameraData> cameras;
    glm::vec3 bounds_min{0.0f};  // world space, over all instances
    glm::vec3 bounds_max{0.0f};
};

}  // namespace lantern
