// Helpers for the scenegen tests: run the generator as the build does, and read
// its glTF files back as a loader would. Test thread only.
#pragma once

#include <doctest/doctest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

namespace lantern::test {

namespace fs = std::filesystem;
using nlohmann::json;

inline const fs::path kScenegen = fs::path(LANTERN_BINARY_DIR) / "tools" / "lantern_scenegen";

// The generator's output in a fresh directory, removed again when the test ends;
// the process id keeps parallel ctest runs apart.
class Generated {
public:
    // args: extra flags ("--seed 42 --scale 2"); empty = the build's defaults.
    Generated(const std::string& label, const std::string& args)
        : m_dir(fs::temp_directory_path() /
                ("lantern_scenegen_" + std::to_string(::getpid()) + "_" + label)) {
        fs::remove_all(m_dir);
        std::string command = "\"" + kScenegen.string() + "\" --out \"" + m_dir.string() + "\"";
        if (!args.empty()) command += " " + args;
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

inline std::string readFile(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

inline std::map<std::string, std::string> readAll(const fs::path& dir) {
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

// stem: "scene" (the arena) or "props".
inline Asset loadAsset(const fs::path& dir, const std::string& stem = "scene") {
    Asset asset;
    asset.doc = json::parse(readFile(dir / (stem + ".gltf")));
    asset.bin = readFile(dir / (stem + ".bin"));
    return asset;
}

inline glm::vec3 vec3At(const std::vector<float>& v, std::size_t i) {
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

inline void checkPrimitive(const Asset& asset, const json& p, TriangleStats& stats) {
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

}  // namespace lantern::test
