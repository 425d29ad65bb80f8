// Meshes: glTF primitives to triangle lists of Vertex in the shared arrays.
#include <algorithm>
#include <cmath>
#include <compare>
#include <limits>
#include <map>
#include <numeric>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "scene/GltfInternal.h"

namespace lantern::gltf {
namespace {

constexpr uint32_t kVec2 = 1u << 2;
constexpr uint32_t kVec3 = 1u << 3;
constexpr uint32_t kVec4 = 1u << 4;

// One primitive on its way into SceneData: its own vertices, triangle list.
struct Built {
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
    bool has_normal = false;
    bool has_tangent = false;
};

// Reads one optional attribute; false when the primitive does not have it.
Result<bool> readAttribute(const LoadContext& ctx, const tinygltf::Primitive& primitive,
                           const std::string& name, const std::string& label,
                           uint32_t allowed_components, size_t vertex_count, FloatAccessor& out) {
    auto found = primitive.attributes.find(name);
    if (found == primitive.attributes.end()) return false;
    // COLOR_0 integers are unorm by definition, whatever the flag says.
    const bool force_normalized = name == "COLOR_0";
    auto read = readFloatAccessor(ctx, found->second, name + " of " + label, allowed_components,
                                  force_normalized);
    if (!read) return makeError(read.error());
    if (read->count != vertex_count) {
        return ctx.fail(
            indexed("accessors", size_t(found->second)) + " (" + name + " of " + label + ")",
            "count " + std::to_string(read->count) + " differs from POSITION count " +
                std::to_string(vertex_count));
    }
    out = std::move(*read);
    return true;
}

glm::vec3 unitOr(const glm::vec3& v, const glm::vec3& fallback) {
    const float length = glm::length(v);
    return std::isfinite(length) && length > 0.0f ? v / length : fallback;
}

// The attribute arrays of one primitive; null = absent.
struct Sources {
    const FloatAccessor* position = nullptr;
    const FloatAccessor* normal = nullptr;
    const FloatAccessor* tangent = nullptr;
    const FloatAccessor* uv0 = nullptr;
    const FloatAccessor* uv1 = nullptr;
    const FloatAccessor* color = nullptr;
};

// Copies the attribute arrays into Vertex, normalising directions.
void fillVertices(const Sources& sources, Built& built) {
    const auto& [position, normal, tangent, uv0, uv1, color] = sources;
    for (size_t i = 0; i < built.vertices.size(); ++i) {
        Vertex& v = built.vertices[i];
        const float* p = &position->values[i * 3];
        v.position = glm::vec3(p[0], p[1], p[2]);
        if (normal) {
            const float* n = &normal->values[i * 3];
            v.normal = unitOr(glm::vec3(n[0], n[1], n[2]), glm::vec3(0.0f, 0.0f, 1.0f));
        }
        if (tangent) {
            const float* t = &tangent->values[i * 4];
            const glm::vec3 xyz = unitOr(glm::vec3(t[0], t[1], t[2]), anyOrthogonal(v.normal));
            v.tangent = glm::vec4(xyz, t[3] < 0.0f ? -1.0f : 1.0f);
        }
        if (uv0) v.uv0 = glm::vec2(uv0->values[i * 2], uv0->values[i * 2 + 1]);
        if (uv1) v.uv1 = glm::vec2(uv1->values[i * 2], uv1->values[i * 2 + 1]);
        if (color) {
            const float* c = &color->values[i * color->components];
            v.color = glm::vec4(c[0], c[1], c[2], color->components == 4 ? c[3] : 1.0f);
        }
    }
}

Result<void> readVertices(const LoadContext& ctx, const tinygltf::Primitive& primitive,
                          const std::string& label, Built& built) {
    auto position_attribute = primitive.attributes.find("POSITION");
    if (position_attribute == primitive.attributes.end()) {
        return ctx.fail(label + ".attributes", "no POSITION attribute");
    }
    auto position =
        readFloatAccessor(ctx, position_attribute->second, "POSITION of " + label, kVec3, false);
    if (!position) return makeError(position.error());
    for (size_t i = 0; i < position->values.size(); ++i) {
        if (!std::isfinite(position->values[i])) {
            return ctx.fail(indexed("accessors", size_t(position_attribute->second)) +
                                " (POSITION of " + label + ")",
                            "element " + std::to_string(i / 3) + " is not finite");
        }
    }
    const size_t count = position->count;
    struct Optional {
        const char* name;
        uint32_t allowed;
        FloatAccessor data;
        bool present = false;
    };
    Optional optional[] = {{"NORMAL", kVec3, {}},
                           {"TANGENT", kVec4, {}},
                           {"TEXCOORD_0", kVec2, {}},
                           {"TEXCOORD_1", kVec2, {}},
                           {"COLOR_0", kVec3 | kVec4, {}}};
    for (auto& attribute : optional) {
        auto present = readAttribute(ctx, primitive, attribute.name, label, attribute.allowed,
                                     count, attribute.data);
        if (!present) return makeError(present.error());
        attribute.present = *present;
    }
    auto present = [&](size_t i) { return optional[i].present ? &optional[i].data : nullptr; };
    const Sources sources{&*position, present(0), present(1), present(2), present(3), present(4)};
    built.has_normal = optional[0].present;
    // glTF 3.7.2.1: without normals, provided tangents MUST be ignored (they
    // cannot match the flat normals that replace them).
    built.has_tangent = optional[1].present && built.has_normal;
    built.vertices.resize(count);
    fillVertices(sources, built);
    return {};
}

// Strips and fans become lists, with the vertex order the glTF spec gives
// (3.7.2.1), so the winding of every triangle is preserved.
std::vector<uint32_t> triangleList(int mode, const std::vector<uint32_t>& in) {
    if (mode == TINYGLTF_MODE_TRIANGLES) return in;
    std::vector<uint32_t> out;
    for (size_t i = 0; i + 2 < in.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            out.insert(out.end(), {in[i], in[i + 1 + i % 2], in[i + 2 - i % 2]});
        } else {
            out.insert(out.end(), {in[i + 1], in[i + 2], in[0]});
        }
    }
    return out;
}

Result<void> readTriangles(const LoadContext& ctx, const tinygltf::Primitive& primitive, int mode,
                           const std::string& label, Built& built) {
    std::vector<uint32_t> indices;
    if (primitive.indices >= 0) {
        auto read =
            readIndexAccessor(ctx, primitive.indices, "indices of " + label, built.vertices.size());
        if (!read) return makeError(read.error());
        indices = std::move(*read);
    } else {
        indices.resize(built.vertices.size());
        std::iota(indices.begin(), indices.end(), 0u);
    }
    built.indices = triangleList(mode, indices);
    if (built.indices.size() % 3 != 0) {
        ctx.warn(label + ": " + std::to_string(built.indices.size()) +
                 " triangle indices is not a multiple of 3; the last triangle is dropped");
        built.indices.resize(built.indices.size() / 3 * 3);
    }
    return {};
}

// The UV set the normal map reads, so generated tangents follow that mapping.
uint32_t tangentUvSet(const SceneData& scene, int material) {
    if (material < 0) return 0;
    const TextureRef& normal = scene.materials[size_t(material)].normal;
    return normal.image >= 0 ? normal.tex_coord : 0;
}

PrimitiveData appendPrimitive(Built& built, int material, SceneData& scene) {
    PrimitiveData data;
    data.first_index = uint32_t(scene.indices.size());
    data.index_count = uint32_t(built.indices.size());
    data.vertex_offset = uint32_t(scene.vertices.size());
    data.vertex_count = uint32_t(built.vertices.size());
    data.material = material;
    data.bounds_min = glm::vec3(std::numeric_limits<float>::max());
    data.bounds_max = glm::vec3(std::numeric_limits<float>::lowest());
    for (const Vertex& v : built.vertices) {
        data.bounds_min = glm::min(data.bounds_min, v.position);
        data.bounds_max = glm::max(data.bounds_max, v.position);
    }
    scene.vertices.insert(scene.vertices.end(), built.vertices.begin(), built.vertices.end());
    scene.indices.insert(scene.indices.end(), built.indices.begin(), built.indices.end());
    return data;
}

// Modes we cannot draw as triangles are skipped, not fatal: the rest of the
// asset still renders.
bool drawableMode(const LoadContext& ctx, int mode, const std::string& label) {
    if (mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
        mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        return true;
    }
    ctx.warn(label + ": mode " + std::to_string(mode) +
             " (points or lines) is not rendered; primitive skipped");
    return false;
}

// Primitives that name the same accessors share one copy of the geometry and
// differ only in material (MetalRoughSpheresNoTextures: 98 spheres, one mesh).
struct GeometryKey {
    std::map<std::string, int> attributes;
    int indices = -1;
    int mode = 0;
    uint32_t tangent_uv_set = 0;  // generated tangents depend on it
    auto operator<=>(const GeometryKey&) const = default;
};
using GeometryCache = std::map<GeometryKey, PrimitiveData>;

Result<void> convertPrimitive(const LoadContext& ctx, const tinygltf::Primitive& primitive,
                              const std::string& label, GeometryCache& cache, SceneData& scene,
                              MeshData& mesh) {
    const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
    if (!drawableMode(ctx, mode, label)) return {};
    if (auto problem = rangeProblem(primitive.material, scene.materials.size(), "materials");
        primitive.material >= 0 && !problem.empty()) {
        return ctx.fail(label + ".material", problem);
    }
    const uint32_t uv_set = tangentUvSet(scene, primitive.material);
    GeometryKey key{primitive.attributes, primitive.indices, mode, uv_set};
    if (auto found = cache.find(key); found != cache.end()) {
        PrimitiveData shared = found->second;
        shared.material = primitive.material;
        mesh.primitives.push_back(uint32_t(scene.primitives.size()));
        scene.primitives.push_back(shared);
        return {};
    }
    Built built;
    if (auto read = readVertices(ctx, primitive, label, built); !read) return read;
    if (auto read = readTriangles(ctx, primitive, mode, label, built); !read) return read;
    if (built.indices.empty()) {
        ctx.warn(label + " has no triangles; primitive skipped");
        return {};
    }
    if (!built.has_normal) unweldWithFlatNormals(built.vertices, built.indices);
    if (!built.has_tangent) generateTangents(built.vertices, built.indices, uv_set);
    // Scene-wide: each accessor is capped, but many primitives can each add their
    // own copy of one (their geometry differs in mode or indices).
    // PrimitiveData holds 32-bit offsets, whatever a caller's limits say.
    constexpr uint64_t kOffsets = std::numeric_limits<uint32_t>::max();
    const uint64_t max_vertices = std::min(ctx.limits.max_scene_vertices, kOffsets);
    const uint64_t max_indices = std::min(ctx.limits.max_scene_indices, kOffsets);
    const uint64_t vertices = scene.vertices.size() + built.vertices.size();
    const uint64_t indices = scene.indices.size() + built.indices.size();
    if (vertices > max_vertices) {
        return ctx.fail(label, "would bring the scene to " + std::to_string(vertices) +
                                   " vertices, over the limit of " + std::to_string(max_vertices));
    }
    if (indices > max_indices) {
        return ctx.fail(label, "would bring the scene to " + std::to_string(indices) +
                                   " indices, over the limit of " + std::to_string(max_indices));
    }
    mesh.primitives.push_back(uint32_t(scene.primitives.size()));
    scene.primitives.push_back(appendPrimitive(built, primitive.material, scene));
    cache.emplace(std::move(key), scene.primitives.back());
    return {};
}

}  // namespace

Result<void> convertMeshes(const LoadContext& ctx, SceneData& scene) {
    GeometryCache cache;
    for (size_t m = 0; m < ctx.model.meshes.size(); ++m) {
        const auto& mesh = ctx.model.meshes[m];
        MeshData data;
        data.name = mesh.name;
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const std::string label = indexed("meshes", m) + indexed(".primitives", p);
            auto converted = convertPrimitive(ctx, mesh.primitives[p], label, cache, scene, data);
            if (!converted) return converted;
        }
        scene.meshes.push_back(std::move(data));
    }
    return {};
}

}  // namespace lantern::gltf
