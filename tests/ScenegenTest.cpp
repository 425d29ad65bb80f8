// tools/scenegen: the generator is run as a program, exactly as the build runs
// it, and its files are checked as a loader would see them.
#include <doctest/doctest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "ScenegenTestUtil.h"

using namespace lantern::test;

namespace {

void checkLayoutRules(const Asset& asset) {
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

// Open meshes face their local +Y on the whole (floor, pool, water) or +Z (ivy);
// every other mesh is closed.
void checkSurface(const Asset& asset, const std::string& name, const json& primitive) {
    TriangleStats stats;
    checkPrimitive(asset, primitive, stats);
    CHECK(stats.wrong_winding == 0);
    CHECK(stats.bad_tangent == 0);
    CHECK(stats.wrong_bitangent == 0);
    const glm::vec3 open = stats.area_sum / stats.area;
    if (name == "ground" || name == "pool_basin" || name == "water") {
        CHECK(glm::normalize(open).y > 0.99f);
    } else if (name == "ivy") {
        CHECK(glm::normalize(open).z > 0.99f);
    } else {
        CHECK(glm::length(open) < 1e-4f);
        CHECK(stats.volume > 0.0f);
    }
}

}  // namespace

TEST_CASE("scenegen: the same seed gives the same bytes, another seed others") {
    const Generated a("a", "--seed 42"), b("b", "--seed 42"), c("c", "--seed 43");
    const auto first = readAll(a.dir());
    const auto second = readAll(b.dir());
    const auto other = readAll(c.dir());
    for (const char* name : {"scene.gltf", "scene.bin", "props.gltf", "props.bin"}) {
        REQUIRE(first.count(name) == 1);
    }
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
    CHECK(total < 4u * 1024u * 1024u);
}

TEST_CASE("scenegen: the default scene has every feature the renderer tests need") {
    const Generated generated("features", "");
    const Asset asset = loadAsset(generated.dir());
    const json& doc = asset.doc;
    CHECK(doc["asset"]["version"] == "2.0");
    CHECK(doc["asset"]["generator"] == "lantern_scenegen");
    const auto used = doc["extensionsUsed"].get<std::vector<std::string>>();
    for (const char* extension :
         {"KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_transmission"}) {
        CHECK(std::count(used.begin(), used.end(), extension) == 1);
    }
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
    for (const char* stem : {"scene", "props"}) {
        INFO(stem);
        checkLayoutRules(loadAsset(generated.dir(), stem));
    }
}

TEST_CASE("scenegen: triangles wind counter-clockwise and tangent frames are sound") {
    const Generated generated("winding", "");
    for (const char* stem : {"scene", "props"}) {
        const Asset asset = loadAsset(generated.dir(), stem);
        for (const json& mesh : asset.doc["meshes"]) {
            for (const json& p : mesh["primitives"]) {
                INFO(stem << ": " << mesh["name"].get<std::string>());
                checkSurface(asset, mesh["name"], p);
            }
        }
    }
}
