// loadGltf() on broken files: one error, naming the file and the glTF field.
#include <doctest/doctest.h>

#include <initializer_list>

#include "GltfTestAssets.h"
#include "scene/GltfLoader.h"

using namespace lantern;
using namespace lantern::test;

namespace {

// Loads `file`, expects failure, and checks the message names the file
// and every part given. Run with -s to see the messages.
std::string checkError(const fs::path& file, std::initializer_list<std::string> parts) {
    auto scene = loadGltf(file);
    REQUIRE_FALSE(scene.ok());
    const std::string& error = scene.error();
    MESSAGE(error);
    CHECK_MESSAGE(error.find(file.string() + ": ") == 0, error);
    for (const auto& part : parts) CHECK_MESSAGE(error.find(part) != std::string::npos, error);
    return error;
}

json& primitive0(AssetBuilder& asset) {
    return asset.gltf["meshes"][0]["primitives"][0];
}

}  // namespace

TEST_CASE("error: missing file") {
    TempDir dir;
    checkError(dir.path() / "nothing.gltf", {"file not found"});
}

TEST_CASE("error: invalid JSON includes tinygltf's parse message") {
    TempDir dir;
    writeText(dir.path() / "broken.gltf", "{ \"asset\": { \"version\": \"2.0\" }, \"meshes\": [ }");
    checkError(dir.path() / "broken.gltf", {"invalid JSON", "parse error"});
}

TEST_CASE("error: missing .bin buffer") {
    TempDir dir;
    checkError(quadAsset().writeGltf(dir.path(), "nobin", false), {"buffers[0]", "nobin.bin"});
}

TEST_CASE("error: missing texture image file") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());
    asset.gltf["images"][0]["uri"] = "gone.png";
    checkError(asset.writeGltf(dir.path(), "noimage"), {"images[0] ('gone.png')", "not found"});
}

TEST_CASE("error: undecodable image") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());
    writeText(dir.path() / "logo.png", "this is not a png");
    checkError(asset.writeGltf(dir.path(), "badimage"),
               {"images[0] ('logo.png')", "cannot decode"});
}

TEST_CASE("error: accessor reaches past its bufferView") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    asset.gltf["accessors"][0]["count"] = 100;
    checkError(asset.writeGltf(dir.path(), "longaccessor"),
               {"accessors[0] (POSITION of meshes[0].primitives[0])",
                "byteOffset 0 + 12 x 99 + 12 exceeds bufferViews[0].byteLength 48"});
}

TEST_CASE("error: accessor with a byteOffset past the bufferView, via a stride") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    asset.gltf["bufferViews"][1]["byteStride"] = 12;  // the 4 UVs, 32 bytes
    checkError(asset.writeGltf(dir.path(), "stride"),
               {"accessors[1] (TEXCOORD_0 of meshes[0].primitives[0])",
                "12 x 3 + 8 exceeds bufferViews[1].byteLength 32"});
}

TEST_CASE("error: bufferView reaches past its buffer") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    asset.gltf["bufferViews"][0]["byteLength"] = 4000;
    checkError(asset.writeGltf(dir.path(), "longview"), {"bufferViews[0]", "exceeds buffers[0]"});
}

TEST_CASE("error: index value beyond the vertex count") {
    TempDir dir;
    AssetBuilder asset;
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::vector<uint32_t> indices = {0, 1, 7};
    const int position = asset.add(positions, kFloat, "VEC3", 3);
    asset.addPrimitive({{"POSITION", position}}, asset.add(indices, kUnsignedInt, "SCALAR", 1));
    checkError(asset.writeGltf(dir.path(), "badindex"),
               {"accessors[1] (indices of meshes[0].primitives[0])", "index 7 at position 2",
                "vertex count 3"});
}

TEST_CASE("error: unsupported required extension") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    asset.gltf["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    asset.gltf["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    const fs::path file = asset.writeGltf(dir.path(), "draco");
    const std::string error = checkError(file, {});
    CHECK(error ==
          file.string() + ": extensionsRequired: 'KHR_draco_mesh_compression' is not supported");
}

TEST_CASE("error: primitive without POSITION") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    primitive0(asset)["attributes"].erase("POSITION");
    checkError(asset.writeGltf(dir.path(), "noposition"),
               {"meshes[0].primitives[0].attributes", "no POSITION"});
}

TEST_CASE("error: attribute with the wrong type or count") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    primitive0(asset)["attributes"]["NORMAL"] = 1;  // the VEC2 UVs
    checkError(asset.writeGltf(dir.path(), "wrongtype"),
               {"accessors[1] (NORMAL of meshes[0].primitives[0])", "type VEC2, expected VEC3"});
    const std::vector<float> short_uvs = {0, 0, 1, 1};
    AssetBuilder shorter = quadAsset();
    primitive0(shorter)["attributes"]["TEXCOORD_1"] = shorter.add(short_uvs, kFloat, "VEC2", 2);
    checkError(
        shorter.writeGltf(dir.path(), "wrongcount"),
        {"(TEXCOORD_1 of meshes[0].primitives[0])", "count 2 differs from POSITION count 4"});
}

TEST_CASE("error: material index out of range") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    primitive0(asset)["material"] = 3;
    checkError(asset.writeGltf(dir.path(), "nomaterial"),
               {"meshes[0].primitives[0].material", "index 3 out of range (0 materials)"});
}

TEST_CASE("error: texture index out of range") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());
    asset.gltf["materials"][0]["normalTexture"]["index"] = 5;
    checkError(asset.writeGltf(dir.path(), "notexture"),
               {"materials[0].normalTexture.index", "index 5 out of range (1 textures)"});
}

TEST_CASE("error: sampler index out of range") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());
    asset.gltf["textures"][0]["sampler"] = 2;
    checkError(asset.writeGltf(dir.path(), "nosampler"),
               {"textures[0].sampler", "index 2 out of range (1 samplers)"});
}

TEST_CASE("error: image index out of range") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());
    asset.gltf["textures"][0]["source"] = 4;
    checkError(asset.writeGltf(dir.path(), "nosource"),
               {"textures[0].source", "index 4 out of range (1 images)"});
}

TEST_CASE("error: node hierarchy with a cycle or a bad reference") {
    TempDir dir;
    AssetBuilder cycle = quadAsset();
    cycle.gltf["nodes"] = json::array({{{"children", {1}}}, {{"mesh", 0}, {"children", {0}}}});
    checkError(cycle.writeGltf(dir.path(), "cycle"),
               {"nodes[1].children[0]", "node 0 appears twice"});
    AssetBuilder bad_mesh = quadAsset();
    bad_mesh.gltf["nodes"][0]["mesh"] = 9;
    checkError(bad_mesh.writeGltf(dir.path(), "badmesh"),
               {"nodes[0].mesh", "index 9 out of range (1 meshes)"});
    AssetBuilder bad_child = quadAsset();
    bad_child.gltf["nodes"][0]["children"] = {42};
    checkError(bad_child.writeGltf(dir.path(), "badchild"),
               {"nodes[0].children[0]", "index 42 out of range (1 nodes)"});
}

TEST_CASE("error: sparse index beyond the accessor") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    const std::vector<uint16_t> targets = {9};
    const std::vector<float> values = {5, 6, 7};
    asset.gltf["accessors"][0]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", asset.addView(targets.data(), 2)}, {"componentType", 5123}}},
        {"values", {{"bufferView", asset.addView(values.data(), 12)}}}};
    checkError(asset.writeGltf(dir.path(), "sparse"),
               {"accessors[0] (POSITION of meshes[0].primitives[0])", "sparse.indices[0] = 9"});
}
