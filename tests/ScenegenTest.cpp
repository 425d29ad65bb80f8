// tools/scenegen: the generator is run as a program, exactly as the build runs
// it, and its files are checked as a loader would see them.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kScenegen = fs::path(LANTERN_BINARY_DIR) / "tools" / "lantern_scenegen";

// The generator's output in a fresh directory, removed again when the test ends;
// the process id keeps parallel ctest runs apart.
class Generated {
public:
    Generated(const std::string& label, const std::string& seed)
        : m_dir(fs::temp_directory_path() /
                ("lantern_scenegen_" + std::to_string(::getpid()) + "_" + label)) {
        fs::remove_all(m_dir);
        std::string command = "\"" + kScenegen.string() + "\" --out \"" + m_dir.string() + "\"";
        if (!seed.empty()) command += " --seed " + seed;
        REQUIRE_MESSAGE(std::system(command.c_str()) == 0, command);
    }
    ~Generated() {
        std::error_code ignored;
        fs::remove_all(m_dir, ignored);
    }
    Generated(const Generated&) = delete;
    Generated& operator=(const Generated&) = delete;

    const fs::path& dir() const { return m_dir; }

private:
    fs::path m_dir;
};

std::string readFile(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

std::map<std::string, std::string> readAll(const fs::path& dir) {
    std::map<std::string, std::string> files;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
        files[entry.path().filename().string()] = readFile(entry.path());
    }
    return files;
}

// Accessor data as floats (FLOAT accessors) or indices (integer accessors).
struct Asset {
    json doc;
    std::string bin;

    const json& accessor(int index) const { return doc["accessors"][index]; }

    const char* data(int index) const {
        const json& a = accessor(index);
        const json& view = doc["bufferViews"][a["bufferView"].get<int>()];
        return bin.data() + view.value("byteOffset", 0) + a.value("byteOffset", 0);
    }

    std::vector<float> floats(int index) const {
        const json& a = accessor(index);
        const std::size_t width = a["type"] == "VEC2" ? 2 : a["type"] == "VEC3" ? 3 : 4;
        std::vector<float> out(a["count"].get<std::size_t>() * width);
        std::memcpy(out.data(), data(index), out.size() * sizeof(float));
        return out;
    }

    std::vector<std::uint32_t> indices(int index) const {
        const json& a = accessor(index);
        std::vector<std::uint32_t> out(a["count"].get<std::size_t>());
        for (std::size_t i = 0; i < out.size(); ++i) {
            if (a["componentType"] == 5123) {
                std::uint16_t v = 0;
                std::memcpy(&v, data(index) + i * 2, 2);
                out[i] = v;
            } else {
                std::memcpy(&out[i], data(index) + i * 4, 4);
            }
        }
        return out;
    }
};

Asset loadAsset(const fs::path& dir) {
    Asset asset;
    asset.doc = json::parse(readFile(dir / "scene.gltf"));
    asset.bin = readFile(dir / "scene.bin");
    return asset;
}

glm::vec3 vec3At(const std::vector<float>& v, std::size_t i) {
    return glm::vec3(v[i * 3], v[i * 3 + 1], v[i * 3 + 2]);
}

// Wrong winding or a flipped tangent frame looks fine at a glance and wrong under
// every light, so both are checked on the decoded data.
struct TriangleStats {
    int wrong_winding = 0;
    int bad_tangent = 0;      // not unit, not orthogonal to N, or |w| != 1
    int wrong_bitangent = 0;  // cross(N, T) * w not towards decreasing v (image up)
    // A face flipped together with its normal passes the winding test; these don't:
    // a closed surface's area vectors sum to zero and enclose a positive volume.
    glm::vec3 area_sum{0.0f};
    float area = 0.0f;
    float volume = 0.0f;
};

void checkPrimitive(const Asset& asset, const json& p, TriangleStats& stats) {
    const json& attributes = p["attributes"];
    const std::vector<float> pos = asset.floats(attributes["POSITION"].get<int>());
    const std::vector<float> nrm = asset.floats(attributes["NORMAL"].get<int>());
    std::vector<std::uint32_t> idx;
    if (p.contains("indices")) {
        idx = asset.indices(p["indices"].get<int>());
    } else {
        for (std::uint32_t i = 0; i < pos.size() / 3; ++i) idx.push_back(i);
    }
    const bool framed = attributes.contains("TANGENT") && attributes.contains("TEXCOORD_0");
    const std::vector<float> tan =
        framed ? asset.floats(attributes["TANGENT"].get<int>()) : std::vector<float>{};
    const std::vector<float> uv =
        framed ? asset.floats(attributes["TEXCOORD_0"].get<int>()) : std::vector<float>{};
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        const std::uint32_t i0 = idx[t], i1 = idx[t + 1], i2 = idx[t + 2];
        const glm::vec3 e1 = vec3At(pos, i1) - vec3At(pos, i0);
        const glm::vec3 e2 = vec3At(pos, i2) - vec3At(pos, i0);
        const glm::vec3 smooth = vec3At(nrm, i0) + vec3At(nrm, i1) + vec3At(nrm, i2);
        const glm::vec3 face = glm::cross(e1, e2);
        if (glm::dot(face, smooth) <= 0.0f) ++stats.wrong_winding;
        stats.area_sum += face * 0.5f;
        stats.area += glm::length(face) * 0.5f;
        stats.volume +=
            glm::dot(vec3At(pos, i0), glm::cross(vec3At(pos, i1), vec3At(pos, i2))) / 6.0f;
        if (!framed) continue;
        const glm::vec2 d1(uv[i1 * 2] - uv[i0 * 2], uv[i1 * 2 + 1] - uv[i0 * 2 + 1]);
        const glm::vec2 d2(uv[i2 * 2] - uv[i0 * 2], uv[i2 * 2 + 1] - uv[i0 * 2 + 1]);
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (std::abs(det) < 1e-9f) continue;
        const glm::vec3 dp_dv = (e2 * d1.x - e1 * d2.x) / det;
        for (std::uint32_t v : {i0, i1, i2}) {
            const glm::vec3 n = vec3At(nrm, v);
            const glm::vec3 tangent(tan[v * 4], tan[v * 4 + 1], tan[v * 4 + 2]);
            const float w = tan[v * 4 + 3];
            if (std::abs(glm::length(tangent) - 1.0f) > 1e-3f ||
                std::abs(glm::dot(tangent, n)) > 1e-3f || std::abs(w) != 1.0f) {
                ++stats.bad_tangent;
            }
            if (glm::dot(glm::cross(n, tangent) * w, -dp_dv) <= 0.0f) ++stats.wrong_bitangent;
        }
    }
}

}  // namespace

TEST_CASE("scenegen: the same seed gives the same bytes, another seed others") {
    const Generated a("a", "42"), b("b", "42"), c("c", "43");
    const auto first = readAll(a.dir());
    const auto second = readAll(b.dir());
    const auto other = readAll(c.dir());
    REQUIRE(first.count("scene.gltf") == 1);
    REQUIRE(first.count("scene.bin") == 1);
    CHECK(first.size() > 2);  // and the PNGs
    REQUIRE(first.size() == second.size());
    for (const auto& [name, bytes] : first) {
        INFO(name);
        REQUIRE(second.count(name) == 1);
        CHECK(bytes == second.at(name));
    }
    CHECK(first != other);
    std::size_t total = 0;
    for (const auto& entry : first) total += entry.second.size();
    CHECK(total < 3u * 1024u * 1024u);
}

TEST_CASE("scenegen: the default scene has every feature the renderer tests need") {
    const Generated generated("features", "");
    const Asset asset = loadAsset(generated.dir());
    const json& doc = asset.doc;
    CHECK(doc["asset"]["version"] == "2.0");
    CHECK(doc["asset"]["generator"] == "lantern_scenegen");
    const auto used = doc["extensionsUsed"].get<std::vector<std::string>>();
    CHECK(std::count(used.begin(), used.end(), "KHR_lights_punctual") == 1);
    CHECK_FALSE(doc.contains("extensionsRequired"));

    int points = 0, directionals = 0;
    for (const json& light : doc["extensions"]["KHR_lights_punctual"]["lights"]) {
        if (light["type"] == "point") {
            ++points;
            CHECK(light.contains("range"));
        }
        if (light["type"] == "directional") ++directionals;
    }
    CHECK(points >= 8);
    CHECK(directionals == 1);

    std::set<std::string> alpha_modes;
    bool emissive = false;
    for (const json& m : doc["materials"]) {
        alpha_modes.insert(m.value("alphaMode", "OPAQUE"));
        emissive |= m.contains("emissiveFactor") &&
                    m["extensions"].contains("KHR_materials_emissive_strength");
    }
    CHECK(alpha_modes.count("MASK") == 1);
    CHECK(alpha_modes.count("BLEND") == 1);
    CHECK(emissive);

    bool uv1 = false, color = false, unindexed = false, occlusion_uv1 = false;
    for (const json& mesh : doc["meshes"]) {
        for (const json& p : mesh["primitives"]) {
            uv1 |= p["attributes"].contains("TEXCOORD_1");
            color |= p["attributes"].contains("COLOR_0");
            unindexed |= !p.contains("indices");
            const json& m = doc["materials"][p["material"].get<int>()];
            occlusion_uv1 |= p["attributes"].contains("TEXCOORD_1") &&
                             m.contains("occlusionTexture") &&
                             m["occlusionTexture"].value("texCoord", 0) == 1;
        }
    }
    CHECK(uv1);
    CHECK(color);
    CHECK(unindexed);
    CHECK(occlusion_uv1);

    // A node with children whose children have children: at least two levels.
    int deepest = 0;
    const json& nodes = doc["nodes"];
    for (const json& node : nodes) {
        for (const json& child : node.value("children", json::array())) {
            const int depth = nodes[child.get<int>()].contains("children") ? 2 : 1;
            deepest = std::max(deepest, depth);
        }
    }
    CHECK(deepest >= 2);
}

TEST_CASE("scenegen: buffers, views and accessors follow the glTF layout rules") {
    const Generated generated("layout", "");
    const Asset asset = loadAsset(generated.dir());
    const json& doc = asset.doc;
    REQUIRE(doc["buffers"].size() == 1);
    CHECK(doc["buffers"][0]["byteLength"].get<std::size_t>() == asset.bin.size());
    for (const json& view : doc["bufferViews"]) {
        const std::size_t offset = view.value("byteOffset", 0);
        CHECK(offset % 4 == 0);
        CHECK(offset + view["byteLength"].get<std::size_t>() <= asset.bin.size());
        CHECK((view["target"] == 34962 || view["target"] == 34963));
    }
    for (const json& a : doc["accessors"]) {
        const json& view = doc["bufferViews"][a["bufferView"].get<int>()];
        const int type = a["componentType"];
        const std::size_t component = type == 5123 ? 2 : 4;
        const std::size_t width = a["type"] == "SCALAR" ? 1
                                  : a["type"] == "VEC2" ? 2
                                  : a["type"] == "VEC3" ? 3
                                                        : 4;
        CHECK(a.value("byteOffset", 0) % component == 0);
        CHECK(a["count"].get<std::size_t>() * width * component <=
              view["byteLength"].get<std::size_t>());
    }
    for (const json& mesh : doc["meshes"]) {
        for (const json& p : mesh["primitives"]) {
            const json& position = doc["accessors"][p["attributes"]["POSITION"].get<int>()];
            CHECK(position.contains("min"));
            CHECK(position.contains("max"));
        }
    }
}

TEST_CASE("scenegen: triangles wind counter-clockwise and tangent frames are sound") {
    const Generated generated("winding", "");
    const Asset asset = loadAsset(generated.dir());
    for (const json& mesh : asset.doc["meshes"]) {
        for (const json& p : mesh["primitives"]) {
            INFO(mesh["name"].get<std::string>());
            TriangleStats stats;
            checkPrimitive(asset, p, stats);
            CHECK(stats.wrong_winding == 0);
            CHECK(stats.bad_tangent == 0);
            CHECK(stats.wrong_bitangent == 0);
            // Flat meshes face their local +Y or +Z; every other mesh is closed.
            const std::string name = mesh["name"];
            const glm::vec3 open = stats.area_sum / stats.area;
            if (name == "ground") {
                CHECK(open.y > 0.99f);
            } else if (name == "leaf_fence" || name == "glass_pane") {
                CHECK(open.z > 0.99f);
            } else {
                CHECK(glm::length(open) < 1e-4f);
                CHECK(stats.volume > 0.0f);
            }
        }
    }
}
