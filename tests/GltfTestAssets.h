// GltfTestAssets: small glTF files written by the tests themselves, so every
// loader path (and every way a file can be broken) is exercised without
// checking binary fixtures into the repository.
// Contract: test-only; a TempDir owns its folder and deletes it on destruction.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

namespace lantern::test {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kFloat = 5126;
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;

inline fs::path samplesDir() {
    return fs::path(LANTERN_SAMPLES_DIR);
}

class TempDir {
public:
    TempDir() {
        static std::atomic<int> counter{0};
        m_path = fs::temp_directory_path() /
                 ("lantern-gltf-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
        fs::remove_all(m_path);
        fs::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(m_path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const fs::path& path() const { return m_path; }

private:
    fs::path m_path;
};

inline void writeText(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

// Builds a one-buffer glTF: data goes into `bin`, each piece its own view.
struct AssetBuilder {
    json gltf = {{"asset", {{"version", "2.0"}}}};
    std::vector<uint8_t> bin;

    int addView(const void* data, size_t size, size_t stride = 0) {
        while (bin.size() % 4 != 0) bin.push_back(0);
        json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
        if (stride != 0) view["byteStride"] = stride;
        const auto* bytes = static_cast<const uint8_t*>(data);
        bin.insert(bin.end(), bytes, bytes + size);
        gltf["bufferViews"].push_back(view);
        return int(gltf["bufferViews"].size()) - 1;
    }

    int addAccessor(int view, int component_type, size_t count, const std::string& type,
                    size_t offset = 0, bool normalized = false) {
        json accessor = {{"componentType", component_type}, {"count", count}, {"type", type}};
        if (view >= 0) accessor["bufferView"] = view;
        if (offset != 0) accessor["byteOffset"] = offset;
        if (normalized) accessor["normalized"] = true;
        gltf["accessors"].push_back(accessor);
        return int(gltf["accessors"].size()) - 1;
    }

    template <typename T>
    int add(const std::vector<T>& values, int component_type, const std::string& type,
            size_t components, bool normalized = false) {
        const int view = addView(values.data(), values.size() * sizeof(T));
        return addAccessor(view, component_type, values.size() / components, type, 0, normalized);
    }

    // One mesh with one primitive, placed by one node in scene 0.
    json& addPrimitive(const json& attributes, int indices = -1, int mode = -1) {
        json primitive = {{"attributes", attributes}};
        if (indices >= 0) primitive["indices"] = indices;
        if (mode >= 0) primitive["mode"] = mode;
        gltf["meshes"].push_back({{"primitives", json::array({primitive})}});
        const int mesh = int(gltf["meshes"].size()) - 1;
        gltf["nodes"].push_back({{"mesh", mesh}});
        gltf["scenes"] = json::array({{{"nodes", json::array()}}});
        for (size_t n = 0; n < gltf["nodes"].size(); ++n) gltf["scenes"][0]["nodes"].push_back(n);
        gltf["scene"] = 0;
        return gltf["meshes"][size_t(mesh)]["primitives"][0];
    }

    fs::path writeGltf(const fs::path& dir, const std::string& name, bool write_bin = true) {
        json out = gltf;
        out["buffers"] = json::array({{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
        writeText(dir / (name + ".gltf"), out.dump(1));
        if (write_bin) {
            std::ofstream(dir / (name + ".bin"), std::ios::binary)
                .write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
        }
        return dir / (name + ".gltf");
    }

    fs::path writeGlb(const fs::path& dir, const std::string& name) const {
        json out = gltf;
        out["buffers"] = json::array({{{"byteLength", bin.size()}}});
        std::string text = out.dump();
        while (text.size() % 4 != 0) text.push_back(' ');
        std::vector<uint8_t> payload = bin;
        while (payload.size() % 4 != 0) payload.push_back(0);
        std::vector<uint8_t> glb;
        auto put32 = [&glb](uint32_t v) {
            for (int i = 0; i < 4; ++i) glb.push_back(uint8_t(v >> (8 * i)));
        };
        put32(0x46546C67);  // "glTF"
        put32(2);
        put32(uint32_t(12 + 8 + text.size() + 8 + payload.size()));
        put32(uint32_t(text.size()));
        put32(0x4E4F534A);  // "JSON"
        glb.insert(glb.end(), text.begin(), text.end());
        put32(uint32_t(payload.size()));
        put32(0x004E4942);  // "BIN\0"
        glb.insert(glb.end(), payload.begin(), payload.end());
        std::ofstream(dir / (name + ".glb"), std::ios::binary)
            .write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
        return dir / (name + ".glb");
    }
};

// A unit quad in the XY plane facing +Z: 4 vertices, 2 triangles, UVs with
// glTF's V-down convention (v = 0 at the top edge), u16 indices.
inline AssetBuilder quadAsset(bool with_normals = false) {
    AssetBuilder asset;
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const std::vector<float> uvs = {0, 1, 1, 1, 1, 0, 0, 0};
    const std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
    json attributes = {{"POSITION", asset.add(positions, kFloat, "VEC3", 3)},
                       {"TEXCOORD_0", asset.add(uvs, kFloat, "VEC2", 2)}};
    if (with_normals) {
        const std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
        attributes["NORMAL"] = asset.add(normals, kFloat, "VEC3", 3);
    }
    asset.gltf["accessors"][0]["min"] = {0, 0, 0};
    asset.gltf["accessors"][0]["max"] = {1, 1, 0};
    asset.addPrimitive(attributes, asset.add(indices, kUnsignedShort, "SCALAR", 1));
    return asset;
}

// A textured material whose image is a copy of a sample PNG next to the file.
inline void addTexturedMaterial(AssetBuilder& asset, const fs::path& dir) {
    fs::copy_file(samplesDir() / "BoxTextured" / "CesiumLogoFlat.png", dir / "logo.png",
                  fs::copy_options::overwrite_existing);
    asset.gltf["images"] = json::array({{{"uri", "logo.png"}}});
    asset.gltf["samplers"] = json::array({{{"magFilter", 9728}, {"wrapS", 33071}}});
    asset.gltf["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
    asset.gltf["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                      {"normalTexture", {{"index", 0}, {"scale", 0.5}}}}});
    asset.gltf["meshes"][0]["primitives"][0]["material"] = 0;
}

}  // namespace lantern::test
