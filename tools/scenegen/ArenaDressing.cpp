// The arena's dressing: what the renderer needs and the game never collides with.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "ArenaParts.h"

namespace lantern::scenegen {
namespace {

// The lamps on posts are twice the hand lantern's size.
constexpr float kLampSize = 2.0f;
// Point lights hang just below their lamp's base plate so the lamp's own mesh does
// not shadow them in renderers that trace or map shadows from every light.
constexpr float kLightBelowLamp = 0.06f;
constexpr float kLanternRange = 9.0f;
constexpr float kArmLength = 0.4f;       // from the pole's axis to the lamp's hook
constexpr float kWallLampHeight = 2.6f;  // hook height of the wall lanterns
constexpr float kWallLampOut = 0.3f;     // from the wall's face to the hook
constexpr float kWallLanternSpacing = 12.0f;

std::string numbered(const std::string& stem, std::size_t i) {
    return stem + "_" + std::to_string(i);
}

int lampMesh(ArenaContext& arena) {
    if (arena.lamp_mesh >= 0) return arena.lamp_mesh;
    const LanternParts parts = makeLanternParts(kLampSize);
    GltfWriter& w = arena.writer;
    const LanternMaterials& m = arena.materials.lantern;
    // Opaque frame first, glass last: the order a simple renderer draws them in.
    arena.lamp_mesh = w.addMesh("lantern_lamp", {Primitive{w.addGeometry(parts.frame), m.iron},
                                                 Primitive{w.addGeometry(parts.glow), m.glow},
                                                 Primitive{w.addGeometry(parts.glass), m.glass}});
    arena.lamp_height = parts.height;
    return arena.lamp_mesh;
}

// A lamp hooked at `at` under `parent`, with its warm point light just below it.
void addLamp(ArenaContext& arena, Rng& rng, const std::string& name, int parent, glm::vec3 at) {
    GltfWriter& w = arena.writer;
    const int lamp = w.addNode({.name = name, .translation = at, .mesh = lampMesh(arena)}, parent);
    // One draw per statement: the order of evaluation of function arguments is
    // unspecified, and with it which value lands where.
    const float green = rng.range(0.66f, 0.74f);
    const float blue = rng.range(0.38f, 0.46f);
    const glm::vec3 warm(1.0f, green, blue);
    const int light = w.addLight(Json{{"name", name},
                                      {"type", "point"},
                                      {"color", Json::array({warm.r, warm.g, warm.b})},
                                      {"intensity", rng.range(8.0f, 16.0f)},
                                      {"range", kLanternRange}});
    w.addNode({.name = name + "_light",
               .translation = glm::vec3(0.0f, -arena.lamp_height - kLightBelowLamp, 0.0f),
               .light = light},
              lamp);
}

// A bracket along local +X from x = 0 to `length`, its top at y = 0.
int bracketMesh(ArenaContext& arena, const std::string& name, float length) {
    MeshData bar = translated(makeBox(glm::vec3(length, 0.04f, 0.04f), 1.0f),
                              glm::vec3(0.5f * length, -0.02f, 0.0f));
    return singleMesh(arena.writer, name, withoutUv1(bar), arena.materials.metal);
}

// Turns local +X towards `direction` (in the XZ plane).
glm::quat facingX(glm::vec2 direction) {
    if (glm::length(direction) < 1e-6f) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    return yaw(std::atan2(-direction.y, direction.x));
}

}  // namespace

// group -> post (T, R) -> pole | arm -> bracket, lamp -> light: the lamp's centre
// hangs at the post's height, the arm turned towards the courtyard's centre.
void addLanternPosts(ArenaContext& arena, Rng& rng) {
    GltfWriter& w = arena.writer;
    lampMesh(arena);
    const int group = w.addNode({.name = "lantern_posts"});
    std::map<std::pair<float, float>, int> poles;  // one pole mesh per (radius, height)
    const int bracket = bracketMesh(arena, "lantern_bracket", kArmLength + 0.05f);
    for (std::size_t k = 0; k < arena.layout.lantern_posts.size(); ++k) {
        const game::LanternPost& post = arena.layout.lantern_posts[k];
        const float hook = post.height + 0.5f * arena.lamp_height;
        auto [it, added] = poles.try_emplace({post.radius, post.height}, -1);
        if (added) {
            const MeshData pole = makePost(post.radius, hook + 0.25f, arena.detail, 1.0f);
            it->second = singleMesh(w, numbered("lantern_pole", poles.size() - 1), withoutUv1(pole),
                                    arena.materials.metal);
        }
        const std::string name = numbered("lantern_post", k);
        const int node = w.addNode({.name = name,
                                    .translation = post.base,
                                    .rotation = facingX(-glm::vec2(post.base.x, post.base.z))},
                                   group);
        w.addNode({.name = name + "_pole", .mesh = it->second}, node);
        const int arm = w.addNode(
            {.name = name + "_arm", .translation = glm::vec3(0.0f, hook + 0.04f, 0.0f)}, node);
        w.addNode({.name = name + "_bracket", .mesh = bracket}, arm);
        addLamp(arena, rng, name + "_lamp", arm, glm::vec3(kArmLength, -0.04f, 0.0f));
    }
}

// Wall lanterns about every 12 m of each perimeter wall's inner face, and one ivy
// panel (alpha MASK) per wall between them; both are children of their wall.
void addWallDressing(ArenaContext& arena, Rng& rng) {
    GltfWriter& w = arena.writer;
    const int bracket = bracketMesh(arena, "wall_lantern_bracket", kWallLampOut);
    // Ivy: one 128 px tile of the leaf lattice per 2 m.
    const glm::vec2 ivy_size(3.5f, 2.8f);
    MeshData ivy = withoutUv1(makePanel(ivy_size, ivy_size * 0.5f));
    ivy.tangents.clear();  // colour and alpha only: no normal map to orient
    const int ivy_mesh = singleMesh(w, "ivy", ivy, arena.materials.leaves);
    std::size_t lanterns = 0, panels = 0;
    for (std::size_t i = 0; i < arena.layout.solids.size(); ++i) {
        const game::ArenaShape& wall = arena.layout.solids[i];
        if (!isWall(arena.layout, wall)) continue;
        const glm::vec3 h = wall.half_extents;
        // The long axis, and the inner face's normal: towards the courtyard's centre.
        const bool along_x = h.x >= h.z;
        const glm::vec3 axis = along_x ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
        const float toward = along_x ? -wall.center.z : -wall.center.x;
        const glm::vec3 inward =
            (along_x ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0)) * (toward >= 0.0f ? 1.0f : -1.0f);
        const float length = 2.0f * (along_x ? h.x : h.z);
        const float thickness = along_x ? h.z : h.x;
        const int count = std::max(1, static_cast<int>(std::lround(length / kWallLanternSpacing)));
        const int parent = arena.solid_nodes[i];
        const glm::quat out = facingX(glm::vec2(inward.x, inward.z));
        for (int k = 0; k < count; ++k) {
            const float along = length * ((static_cast<float>(k) + 0.5f) / count - 0.5f);
            const glm::vec3 at = axis * along + inward * thickness +
                                 glm::vec3(0.0f, kWallLampHeight - wall.center.y, 0.0f);
            const std::string name = numbered("wall_lantern", lanterns++);
            const int node = w.addNode({.name = name, .translation = at, .rotation = out}, parent);
            w.addNode({.name = name + "_bracket", .mesh = bracket}, node);
            addLamp(arena, rng, name + "_lamp", node, glm::vec3(kWallLampOut, -0.04f, 0.0f));
        }
        // Between two lanterns, or off-centre beside a lone one; 1.5 cm proud of the wall.
        const float side = rng.unit() < 0.5f ? -1.0f : 1.0f;
        const float spot = count > 1 ? 1.0f / count - 0.5f : side * 0.3f;
        const glm::vec3 at = axis * (length * spot) + inward * (thickness + 0.015f) +
                             glm::vec3(0.0f, -wall.center.y, 0.0f);
        // The panel faces its local +Z: turn that towards the courtyard.
        w.addNode({.name = numbered("ivy", panels++),
                   .translation = at,
                   .rotation = yaw(std::atan2(inward.x, inward.z)),
                   .mesh = ivy_mesh},
                  parent);
    }
}

// The metal/roughness chart as finials along the arch's lintel, out of reach: metallic
// M in {0, 1} by five roughness steps, one vertex set shared by ten meshes.
void addMaterialChart(ArenaContext& arena) {
    GltfWriter& w = arena.writer;
    glm::vec3 at(0.0f, 0.0f, 0.0f);
    for (const game::ArenaShape& s : arena.layout.solids) {
        if (s.name == "arch_lintel") at = s.center + glm::vec3(0.0f, s.half_extents.y, 0.0f);
    }
    constexpr float kRadius = 0.17f;
    const int rings = 16 * arena.detail.along, segments = 32 * arena.detail.around;
    const Geometry sphere = w.addGeometry(untextured(makeSphere(kRadius, rings, segments)));
    const int group =
        w.addNode({.name = "material_spheres", .translation = at + glm::vec3(0.0f, kRadius, 0.0f)});
    const int steps = ArenaMaterials::kSphereRoughnessSteps;
    for (int metal = 0; metal < 2; ++metal) {
        for (int step = 0; step < steps; ++step) {
            const int material =
                arena.materials.spheres[static_cast<std::size_t>(metal * steps + step)];
            const std::string name =
                "sphere_m" + std::to_string(metal) + "_r" + std::to_string(step);
            const int mesh = w.addMesh(name, {Primitive{sphere, material}});
            const glm::vec3 offset(0.4f * static_cast<float>(step - steps / 2), 0.0f,
                                   metal ? -0.2f : 0.2f);
            w.addNode({.name = name, .translation = offset, .mesh = mesh}, group);
        }
    }
}

void addMoon(GltfWriter& writer) {
    // Lights shine along their node's -Z: pitch -Z 40 degrees down, then swing it
    // so the shadows of the pillars fall across the open ground. 0.8 against a sun's
    // 3 reads as night in the renderer's linear units and still casts clear shadows.
    const glm::quat pitch = glm::angleAxis(glm::radians(-40.0f), glm::vec3(1.0f, 0.0f, 0.0f));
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

}  // namespace lantern::scenegen
