// tools/scenegen's arena: what it writes must match game::makeArenaLayout shape for
// shape (the game collides with the layout, players see the glTF), carry the
// materials the renderer looks for by name, stay light at scale 1 and pass a
// million triangles at scale 8, and pass the Khronos glTF validator.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "GpuTestUtil.h"
#include "ScenegenTestUtil.h"
#include "game/ArenaLayout.h"

using namespace lantern::test;
using lantern::game::ArenaShape;
using lantern::game::ShapeKind;
using lantern::game::SurfaceKind;

namespace {

constexpr float kCentimetre = 0.01f;

glm::vec3 vec3Of(const json& node, const char* key, glm::vec3 fallback) {
    if (!node.contains(key)) return fallback;
    const json& v = node[key];
    return glm::vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
}

glm::quat rotationOf(const json& node) {
    if (!node.contains("rotation")) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    const json& r = node["rotation"];  // glTF order: x, y, z, w
    return glm::quat(r[3].get<float>(), r[0].get<float>(), r[1].get<float>(), r[2].get<float>());
}

int nodeNamed(const json& doc, const std::string& name) {
    const json& nodes = doc["nodes"];
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i].value("name", "") == name) return static_cast<int>(i);
    }
    return -1;
}

int materialNamed(const json& doc, const std::string& name) {
    const json& materials = doc["materials"];
    for (std::size_t i = 0; i < materials.size(); ++i) {
        if (materials[i].value("name", "") == name) return static_cast<int>(i);
    }
    return -1;
}

// The local bounds of every primitive of a mesh, from the POSITION min/max.
std::array<glm::vec3, 2> meshBounds(const json& doc, const json& mesh) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const json& p : mesh["primitives"]) {
        const json& a = doc["accessors"][p["attributes"]["POSITION"].get<int>()];
        lo = glm::min(lo, vec3Of(a, "min", lo));
        hi = glm::max(hi, vec3Of(a, "max", hi));
    }
    return {lo, hi};
}

// The world-space box around a local box moved by (translation, rotation).
std::array<glm::vec3, 2> worldBounds(glm::vec3 lo, glm::vec3 hi, glm::vec3 t, glm::quat r) {
    glm::vec3 wlo(1e30f), whi(-1e30f);
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                          (corner & 4) ? hi.z : lo.z);
        const glm::vec3 w = t + r * p;
        wlo = glm::min(wlo, w);
        whi = glm::max(whi, w);
    }
    return {wlo, whi};
}

bool near(glm::vec3 a, glm::vec3 b, float tolerance) {
    return glm::all(glm::lessThanEqual(glm::abs(a - b), glm::vec3(tolerance)));
}

const char* expectedMaterial(const ArenaShape& shape) {
    switch (shape.surface) {
        case SurfaceKind::Stone:
            return shape.kind == ShapeKind::Box ? "stone_wall_baked" : "stone";
        case SurfaceKind::Wood:
            return "wood";
        case SurfaceKind::Metal:
            return "hammered_steel";
        case SurfaceKind::Plaster:
            return "plaster";
    }
    return "";
}

// One root node per shape: its name, its mesh's name, its place, its turn about +Y
// (the game's convention: local +X goes to (cos, 0, -sin)), and its bounds.
void checkSolid(const json& doc, const std::set<int>& roots, const ArenaShape& shape) {
    INFO(shape.name);
    const int index = nodeNamed(doc, shape.name);
    REQUIRE(index >= 0);
    CHECK(roots.count(index) == 1);
    const json& node = doc["nodes"][index];
    REQUIRE(node.contains("mesh"));
    const json& mesh = doc["meshes"][node["mesh"].get<int>()];
    CHECK(mesh["name"] == shape.name);
    CHECK(near(vec3Of(node, "scale", glm::vec3(1.0f)), glm::vec3(1.0f), 1e-6f));
    const glm::vec3 t = vec3Of(node, "translation", glm::vec3(0.0f));
    const glm::quat r = rotationOf(node);
    CHECK(near(t, shape.center, kCentimetre));
    const float c = std::cos(shape.rotation_y), s = std::sin(shape.rotation_y);
    CHECK(near(r * glm::vec3(1, 0, 0), glm::vec3(c, 0, -s), 1e-3f));
    CHECK(near(r * glm::vec3(0, 1, 0), glm::vec3(0, 1, 0), 1e-3f));
    const glm::vec3 half =
        shape.kind == ShapeKind::Cylinder
            ? glm::vec3(shape.half_extents.x, shape.half_extents.y, shape.half_extents.x)
            : shape.half_extents;
    const auto [lo, hi] = meshBounds(doc, mesh);
    CHECK(near(lo, -half, kCentimetre));
    CHECK(near(hi, half, kCentimetre));
    const glm::quat shape_turn = glm::angleAxis(shape.rotation_y, glm::vec3(0, 1, 0));
    const auto [want_lo, want_hi] = worldBounds(-half, half, shape.center, shape_turn);
    const auto [got_lo, got_hi] = worldBounds(lo, hi, t, r);
    CHECK(near(got_lo, want_lo, kCentimetre));
    CHECK(near(got_hi, want_hi, kCentimetre));
    const json& material = doc["materials"][mesh["primitives"][0]["material"].get<int>()];
    CHECK(material["name"] == expectedMaterial(shape));
}

// A lantern post stands at the layout's base (its group does not move), its pole is
// the game's cylinder at the widest, and its lamp's centre hangs at the post's height.
void checkPost(const json& doc, const std::string& name, const lantern::game::LanternPost& post) {
    INFO(name);
    const int node = nodeNamed(doc, name), pole = nodeNamed(doc, name + "_pole");
    const int arm = nodeNamed(doc, name + "_arm"), lamp = nodeNamed(doc, name + "_lamp");
    REQUIRE(node >= 0);
    REQUIRE(pole >= 0);
    REQUIRE(arm >= 0);
    REQUIRE(lamp >= 0);
    CHECK(near(vec3Of(doc["nodes"][node], "translation", glm::vec3(0.0f)), post.base, kCentimetre));
    const auto [lo, hi] = meshBounds(doc, doc["meshes"][doc["nodes"][pole]["mesh"].get<int>()]);
    CHECK(near(lo, glm::vec3(-post.radius, 0.0f, -post.radius), 1e-3f));
    CHECK(near(glm::vec3(hi.x, 0.0f, hi.z), glm::vec3(post.radius, 0.0f, post.radius), 1e-3f));
    const json& lamp_node = doc["nodes"][lamp];
    const auto lamp_box = meshBounds(doc, doc["meshes"][lamp_node["mesh"].get<int>()]);
    const float hook = vec3Of(doc["nodes"][arm], "translation", glm::vec3(0.0f)).y +
                       vec3Of(lamp_node, "translation", glm::vec3(0.0f)).y;
    CHECK(hook + 0.5f * (lamp_box[0].y + lamp_box[1].y) ==
          doctest::Approx(post.height).epsilon(0.005));
}

// Triangles drawn: every node's mesh counted once per node that draws it.
std::size_t drawnTriangles(const json& doc) {
    std::size_t total = 0;
    for (const json& node : doc["nodes"]) {
        if (!node.contains("mesh")) continue;
        for (const json& p : doc["meshes"][node["mesh"].get<int>()]["primitives"]) {
            const int accessor = p.contains("indices") ? p["indices"].get<int>()
                                                       : p["attributes"]["POSITION"].get<int>();
            total += doc["accessors"][accessor]["count"].get<std::size_t>() / 3;
        }
    }
    return total;
}

}  // namespace

TEST_CASE("scenegen: every layout solid is one node with its name, place and bounds") {
    for (std::uint32_t scale : {1u, 2u}) {
        INFO("scale " << scale);
        const Generated generated("solids_" + std::to_string(scale),
                                  "--seed 42 --scale " + std::to_string(scale));
        const json doc = loadAsset(generated.dir()).doc;
        const lantern::game::ArenaLayout layout = lantern::game::makeArenaLayout(42, scale);
        REQUIRE_FALSE(layout.solids.empty());
        const json& scene = doc["scenes"][0];
        CHECK(scene["extras"]["lantern_arena"]["seed"] == 42);
        CHECK(scene["extras"]["lantern_arena"]["scale"] == scale);
        const std::set<int> roots(scene["nodes"].begin(), scene["nodes"].end());
        for (const ArenaShape& shape : layout.solids) checkSolid(doc, roots, shape);
        const int group = nodeNamed(doc, "lantern_posts");
        REQUIRE(group >= 0);
        CHECK_FALSE(doc["nodes"][group].contains("translation"));
        for (std::size_t k = 0; k < layout.lantern_posts.size(); ++k) {
            checkPost(doc, "lantern_post_" + std::to_string(k), layout.lantern_posts[k]);
        }
    }
}

TEST_CASE("scenegen: the pool holds water the renderer can find, lanterns are glass") {
    const Generated generated("water", "--seed 42");
    const json doc = loadAsset(generated.dir()).doc;
    const lantern::game::ArenaLayout layout = lantern::game::makeArenaLayout(42, 1);
    const int water = materialNamed(doc, "water");
    REQUIRE(water >= 0);
    const json& w = doc["materials"][water];
    CHECK(w["extras"]["lantern_water"] == true);
    CHECK(w["alphaMode"] == "BLEND");
    CHECK(w["pbrMetallicRoughness"]["roughnessFactor"].get<float>() == doctest::Approx(0.05));
    CHECK(w["pbrMetallicRoughness"]["baseColorFactor"][3].get<float>() == doctest::Approx(0.6));
    // The water surface: the pool's rectangle, 5 cm below the paving.
    const int pool = nodeNamed(doc, "pool"), surface = nodeNamed(doc, "water");
    REQUIRE(pool >= 0);
    REQUIRE(surface >= 0);
    const json& pool_node = doc["nodes"][pool];
    CHECK(near(vec3Of(pool_node, "translation", glm::vec3(0.0f)), layout.pool_center, 1e-4f));
    const json& water_node = doc["nodes"][surface];
    CHECK(vec3Of(water_node, "translation", glm::vec3(0.0f)).y == doctest::Approx(-0.05));
    const json& water_mesh = doc["meshes"][water_node["mesh"].get<int>()];
    CHECK(water_mesh["primitives"][0]["material"] == water);
    const auto [lo, hi] = meshBounds(doc, water_mesh);
    const glm::vec3 half(layout.pool_half_size.x, 0.0f, layout.pool_half_size.y);
    CHECK(near(lo, -half, kCentimetre));
    CHECK(near(hi, half, kCentimetre));
    const auto basin = meshBounds(doc, doc["meshes"][pool_node["mesh"].get<int>()]);
    CHECK(basin[0].y == doctest::Approx(-layout.pool_depth));

    const int glass = materialNamed(doc, "lantern_glass");
    REQUIRE(glass >= 0);
    const json& g = doc["materials"][glass];
    CHECK(g["extensions"]["KHR_materials_transmission"]["transmissionFactor"].get<float>() ==
          doctest::Approx(0.9));
    CHECK(g["alphaMode"] == "BLEND");
    const int glow = materialNamed(doc, "lantern_glow");
    REQUIRE(glow >= 0);
    CHECK(doc["materials"][glow]["extensions"].contains("KHR_materials_emissive_strength"));
}

TEST_CASE("scenegen: props.gltf holds the avatar, a firefly and a hand lantern") {
    const Generated generated("props", "");
    const json doc = loadAsset(generated.dir(), "props").doc;
    const std::set<int> roots(doc["scenes"][0]["nodes"].begin(), doc["scenes"][0]["nodes"].end());
    std::array<std::array<glm::vec3, 2>, 3> bounds;
    const char* names[] = {"avatar", "firefly", "lantern"};
    for (int k = 0; k < 3; ++k) {
        INFO(names[k]);
        const int node = nodeNamed(doc, names[k]);
        REQUIRE(node >= 0);
        CHECK(roots.count(node) == 1);
        const json& mesh = doc["meshes"][doc["nodes"][node]["mesh"].get<int>()];
        CHECK(mesh["name"] == names[k]);
        bounds[static_cast<std::size_t>(k)] = meshBounds(doc, mesh);
    }
    // Avatar: 1.7 m from its feet at the origin, two materials.
    CHECK(bounds[0][0].y == doctest::Approx(0.0).epsilon(0.001));
    CHECK(bounds[0][1].y == doctest::Approx(1.7).epsilon(0.001));
    const json& avatar = doc["meshes"][doc["nodes"][nodeNamed(doc, "avatar")]["mesh"].get<int>()];
    REQUIRE(avatar["primitives"].size() == 2);
    CHECK(avatar["primitives"][0]["material"] != avatar["primitives"][1]["material"]);
    // Firefly: 6 cm round its centre, glowing.
    CHECK(near(bounds[1][0], glm::vec3(-0.06f), 1e-3f));
    CHECK(near(bounds[1][1], glm::vec3(0.06f), 1e-3f));
    const json& firefly = doc["materials"][materialNamed(doc, "firefly_glow")];
    CHECK(firefly["extensions"].contains("KHR_materials_emissive_strength"));
    // Hand lantern: hangs 25 cm below its handle, glazed with lantern_glass.
    CHECK(bounds[2][1].y == doctest::Approx(0.0));
    CHECK(bounds[2][0].y == doctest::Approx(-0.25).epsilon(0.01));
    CHECK(materialNamed(doc, "lantern_glass") >= 0);
    CHECK(materialNamed(doc, "lantern_glow") >= 0);
}

TEST_CASE("scenegen: scale 1 stays light and scale 8 passes a million triangles") {
    const Generated light("tris_1", "");
    const std::size_t play = drawnTriangles(loadAsset(light.dir()).doc);
    const Generated heavy("tris_8", "--scale 8");
    const std::size_t bench = drawnTriangles(json::parse(readFile(heavy.dir() / "scene.gltf")));
    MESSAGE("triangles: scale 1 " << play << ", scale 8 " << bench);
    CHECK(play < 200000u);
    CHECK(bench >= 1000000u);
}

TEST_CASE("scenegen: the Khronos glTF validator reports no errors on every file written") {
    // The build's own output, and a heavier scene; node and the validator are
    // installed by tools/lantern.sh setup, and their absence fails here.
    const fs::path defaults = fs::path(LANTERN_BINARY_DIR) / "content" / "default";
    const Generated scaled("validate", "--scale 2");
    const std::vector<fs::path> files = {defaults / "scene.gltf", defaults / "props.gltf",
                                         scaled.dir() / "scene.gltf", scaled.dir() / "props.gltf"};
    std::string command = "node \"" LANTERN_SOURCE_DIR "/tools/validate-gltf.mjs\"";
    for (const fs::path& file : files) {
        REQUIRE_MESSAGE(fs::exists(file), file.string());
        command += " \"" + file.string() + "\"";
    }
    const ProcessResult result = runProgram(command);
    INFO("validator missing? run tools/lantern.sh setup");
    CHECK_MESSAGE(result.exit_code == 0, result.output);
}
