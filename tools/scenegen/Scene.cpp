#include "Scene.h"

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "Meshes.h"
#include "Random.h"
#include "SceneMaterials.h"

namespace lantern::scenegen {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr int kLanternPosts = 8;
constexpr float kLanternRingRadius = 9.0f;
// Point lights hang below their glowing lamp so the lamp's own mesh does not
// shadow them in renderers that trace or map shadows from every light.
constexpr float kLightBelowLamp = 0.2f;
constexpr float kLanternRange = 9.0f;

glm::quat yaw(float radians) {
    return glm::angleAxis(radians, glm::vec3(0.0f, 1.0f, 0.0f));
}

// Only baked surfaces read TEXCOORD_1; everything else leaves it out of the file.
MeshData withoutUv1(MeshData mesh) {
    mesh.uv1.clear();
    return mesh;
}

// Untextured materials read neither uvs nor tangents: leave them out too.
MeshData untextured(MeshData mesh) {
    mesh.uv0.clear();
    mesh.uv1.clear();
    mesh.tangents.clear();
    return mesh;
}

int singleMesh(GltfWriter& writer, const std::string& name, const MeshData& mesh, int material) {
    return writer.addMesh(name, {Primitive{writer.addGeometry(mesh), material}});
}

std::string numbered(const std::string& stem, int i) {
    return stem + "_" + std::to_string(i);
}

struct Shared {
    GltfWriter& writer;
    const CourtyardMaterials& materials;
    int lamp_mesh;  // one glowing lamp head, instanced by every lantern
};

// A lamp head at `at` under `parent`, with its warm point light just below it,
// moved by `away` too (wall lamps: off the wall, so it doesn't burn a hot spot).
void addLamp(Shared& s, Rng& rng, const std::string& name, int parent, glm::vec3 at,
             glm::vec3 away = glm::vec3(0.0f)) {
    const int lamp =
        s.writer.addNode({.name = name, .translation = at, .mesh = s.lamp_mesh}, parent);
    // One draw per statement: the order of evaluation of function arguments is
    // unspecified, and with it which value lands where.
    const float green = rng.range(0.66f, 0.74f);
    const float blue = rng.range(0.38f, 0.46f);
    const glm::vec3 warm(1.0f, green, blue);
    const int light = s.writer.addLight(Json{{"name", name},
                                             {"type", "point"},
                                             {"color", Json::array({warm.r, warm.g, warm.b})},
                                             {"intensity", rng.range(8.0f, 16.0f)},
                                             {"range", kLanternRange}});
    s.writer.addNode({.name = name + "_light",
                      .translation = glm::vec3(0, -kLightBelowLamp, 0) + away,
                      .light = light},
                     lamp);
}

void addGround(Shared& s) {
    // 256 px of paving (4 x 4 slabs) per 2 m: 0.5 m slabs, 15 repeats over 30 m.
    const MeshData plane = withoutUv1(makePlane(glm::vec2(30.0f), 12, 15.0f));
    s.writer.addNode(
        {.name = "ground", .mesh = singleMesh(s.writer, "ground", plane, s.materials.paving)});
}

void addWalls(Shared& s, Rng& rng) {
    struct Wall {
        const char* name;
        glm::vec3 size;
        glm::vec3 centre;
        std::array<glm::vec3, 2> lamps;  // local to the wall, on its face; zero = none
        glm::vec3 outward;               // the lamps' side of the wall
    };
    const std::array<Wall, 3> walls{{
        {"wall_north",
         {16.0f, 3.0f, 0.6f},
         {0.0f, 1.5f, -12.0f},
         {{{-4, 0.4f, 0.38f}, {4, 0.4f, 0.38f}}},
         {0, 0, 1}},
        {"wall_west",
         {0.6f, 2.5f, 10.0f},
         {-12.0f, 1.25f, -3.0f},
         {{{0.38f, 0.6f, -2.5f}, {0.38f, 0.6f, 2.5f}}},
         {1, 0, 0}},
        {"wall_east", {0.6f, 1.2f, 8.0f}, {12.0f, 0.6f, 2.0f}, {}, {-1, 0, 0}},
    }};
    int lamp_number = 0;
    for (const Wall& wall : walls) {
        // Stone blocks are 1 m x 0.5 m: the 256 px map spans 2 m.
        const MeshData box = makeBox(wall.size, 0.5f);
        const int mesh = singleMesh(s.writer, wall.name, box, s.materials.stone_baked);
        const int node =
            s.writer.addNode({.name = wall.name, .translation = wall.centre, .mesh = mesh});
        for (const glm::vec3& at : wall.lamps) {
            if (at == glm::vec3(0.0f)) continue;
            addLamp(s, rng, numbered("wall_lantern", lamp_number++), node, at, wall.outward * 0.2f);
        }
    }
}

void addPillars(Shared& s, Rng& rng) {
    const int shaft =
        singleMesh(s.writer, "pillar_shaft", withoutUv1(makeCylinder(0.35f, 4.0f, 24, 0.5f)),
                   s.materials.stone);
    const int capital =
        singleMesh(s.writer, "pillar_capital",
                   withoutUv1(makeBox(glm::vec3(0.9f, 0.25f, 0.9f), 0.5f)), s.materials.stone);
    int number = 0;
    for (float x : {-5.0f, 5.0f}) {
        for (float z : {-6.0f, -1.0f, 4.0f}) {
            const float dx = rng.range(-0.1f, 0.1f);
            const float dz = rng.range(-0.1f, 0.1f);
            const glm::vec3 at(x + dx, 0.0f, z + dz);
            const std::string name = numbered("pillar", number++);
            const int pillar = s.writer.addNode({.name = name,
                                                 .translation = at,
                                                 .rotation = yaw(rng.range(0.0f, kPi)),
                                                 .mesh = shaft});
            s.writer.addNode({.name = name + "_capital",
                              .translation = glm::vec3(0, 4.125f, 0),
                              .mesh = capital},
                             pillar);
        }
    }
}

void addArch(Shared& s) {
    const MeshData arch = withoutUv1(makeArch(1.2f, 1.7f, 0.6f, 2.2f, 24, 0.5f));
    s.writer.addNode({.name = "arch",
                      .translation = glm::vec3(0.0f, 0.0f, 10.0f),
                      .mesh = singleMesh(s.writer, "arch", arch, s.materials.stone)});
}

void addCrates(Shared& s, Rng& rng) {
    // The wood map spans 1 m: one crate face shows it once.
    const MeshData box = withoutUv1(makeBox(glm::vec3(1.0f), 1.0f));
    const int crate = singleMesh(s.writer, "crate", box, s.materials.wood);
    const int big = s.writer.addNode({.name = "crate_0",
                                      .translation = glm::vec3(8.0f, 0.5f, -8.0f),
                                      .rotation = yaw(rng.range(-0.4f, 0.4f)),
                                      .mesh = crate});
    // Stacked: a scaled child shows that scale reaches meshes through the hierarchy.
    s.writer.addNode({.name = "crate_1",
                      .translation = glm::vec3(0.1f, 0.85f, 0.05f),
                      .rotation = yaw(rng.range(0.3f, 0.6f)),
                      .scale = glm::vec3(0.7f),
                      .mesh = crate},
                     big);
    // The same box again without indices, for the non-indexed draw path.
    const MeshData flat = deindex(withoutUv1(makeBox(glm::vec3(0.8f), 1.0f)));
    s.writer.addNode({.name = "crate_unindexed",
                      .translation = glm::vec3(9.4f, 0.4f, -6.6f),
                      .rotation = yaw(rng.range(-0.8f, 0.8f)),
                      .mesh = singleMesh(s.writer, "crate_unindexed", flat, s.materials.wood)});
}

void addSphereRow(Shared& s) {
    const Geometry sphere = s.writer.addGeometry(untextured(makeSphere(0.4f, 24, 48)));
    const int group =
        s.writer.addNode({.name = "material_spheres", .translation = glm::vec3(0.0f, 0.45f, 1.5f)});
    const int steps = CourtyardMaterials::kSphereRoughnessSteps;
    for (int metal = 0; metal < 2; ++metal) {
        for (int step = 0; step < steps; ++step) {
            const int material =
                s.materials.spheres[static_cast<std::size_t>(metal * steps + step)];
            const std::string name =
                "sphere_m" + std::to_string(metal) + "_r" + std::to_string(step);
            // One vertex set, ten meshes: only the material differs.
            const int mesh = s.writer.addMesh(name, {Primitive{sphere, material}});
            const glm::vec3 at(static_cast<float>(step - steps / 2), 0.0f,
                               1.1f * static_cast<float>(metal));
            s.writer.addNode({.name = name, .translation = at, .mesh = mesh}, group);
        }
    }
}

// group -> post (T, R, S) -> arm -> lamp -> light: four levels below the root.
void addLanternPosts(Shared& s, Rng& rng) {
    const int pole = singleMesh(s.writer, "lantern_pole",
                                untextured(makeCylinder(0.06f, 2.6f, 12, 1.0f)), s.materials.iron);
    const int base =
        singleMesh(s.writer, "lantern_base", withoutUv1(makeBox(glm::vec3(0.3f, 0.2f, 0.3f), 1.0f)),
                   s.materials.stone);
    const int bracket =
        singleMesh(s.writer, "lantern_bracket",
                   untextured(makeBox(glm::vec3(0.6f, 0.05f, 0.05f), 1.0f)), s.materials.iron);
    const int group =
        s.writer.addNode({.name = "lantern_posts", .translation = glm::vec3(0.0f, 0.0f, -0.5f)});
    for (int k = 0; k < kLanternPosts; ++k) {
        const float angle = 2.0f * kPi * (static_cast<float>(k) + 0.5f) / kLanternPosts;
        const glm::vec3 at(kLanternRingRadius * std::cos(angle), 0.0f,
                           kLanternRingRadius * std::sin(angle));
        const std::string name = numbered("lantern_post", k);
        // yaw(pi - angle) turns local +X, the arm, towards the courtyard's centre.
        const int post = s.writer.addNode({.name = name,
                                           .translation = at,
                                           .rotation = yaw(kPi - angle),
                                           .scale = glm::vec3(rng.range(0.9f, 1.1f)),
                                           .mesh = pole},
                                          group);
        s.writer.addNode(
            {.name = name + "_base", .translation = glm::vec3(0, 0.1f, 0), .mesh = base}, post);
        const int arm =
            s.writer.addNode({.name = name + "_arm", .translation = glm::vec3(0, 2.5f, 0)}, post);
        s.writer.addNode(
            {.name = name + "_bracket", .translation = glm::vec3(0.3f, 0, 0), .mesh = bracket},
            arm);
        addLamp(s, rng, name + "_lamp", arm, glm::vec3(0.55f, -0.17f, 0.0f));
    }
}

void addSetDressing(Shared& s, Rng& rng) {
    // Alpha MASK: a leafy lattice, one 128 px tile per 2 m.
    MeshData fence = withoutUv1(makePanel(glm::vec2(4.0f, 1.8f), glm::vec2(2.0f, 0.9f)));
    fence.tangents.clear();  // colour and alpha only: no normal map to orient
    // Across the south-west corner, its front (+Z) turned towards the centre.
    s.writer.addNode({.name = "leaf_fence",
                      .translation = glm::vec3(-7.5f, 0.0f, 7.5f),
                      .rotation = yaw(kPi * 0.75f + rng.range(-0.1f, 0.1f)),
                      .mesh = singleMesh(s.writer, "leaf_fence", fence, s.materials.leaves)});
    // Alpha BLEND: a tinted pane on a stone sill, between the pillar rows.
    const int sill =
        s.writer.addNode({.name = "glass_sill",
                          .translation = glm::vec3(0.0f, 0.15f, -5.0f),
                          .mesh = singleMesh(s.writer, "glass_sill",
                                             withoutUv1(makeBox(glm::vec3(2.2f, 0.3f, 0.3f), 0.5f)),
                                             s.materials.stone)});
    const MeshData pane = untextured(makePanel(glm::vec2(2.0f, 2.4f), glm::vec2(1.0f)));
    s.writer.addNode({.name = "glass_pane",
                      .translation = glm::vec3(0.0f, 0.15f, 0.0f),
                      .mesh = singleMesh(s.writer, "glass_pane", pane, s.materials.glass)},
                     sill);
    // COLOR_0: a totem whose colour comes only from its vertices.
    MeshData totem = untextured(makeCylinder(0.3f, 2.0f, 16, 1.0f));
    paintHeightGradient(totem, glm::vec4(0.05f, 0.15f, 0.8f, 1.0f),
                        glm::vec4(1.0f, 0.55f, 0.1f, 1.0f));
    s.writer.addNode(
        {.name = "color_totem",
         .translation = glm::vec3(-2.5f, 0.0f, -8.0f),
         .mesh = singleMesh(s.writer, "color_totem", totem, s.materials.vertex_colour)});
}

void addMoon(GltfWriter& writer) {
    // Lights shine along their node's -Z: pitch -Z down 45 degrees, then swing it
    // so the shadows of the pillars fall across the open ground.
    const glm::quat pitch = glm::angleAxis(glm::radians(-45.0f), glm::vec3(1.0f, 0.0f, 0.0f));
    const glm::quat rotation = yaw(glm::radians(30.0f)) * pitch;
    const int moon = writer.addLight(Json{{"name", "moon"},
                                          {"type", "directional"},
                                          {"color", Json::array({0.62f, 0.72f, 1.0f})},
                                          {"intensity", 0.8f}});
    writer.addNode({.name = "moon",
                    .translation = glm::vec3(0.0f, 20.0f, 0.0f),
                    .rotation = rotation,
                    .light = moon});
}

}  // namespace

void buildCourtyard(GltfWriter& writer, std::uint64_t seed) {
    Rng rng(seed);
    const CourtyardMaterials materials = addCourtyardMaterials(writer, rng.next());
    const MeshData lamp = untextured(makeBox(glm::vec3(0.16f, 0.22f, 0.16f), 1.0f));
    Shared shared{writer, materials, singleMesh(writer, "lantern_lamp", lamp, materials.glow)};
    // Each part draws from its own stream, so a change in one leaves the others be.
    Rng walls = rng.fork(1), pillars = rng.fork(2), crates = rng.fork(3), posts = rng.fork(4),
        dressing = rng.fork(5);
    addGround(shared);
    addWalls(shared, walls);
    addPillars(shared, pillars);
    addArch(shared);
    addCrates(shared, crates);
    addSphereRow(shared);
    addLanternPosts(shared, posts);
    addSetDressing(shared, dressing);
    addMoon(writer);
}

}  // namespace lantern::scenegen
