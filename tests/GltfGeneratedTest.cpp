// loadGltf() on small assets written by the test: generated normals and
// tangents, GLB, primitive modes, accessor layouts, sparse data, nodes.
#include <doctest/doctest.h>

#include <cmath>
#include <iterator>

#include <glm/geometric.hpp>

#include "GltfTestAssets.h"
#include "scene/GltfLoader.h"

using namespace lantern;
using namespace lantern::test;

namespace {

SceneData loadOk(const fs::path& file) {
    auto scene = loadGltf(file);
    REQUIRE_MESSAGE(scene.ok(), (scene.ok() ? "" : scene.error()));
    return std::move(*scene);
}

void checkFrame(const Vertex& v) {
    const glm::vec3 t(v.tangent);
    CHECK(glm::length(v.normal) == doctest::Approx(1.0f));
    CHECK(glm::length(t) == doctest::Approx(1.0f));
    CHECK(std::fabs(glm::dot(v.normal, t)) < 1e-5f);
    CHECK(std::fabs(v.tangent.w) == 1.0f);
}

bool near(const glm::vec3& a, const glm::vec3& b) {
    return glm::length(a - b) < 1e-5f;
}

}  // namespace

TEST_CASE("missing NORMAL: triangles are unwelded and get flat normals") {
    TempDir dir;
    const SceneData scene = loadOk(quadAsset(false).writeGltf(dir.path(), "quad"));
    REQUIRE(scene.primitives.size() == 1);
    CHECK(scene.vertices.size() == 6);  // 2 triangles x 3 own corners
    REQUIRE(scene.indices.size() == 6);
    for (uint32_t i = 0; i < 6; ++i) CHECK(scene.indices[i] == i);
    for (const Vertex& v : scene.vertices) CHECK(near(v.normal, {0, 0, 1}));
    CHECK(near(scene.primitives[0].bounds_min, {0, 0, 0}));
    CHECK(near(scene.primitives[0].bounds_max, {1, 1, 0}));
}

TEST_CASE("missing TANGENT: generated along +U, orthogonal, unit, right handedness") {
    TempDir dir;
    for (bool with_normals : {false, true}) {
        CAPTURE(with_normals);
        const SceneData scene = loadOk(quadAsset(with_normals).writeGltf(dir.path(), "quad"));
        CHECK(scene.vertices.size() == (with_normals ? 4u : 6u));
        for (const Vertex& v : scene.vertices) {
            checkFrame(v);
            CHECK(near(glm::vec3(v.tangent), {1, 0, 0}));
            // glTF V grows downwards (towards -Y here), so the bitangent
            // cross(n, t) * w must point to +Y: w = +1.
            CHECK(v.tangent.w == 1.0f);
        }
    }
}

TEST_CASE("without NORMAL, provided tangents are ignored (glTF 3.7.2.1)") {
    TempDir dir;
    AssetBuilder asset = quadAsset(false);
    const std::vector<float> tangents = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
    asset.gltf["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] =
        asset.add(tangents, kFloat, "VEC4", 4);
    for (const Vertex& v : loadOk(asset.writeGltf(dir.path(), "quad")).vertices) {
        CHECK(near(glm::vec3(v.tangent), {1, 0, 0}));
    }
}

TEST_CASE("generated tangents: mirrored UVs flip w, degenerate UVs still give a frame") {
    TempDir dir;
    AssetBuilder mirrored = quadAsset(true);
    const std::vector<float> flipped_u = {1, 1, 0, 1, 0, 0, 1, 0};
    mirrored.gltf["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] =
        mirrored.add(flipped_u, kFloat, "VEC2", 2);
    for (const Vertex& v : loadOk(mirrored.writeGltf(dir.path(), "mirrored")).vertices) {
        checkFrame(v);
        CHECK(near(glm::vec3(v.tangent), {-1, 0, 0}));
        CHECK(v.tangent.w == -1.0f);
    }
    AssetBuilder degenerate = quadAsset(true);
    degenerate.gltf["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_0");
    for (const Vertex& v : loadOk(degenerate.writeGltf(dir.path(), "flat")).vertices) checkFrame(v);
}

TEST_CASE("GLB loads the same as .gltf") {
    TempDir dir;
    AssetBuilder asset = quadAsset(true);
    const SceneData text = loadOk(asset.writeGltf(dir.path(), "quad"));
    const SceneData binary = loadOk(asset.writeGlb(dir.path(), "quad"));
    CHECK(binary.vertices.size() == text.vertices.size());
    CHECK(binary.indices == text.indices);
    CHECK(binary.source == (dir.path() / "quad.glb").string());
}

TEST_CASE("strips and fans become triangle lists, points and lines are skipped") {
    TempDir dir;
    AssetBuilder asset;
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    // The same square as a strip (zig-zag order) and as a fan (around v0).
    const std::vector<float> fan_positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const int position = asset.add(positions, kFloat, "VEC3", 3);
    asset.addPrimitive({{"POSITION", position}}, -1, 5);  // strip
    asset.addPrimitive({{"POSITION", asset.add(fan_positions, kFloat, "VEC3", 3)}}, -1, 6);
    asset.addPrimitive({{"POSITION", position}}, -1, 0);  // points
    asset.addPrimitive({{"POSITION", position}}, -1, 1);  // lines
    const SceneData scene = loadOk(asset.writeGltf(dir.path(), "modes"));
    REQUIRE(scene.meshes.size() == 4);
    REQUIRE(scene.meshes[0].primitives.size() == 1);
    REQUIRE(scene.meshes[1].primitives.size() == 1);
    CHECK(scene.meshes[2].primitives.empty());
    CHECK(scene.meshes[3].primitives.empty());
    const PrimitiveData& strip = scene.primitives[scene.meshes[0].primitives[0]];
    const PrimitiveData& fan = scene.primitives[scene.meshes[1].primitives[0]];
    CHECK(strip.index_count == 6);  // unwelded (no normals), so check positions instead
    const auto pos = [&](const PrimitiveData& p, uint32_t k) {
        return scene.vertices[p.vertex_offset + scene.indices[p.first_index + k]].position;
    };
    // Strip triangle 1 is {v1, v3, v2} (glTF 3.7.2.1); fan triangle 0 is {v1, v2, v0}.
    CHECK(near(pos(strip, 3), {1, 0, 0}));
    CHECK(near(pos(strip, 4), {1, 1, 0}));
    CHECK(near(pos(strip, 5), {0, 1, 0}));
    CHECK(near(pos(fan, 0), {1, 0, 0}));
    CHECK(near(pos(fan, 2), {0, 0, 0}));
    // Both windings face +Z, like the strip's first triangle.
    for (const Vertex& v : scene.vertices) CHECK(near(v.normal, {0, 0, 1}));
}

TEST_CASE("interleaved, normalised and small-integer accessors") {
    TempDir dir;
    AssetBuilder asset;
    struct Packed {  // 20 bytes: position, RGB unorm8 + pad, UV1 unorm16
        float position[3];
        uint8_t color[4];
        uint16_t uv1[2];
    };
    const std::vector<Packed> vertices = {{{0, 0, 0}, {255, 0, 0, 0}, {0, 0}},
                                          {{1, 0, 0}, {0, 255, 0, 0}, {65535, 0}},
                                          {{0, 1, 0}, {0, 0, 51, 0}, {0, 65535}}};
    const int view = asset.addView(vertices.data(), vertices.size() * sizeof(Packed), 20);
    const int position = asset.addAccessor(view, kFloat, 3, "VEC3");
    const int color = asset.addAccessor(view, kUnsignedByte, 3, "VEC3", 12, true);
    const int uv1 = asset.addAccessor(view, kUnsignedShort, 3, "VEC2", 16, true);
    const std::vector<uint8_t> indices = {0, 1, 2};
    asset.addPrimitive({{"POSITION", position}, {"COLOR_0", color}, {"TEXCOORD_1", uv1}},
                       asset.add(indices, kUnsignedByte, "SCALAR", 1));
    const SceneData scene = loadOk(asset.writeGltf(dir.path(), "packed"));
    REQUIRE(scene.vertices.size() == 3);
    CHECK(near(scene.vertices[1].position, {1, 0, 0}));
    CHECK(scene.vertices[0].color == glm::vec4(1, 0, 0, 1));
    CHECK(scene.vertices[2].color.b == doctest::Approx(0.2f));
    CHECK(scene.vertices[1].uv1 == glm::vec2(1, 0));
    CHECK(scene.vertices[2].uv1 == glm::vec2(0, 1));
}

TEST_CASE("sparse accessors replace the listed elements") {
    TempDir dir;
    AssetBuilder asset = quadAsset(true);
    const std::vector<uint8_t> targets = {2};
    const std::vector<float> values = {5, 6, 7};
    asset.gltf["accessors"][0]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", asset.addView(targets.data(), 1)}, {"componentType", 5121}}},
        {"values", {{"bufferView", asset.addView(values.data(), 12)}}}};
    const SceneData scene = loadOk(asset.writeGltf(dir.path(), "sparse"));
    REQUIRE(scene.vertices.size() == 4);
    CHECK(near(scene.vertices[1].position, {1, 0, 0}));
    CHECK(near(scene.vertices[2].position, {5, 6, 7}));
    CHECK(near(scene.bounds_max, {5, 6, 7}));
}

TEST_CASE("node hierarchy: TRS and matrix nodes, lights, cameras, world bounds") {
    TempDir dir;
    AssetBuilder asset = quadAsset(true);
    asset.gltf["nodes"] =
        json::array({{{"translation", {10, 0, 0}}, {"children", {1, 2, 3}}},
                     {{"mesh", 0}, {"scale", {2, 2, 2}}, {"name", "quad"}},
                     {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 5, 0, 1}},
                      {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
                     {{"camera", 0}, {"rotation", {0, 0.7071068, 0, 0.7071068}}}});
    asset.gltf["scenes"] = json::array({{{"nodes", {0}}}});
    asset.gltf["extensionsUsed"] = {"KHR_lights_punctual"};
    asset.gltf["extensionsRequired"] = {"KHR_lights_punctual"};
    asset.gltf["extensions"] = {
        {"KHR_lights_punctual",
         {{"lights",
           {{{"type", "spot"},
             {"intensity", 20},
             {"color", {1, 0.5, 0}},
             {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}}}}}}};
    asset.gltf["cameras"] =
        json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.1}}}}});
    const SceneData scene = loadOk(asset.writeGltf(dir.path(), "nodes"));
    REQUIRE(scene.instances.size() == 1);
    CHECK(scene.instances[0].node_name == "quad");
    CHECK(near(glm::vec3(scene.instances[0].world * glm::vec4(1, 1, 0, 1)), {12, 2, 0}));
    CHECK(near(scene.bounds_min, {10, 0, 0}));
    CHECK(near(scene.bounds_max, {12, 2, 0}));
    REQUIRE(scene.lights.size() == 1);
    CHECK(scene.lights[0].type == LightType::Spot);
    CHECK(near(scene.lights[0].position, {10, 5, 0}));
    CHECK(near(scene.lights[0].direction, {0, 0, -1}));
    CHECK(scene.lights[0].outer_cone == doctest::Approx(0.5f));
    CHECK(scene.lights[0].intensity == doctest::Approx(20.0f));
    REQUIRE(scene.cameras.size() == 1);
    CHECK(scene.cameras[0].yfov == doctest::Approx(0.9f));
    CHECK(scene.cameras[0].zfar == 0.0f);
    // Rotated 90 degrees about +Y, the camera's -Z view axis points to -X.
    CHECK(near(glm::vec3(scene.cameras[0].world * glm::vec4(0, 0, -1, 0)), {-1, 0, 0}));
}

TEST_CASE("no scenes: every root node is placed") {
    TempDir dir;
    AssetBuilder asset = quadAsset(true);
    asset.gltf.erase("scenes");
    asset.gltf.erase("scene");
    asset.gltf["nodes"] = json::array({{{"mesh", 0}},
                                       {{"mesh", 0}, {"children", {2}}},
                                       {{"mesh", 0}, {"translation", {0, 3, 0}}}});
    const SceneData scene = loadOk(asset.writeGltf(dir.path(), "roots"));
    CHECK(scene.instances.size() == 3);
    CHECK(scene.bounds_max.y == doctest::Approx(4.0f));
}

TEST_CASE("materials: an image used as colour and as data is decoded twice, samplers") {
    TempDir dir;
    AssetBuilder asset = quadAsset(true);
    addTexturedMaterial(asset, dir.path());
    auto& material = asset.gltf["materials"][0];
    material["emissiveFactor"] = {1, 0.5, 0.25};
    material["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}};
    material["pbrMetallicRoughness"]["baseColorFactor"] = {0.5, 0.5, 0.5, 1};
    material["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 1;
    asset.gltf["extensionsRequired"] = {"KHR_materials_emissive_strength"};
    const SceneData scene = loadOk(asset.writeGltf(dir.path(), "textured"));
    REQUIRE(scene.materials.size() == 1);
    REQUIRE(scene.images.size() == 2);
    const MaterialData& m = scene.materials[0];
    CHECK(scene.images[size_t(m.base_color.image)].srgb);
    CHECK_FALSE(scene.images[size_t(m.normal.image)].srgb);
    CHECK(scene.images[0].width == 256);
    CHECK(scene.images[0].name == "logo.png");
    CHECK(scene.images[0].rgba == scene.images[1].rgba);
    CHECK(m.base_color.tex_coord == 1);
    CHECK(m.normal.scale == doctest::Approx(0.5f));
    CHECK(m.emissive_strength == doctest::Approx(4.0f));
    CHECK(m.emissive_factor == glm::vec3(1, 0.5, 0.25));
    CHECK(m.base_color_factor.r == doctest::Approx(0.5f));
    REQUIRE(scene.samplers.size() == 1);
    CHECK(scene.samplers[0].mag_filter == Filter::Nearest);
    CHECK(scene.samplers[0].min_filter == Filter::Linear);  // absent: trilinear
    CHECK(scene.samplers[0].mip_filter == MipFilter::Linear);
    CHECK(scene.samplers[0].wrap_s == Wrap::ClampToEdge);
    CHECK(scene.samplers[0].wrap_t == Wrap::Repeat);
}

TEST_CASE("GLB with its image embedded in a bufferView") {
    TempDir dir;
    AssetBuilder asset = quadAsset(true);
    std::ifstream png(samplesDir() / "BoxTextured" / "CesiumLogoFlat.png", std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(png)),
                                  std::istreambuf_iterator<char>());
    addTexturedMaterial(asset, dir.path());
    asset.gltf["images"][0] = {{"bufferView", asset.addView(bytes.data(), bytes.size())},
                               {"mimeType", "image/png"}};
    const SceneData scene = loadOk(asset.writeGlb(dir.path(), "embedded"));
    REQUIRE(scene.images.size() == 2);
    CHECK(scene.images[0].name == "images[0]");
    CHECK(scene.images[0].width == 256);
    CHECK(scene.images[0].rgba.size() == 256u * 256u * 4u);
}
