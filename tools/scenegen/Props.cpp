#include "Props.h"

#include "Architecture.h"
#include "ArenaMaterials.h"
#include "Meshes.h"

namespace lantern::scenegen {
namespace {

constexpr float kAvatarHeight = 1.7f;
constexpr float kBodyRadius = 0.22f;
constexpr float kHeadRadius = 0.13f;
constexpr float kFireflyRadius = 0.06f;

MeshData plain(MeshData mesh) {
    mesh.uv0.clear();
    mesh.uv1.clear();
    mesh.tangents.clear();
    return mesh;
}

Json factors(const char* name, glm::vec4 colour, float metallic, float roughness) {
    return Json{{"name", name},
                {"pbrMetallicRoughness",
                 Json{{"baseColorFactor", Json::array({colour.r, colour.g, colour.b, colour.a})},
                      {"metallicFactor", metallic},
                      {"roughnessFactor", roughness}}}};
}

// A capsule body and a pack on its back (+Z), so which way it faces shows; a head
// with a nose towards -Z. The head's top is at exactly kAvatarHeight.
void addAvatar(GltfWriter& writer) {
    const float top_of_body = kAvatarHeight - 2.0f * kHeadRadius - 0.02f;
    const float shaft = top_of_body - 2.0f * kBodyRadius;
    MeshData body = plain(
        translated(makeCylinder(kBodyRadius, shaft, 32, 1.0f), glm::vec3(0.0f, kBodyRadius, 0.0f)));
    for (float y : {kBodyRadius, kBodyRadius + shaft}) {
        append(body, plain(translated(makeSphere(kBodyRadius, 12, 32), glm::vec3(0, y, 0))));
    }
    append(body, plain(translated(makeBox(glm::vec3(0.3f, 0.4f, 0.14f), 1.0f),
                                  glm::vec3(0.0f, 1.05f, kBodyRadius))));
    MeshData head = plain(translated(makeSphere(kHeadRadius, 16, 32),
                                     glm::vec3(0.0f, kAvatarHeight - kHeadRadius, 0.0f)));
    append(head, plain(translated(makeBox(glm::vec3(0.04f, 0.05f, 0.06f), 1.0f),
                                  glm::vec3(0.0f, kAvatarHeight - kHeadRadius, -kHeadRadius))));
    // Light neutral cloth: the game may tint it per player.
    const int cloth =
        writer.addMaterial(factors("avatar_cloth", {0.55f, 0.58f, 0.62f, 1}, 0, 0.8f));
    const int skin = writer.addMaterial(factors("avatar_skin", {0.8f, 0.62f, 0.5f, 1}, 0, 0.55f));
    const int mesh = writer.addMesh("avatar", {Primitive{writer.addGeometry(body), cloth},
                                               Primitive{writer.addGeometry(head), skin}});
    writer.addNode({.name = "avatar", .mesh = mesh});
}

void addFirefly(GltfWriter& writer) {
    Json glow = factors("firefly_glow", {0.75f, 1.0f, 0.35f, 1.0f}, 0.0f, 0.5f);
    glow["emissiveFactor"] = Json::array({0.75f, 1.0f, 0.3f});
    glow["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = 8.0f;
    writer.useExtension("KHR_materials_emissive_strength");
    const int material = writer.addMaterial(std::move(glow));
    const MeshData sphere = plain(makeSphere(kFireflyRadius, 8, 16));
    const int mesh = writer.addMesh("firefly", {Primitive{writer.addGeometry(sphere), material}});
    writer.addNode({.name = "firefly", .mesh = mesh});
    // Its coarse level (the renderer's "<mesh>.lod1" convention, SceneGpu.h): 64 triangles
    // for 256, drawn for the many fireflies a few pixels wide, where an octagon's silhouette
    // is within a third of a pixel of the sphere's and a CPU rasterizer pays per triangle.
    const MeshData coarse = plain(makeSphere(kFireflyRadius, 4, 8));
    const int lod =
        writer.addMesh("firefly.lod1", {Primitive{writer.addGeometry(coarse), material}});
    writer.addNode({.name = "firefly.lod1", .mesh = lod});
}

void addHandLantern(GltfWriter& writer) {
    const LanternMaterials m = addLanternMaterials(writer);
    const LanternParts parts = makeLanternParts(1.0f);
    const int mesh =
        writer.addMesh("lantern", {Primitive{writer.addGeometry(parts.frame), m.iron},
                                   Primitive{writer.addGeometry(parts.glow), m.glow},
                                   Primitive{writer.addGeometry(parts.glass), m.glass}});
    writer.addNode({.name = "lantern", .mesh = mesh});
}

}  // namespace

void buildProps(GltfWriter& writer) {
    addAvatar(writer);
    addFirefly(writer);
    addHandLantern(writer);
}

}  // namespace lantern::scenegen
