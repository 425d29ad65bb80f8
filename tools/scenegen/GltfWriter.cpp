#include "GltfWriter.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <stb_image_write.h>

namespace lantern::scenegen {
namespace {

// glTF buffers are little-endian; the vertex arrays are copied byte for byte.
static_assert(std::endian::native == std::endian::little);

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kFloat = 5126;
// The spec reserves the largest index value (primitive restart), so 16-bit
// indices address at most 65535 vertices.
constexpr std::size_t kMaxShortIndexedVertices = 65535;

Json vec(glm::vec3 v) {
    return Json::array({v.x, v.y, v.z});
}

void appendPng(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(context);
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    out->insert(out->end(), bytes, bytes + size);
}

Result<void> writeFile(const std::filesystem::path& path, const void* data, std::size_t bytes) {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    file.close();
    if (!file) return makeError(path.string() + ": cannot write");
    return {};
}

}  // namespace

int GltfWriter::addSampler(Json sampler) {
    m_samplers.push_back(std::move(sampler));
    return static_cast<int>(m_samplers.size()) - 1;
}

int GltfWriter::addTexture(Image image, int sampler) {
    const auto same_name = [&](const Image& other) { return other.name == image.name; };
    if (std::any_of(m_images.begin(), m_images.end(), same_name)) {
        throw std::logic_error("scenegen: image name used twice: " + image.name);
    }
    const std::size_t expected = static_cast<std::size_t>(image.width) *
                                 static_cast<std::size_t>(image.height) *
                                 static_cast<std::size_t>(image.channels);
    if (image.width <= 0 || image.pixels.size() != expected) {
        throw std::logic_error("scenegen: image " + image.name + " has the wrong pixel count");
    }
    m_images.push_back(std::move(image));
    const int source = static_cast<int>(m_images.size()) - 1;
    m_textures.push_back(Json{{"sampler", sampler}, {"source", source}});
    return static_cast<int>(m_textures.size()) - 1;
}

int GltfWriter::addMaterial(Json material) {
    m_materials.push_back(std::move(material));
    return static_cast<int>(m_materials.size()) - 1;
}

int GltfWriter::addLight(Json light) {
    useExtension("KHR_lights_punctual");
    m_lights.push_back(std::move(light));
    return static_cast<int>(m_lights.size()) - 1;
}

void GltfWriter::useExtension(const std::string& name) {
    if (std::find(m_extensions.begin(), m_extensions.end(), name) == m_extensions.end()) {
        m_extensions.push_back(name);
    }
}

// Every view starts on a 4-byte boundary, which satisfies the alignment rule for
// all component types used here; accessors then sit at byteOffset 0 of their view.
int GltfWriter::addBufferView(const void* data, std::size_t bytes, int target) {
    while (m_bin.size() % 4 != 0) m_bin.push_back(0);
    const std::size_t offset = m_bin.size();
    m_bin.resize(offset + bytes);
    std::memcpy(m_bin.data() + offset, data, bytes);
    // One accessor per view and tightly packed, so byteStride is left out (allowed
    // for vertex views used by a single accessor).
    m_buffer_views.push_back(
        Json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}, {"target", target}});
    return static_cast<int>(m_buffer_views.size()) - 1;
}

int GltfWriter::addAccessor(int view, int component_type, std::size_t count, const char* type) {
    m_accessors.push_back(Json{{"bufferView", view},
                               {"byteOffset", 0},
                               {"componentType", component_type},
                               {"count", count},
                               {"type", type}});
    return static_cast<int>(m_accessors.size()) - 1;
}

template <typename T>
int GltfWriter::addAttribute(const std::vector<T>& values, std::size_t vertex_count,
                             const char* type) {
    if (values.empty()) return -1;
    if (values.size() != vertex_count) {
        throw std::logic_error(std::string("scenegen: attribute ") + type + " has " +
                               std::to_string(values.size()) + " values for " +
                               std::to_string(vertex_count) + " vertices");
    }
    static_assert(sizeof(T) % sizeof(float) == 0, "attributes are tightly packed floats");
    const int view = addBufferView(values.data(), values.size() * sizeof(T), kArrayBuffer);
    return addAccessor(view, kFloat, values.size(), type);
}

int GltfWriter::addIndices(const std::vector<std::uint32_t>& indices, std::size_t vertex_count) {
    if (indices.empty()) return -1;
    if (*std::max_element(indices.begin(), indices.end()) >= vertex_count) {
        throw std::logic_error("scenegen: index out of range");
    }
    int view = -1;
    int component_type = kUnsignedInt;
    if (vertex_count <= kMaxShortIndexedVertices) {
        const std::vector<std::uint16_t> narrow(indices.begin(), indices.end());
        view = addBufferView(narrow.data(), narrow.size() * 2, kElementArrayBuffer);
        component_type = kUnsignedShort;
    } else {
        view = addBufferView(indices.data(), indices.size() * 4, kElementArrayBuffer);
    }
    return addAccessor(view, component_type, indices.size(), "SCALAR");
}

Geometry GltfWriter::addGeometry(const MeshData& mesh) {
    const std::size_t count = mesh.vertexCount();
    if (count == 0 || (mesh.indices.empty() ? count : mesh.indices.size()) % 3 != 0) {
        throw std::logic_error("scenegen: a mesh needs whole triangles");
    }
    Geometry g;
    g.position = addAttribute(mesh.positions, count, "VEC3");
    glm::vec3 lo = mesh.positions.front(), hi = lo;
    for (const glm::vec3& p : mesh.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    // Exact float bounds: validators compare them with the stored values.
    m_accessors[static_cast<std::size_t>(g.position)]["min"] = vec(lo);
    m_accessors[static_cast<std::size_t>(g.position)]["max"] = vec(hi);
    g.normal = addAttribute(mesh.normals, count, "VEC3");
    g.tangent = addAttribute(mesh.tangents, count, "VEC4");
    g.uv0 = addAttribute(mesh.uv0, count, "VEC2");
    g.uv1 = addAttribute(mesh.uv1, count, "VEC2");
    g.color = addAttribute(mesh.colors, count, "VEC4");
    g.indices = addIndices(mesh.indices, count);
    return g;
}

int GltfWriter::addMesh(const std::string& name, const std::vector<Primitive>& primitives) {
    Json list = Json::array();
    for (const Primitive& p : primitives) {
        Json attributes = Json::object();
        const std::pair<const char*, int> named[] = {
            {"POSITION", p.geometry.position}, {"NORMAL", p.geometry.normal},
            {"TANGENT", p.geometry.tangent},   {"TEXCOORD_0", p.geometry.uv0},
            {"TEXCOORD_1", p.geometry.uv1},    {"COLOR_0", p.geometry.color}};
        for (const auto& [key, accessor] : named) {
            if (accessor >= 0) attributes[key] = accessor;
        }
        Json primitive{{"attributes", attributes}};
        if (p.geometry.indices >= 0) primitive["indices"] = p.geometry.indices;
        primitive["material"] = p.material;
        primitive["mode"] = 4;  // triangles
        list.push_back(std::move(primitive));
    }
    m_meshes.push_back(Json{{"name", name}, {"primitives", list}});
    return static_cast<int>(m_meshes.size()) - 1;
}

int GltfWriter::addNode(const NodeDesc& desc, int parent) {
    Json node{{"name", desc.name}};
    if (desc.translation != glm::vec3(0.0f)) node["translation"] = vec(desc.translation);
    if (desc.rotation != glm::quat(1.0f, 0.0f, 0.0f, 0.0f)) {
        const glm::quat q = glm::normalize(desc.rotation);
        node["rotation"] = Json::array({q.x, q.y, q.z, q.w});  // glTF order: x, y, z, w
    }
    if (desc.scale != glm::vec3(1.0f)) node["scale"] = vec(desc.scale);
    if (desc.mesh >= 0) node["mesh"] = desc.mesh;
    if (desc.light >= 0) node["extensions"]["KHR_lights_punctual"]["light"] = desc.light;
    m_nodes.push_back(std::move(node));
    const int index = static_cast<int>(m_nodes.size()) - 1;
    if (parent < 0) {
        m_roots.push_back(index);
    } else {
        m_nodes.at(static_cast<std::size_t>(parent))["children"].push_back(index);
    }
    return index;
}

Json GltfWriter::document() const {
    Json doc;
    doc["asset"] = Json{{"version", "2.0"}, {"generator", "lantern_scenegen"}};
    if (!m_extensions.empty()) doc["extensionsUsed"] = m_extensions;
    doc["scene"] = 0;
    Json scene{{"name", m_scene_name}, {"nodes", m_roots}};
    if (!m_scene_extras.is_null()) scene["extras"] = m_scene_extras;
    doc["scenes"] = Json::array({std::move(scene)});
    // The schema forbids empty top-level arrays: an asset without textures (props)
    // leaves those keys out.
    const auto put = [&doc](const char* key, const Json& list) {
        if (!list.empty()) doc[key] = list;
    };
    put("nodes", m_nodes);
    put("meshes", m_meshes);
    put("materials", m_materials);
    put("textures", m_textures);
    Json images = Json::array();
    for (const Image& image : m_images) {
        images.push_back(
            Json{{"name", image.name}, {"uri", image.name + ".png"}, {"mimeType", "image/png"}});
    }
    put("images", images);
    put("samplers", m_samplers);
    put("accessors", m_accessors);
    put("bufferViews", m_buffer_views);
    const std::size_t padded = (m_bin.size() + 3) / 4 * 4;
    doc["buffers"] = Json::array({Json{{"byteLength", padded}, {"uri", m_stem + ".bin"}}});
    if (!m_lights.empty()) doc["extensions"]["KHR_lights_punctual"]["lights"] = m_lights;
    return doc;
}

Result<void> GltfWriter::write(const std::filesystem::path& dir) const {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return makeError(dir.string() + ": cannot create: " + ec.message());
    std::vector<std::uint8_t> bin = m_bin;
    bin.resize((bin.size() + 3) / 4 * 4, 0);
    if (Result<void> r = writeFile(dir / (m_stem + ".bin"), bin.data(), bin.size()); !r) return r;
    for (const Image& image : m_images) {
        std::vector<std::uint8_t> png;
        const int stride = image.width * image.channels;
        if (stbi_write_png_to_func(appendPng, &png, image.width, image.height, image.channels,
                                   image.pixels.data(), stride) == 0) {
            return makeError(image.name + ".png: PNG encoding failed");
        }
        const std::filesystem::path path = dir / (image.name + ".png");
        if (Result<void> r = writeFile(path, png.data(), png.size()); !r) return r;
    }
    const std::string text = document().dump(2) + "\n";
    return writeFile(dir / (m_stem + ".gltf"), text.data(), text.size());
}

}  // namespace lantern::scenegen
