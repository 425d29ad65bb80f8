// loadGltf() on the Khronos samples and on small generated assets.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include <glm/geometric.hpp>

#include "GltfTestAssets.h"
#include "scene/GltfLoader.h"

using namespace lantern;
using namespace lantern::test;

namespace {

// Every .gltf/.glb under a sample folder (flat, or in glTF/, glTF-Binary/...).
std::vector<fs::path> sampleFiles() {
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(samplesDir())) {
        const auto ext = entry.path().extension();
        if (entry.is_regular_file() && (ext == ".gltf" || ext == ".glb")) {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

fs::path sample(const std::string& name) {
    return samplesDir() / name / (name + ".gltf");
}

bool isUnit(const glm::vec3& v) {
    return std::fabs(glm::length(v) - 1.0f) < 1e-3f;
}

// What every loaded scene must satisfy, whatever the file.
void checkInvariants(const SceneData& scene) {
    REQUIRE(!scene.vertices.empty());
    CHECK(scene.indices.size() % 3 == 0);
    for (const auto& primitive : scene.primitives) {
        CHECK(primitive.index_count % 3 == 0);
        CHECK(primitive.first_index + primitive.index_count <= scene.indices.size());
        CHECK(primitive.vertex_offset + primitive.vertex_count <= scene.vertices.size());
        CHECK(primitive.material < int32_t(scene.materials.size()));
        for (uint32_t i = 0; i < primitive.index_count; ++i) {
            if (scene.indices[primitive.first_index + i] >= primitive.vertex_count) {
                FAIL_CHECK("index out of range in primitive");
                break;
            }
        }
    }
    for (const auto& instance : scene.instances) CHECK(instance.mesh < scene.meshes.size());
    for (const auto& image : scene.images) {
        CHECK(image.width > 0);
        CHECK(image.rgba.size() == size_t(image.width) * image.height * 4);
    }
    for (const auto& material : scene.materials) {
        for (const TextureRef* ref : {&material.base_color, &material.metallic_roughness,
                                      &material.normal, &material.occlusion, &material.emissive}) {
            CHECK(ref->image < int32_t(scene.images.size()));
            CHECK(ref->sampler < int32_t(scene.samplers.size()));
        }
    }
    for (const auto& v : scene.vertices) {
        if (!isUnit(v.normal) || !isUnit(glm::vec3(v.tangent)) || std::fabs(v.tangent.w) != 1.0f) {
            FAIL_CHECK("a vertex has a non-unit normal/tangent or a bad handedness");
            break;
        }
    }
    CHECK(glm::all(glm::lessThanEqual(scene.bounds_min, scene.bounds_max)));
}

}  // namespace

TEST_CASE("every sample model loads with sensible contents") {
    const auto files = sampleFiles();
    REQUIRE(files.size() >= 9);
    for (const auto& file : files) {
        CAPTURE(file.string());
        const auto start = std::chrono::steady_clock::now();
        auto scene = loadGltf(file);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        REQUIRE_MESSAGE(scene.ok(), (scene.ok() ? "" : scene.error()));
        checkInvariants(*scene);
        CHECK(!scene->materials.empty());
        CHECK(!scene->instances.empty());
        size_t drawn = 0;
        for (const auto& instance : scene->instances) {
            for (uint32_t p : scene->meshes[instance.mesh].primitives) {
                drawn += scene->primitives[p].index_count / 3;
            }
        }
        std::printf(
            "  %-34s %7zu vertices %7zu triangles (%7zu drawn) %3zu prims %3zu inst "
            "%zu images %7.1f ms\n",
            file.filename().string().c_str(), scene->vertices.size(), scene->indices.size() / 3,
            drawn, scene->primitives.size(), scene->instances.size(), scene->images.size(), ms);
    }
}

TEST_CASE("DamagedHelmet: five textures, colour maps sRGB, data maps linear") {
    auto scene = loadGltf(sample("DamagedHelmet"));
    REQUIRE(scene.ok());
    REQUIRE(scene->materials.size() == 1);
    REQUIRE(scene->images.size() == 5);
    const MaterialData& m = scene->materials[0];
    for (const TextureRef* ref :
         {&m.base_color, &m.metallic_roughness, &m.normal, &m.occlusion, &m.emissive}) {
        REQUIRE(ref->image >= 0);
        CHECK(scene->images[size_t(ref->image)].width == 2048);
        CHECK(scene->images[size_t(ref->image)].height == 2048);
    }
    CHECK(scene->images[size_t(m.base_color.image)].srgb);
    CHECK(scene->images[size_t(m.emissive.image)].srgb);
    CHECK_FALSE(scene->images[size_t(m.normal.image)].srgb);
    CHECK_FALSE(scene->images[size_t(m.metallic_roughness.image)].srgb);
    CHECK_FALSE(scene->images[size_t(m.occlusion.image)].srgb);
    CHECK(scene->images[size_t(m.base_color.image)].name == "Default_albedo.jpg");
}

TEST_CASE("NormalTangentTest: normal map and generated tangents") {
    auto scene = loadGltf(sample("NormalTangentTest"));
    REQUIRE(scene.ok());
    REQUIRE(scene->materials.size() == 1);
    const MaterialData& m = scene->materials[0];
    REQUIRE(m.normal.image >= 0);
    CHECK_FALSE(scene->images[size_t(m.normal.image)].srgb);
    CHECK(scene->samplers.size() == 1);
    CHECK(scene->samplers[0].min_filter == Filter::Nearest);
    CHECK(scene->samplers[0].mip_filter == MipFilter::Linear);
    for (const auto& v : scene->vertices) {
        if (std::fabs(glm::dot(v.normal, glm::vec3(v.tangent))) > 1e-3f) {
            FAIL_CHECK("tangent not orthogonal to normal");
            break;
        }
    }
}

TEST_CASE("AlphaBlendModeTest: OPAQUE, MASK with cutoffs, BLEND, double sided") {
    auto scene = loadGltf(sample("AlphaBlendModeTest"));
    REQUIRE(scene.ok());
    std::map<std::string, const MaterialData*> by_name;
    for (const auto& m : scene->materials) by_name[m.name] = &m;
    REQUIRE(by_name.count("MatBlend") == 1);
    REQUIRE(by_name.count("MatCutoff25") == 1);
    CHECK(by_name["MatBlend"]->alpha_mode == AlphaMode::Blend);
    CHECK(by_name["MatCutoff25"]->alpha_mode == AlphaMode::Mask);
    CHECK(by_name["MatCutoff25"]->alpha_cutoff == doctest::Approx(0.25));
    CHECK(by_name["MatCutoffDefault"]->alpha_cutoff == doctest::Approx(0.5));
    CHECK(by_name["MatOpaque"]->alpha_mode == AlphaMode::Opaque);
    CHECK(by_name["MatOpaque"]->double_sided);
    CHECK(by_name["MatBlend"]->roughness_factor == doctest::Approx(0.8));
    // occlusion and metallicRoughness share one linear image: decoded once.
    const MaterialData& bed = *by_name["MatBed"];
    CHECK(bed.occlusion.image == bed.metallic_roughness.image);
    CHECK(scene->images.size() == 4);
}

TEST_CASE("TextureCoordinateTest: only TEXCOORD_0, UVs within the texture") {
    auto scene = loadGltf(sample("TextureCoordinateTest"));
    REQUIRE(scene.ok());
    for (const auto& m : scene->materials) CHECK(m.base_color.tex_coord == 0);
    CHECK(scene->images.size() == 1);
    CHECK(scene->images[0].width == 512);
}

TEST_CASE("generated tangents agree with WaterBottle's authored ones") {
    // The same mesh without TANGENT (and without images, which are not needed).
    TempDir dir;
    json gltf;
    std::ifstream(sample("WaterBottle")) >> gltf;
    for (auto& primitive : gltf["meshes"][0]["primitives"])
        primitive["attributes"].erase("TANGENT");
    for (const char* key : {"images", "textures", "samplers"}) gltf.erase(key);
    gltf["materials"] = json::array({json::object()});
    writeText(dir.path() / "bottle.gltf", gltf.dump());
    fs::copy_file(samplesDir() / "WaterBottle" / "WaterBottle.bin", dir.path() / "WaterBottle.bin");
    auto authored = loadGltf(sample("WaterBottle"));
    auto generated = loadGltf(dir.path() / "bottle.gltf");
    REQUIRE(authored.ok());
    REQUIRE(generated.ok());
    REQUIRE(authored->vertices.size() == generated->vertices.size());
    size_t same_direction = 0;
    size_t same_handedness = 0;
    for (size_t i = 0; i < authored->vertices.size(); ++i) {
        const glm::vec4 a = authored->vertices[i].tangent;
        const glm::vec4 g = generated->vertices[i].tangent;
        if (glm::dot(glm::vec3(a), glm::vec3(g)) > 0.9f) ++same_direction;
        if (a.w == g.w) ++same_handedness;
    }
    const double n = double(authored->vertices.size());
    MESSAGE("tangent direction agrees for " << same_direction / n * 100 << "%, handedness for "
                                            << same_handedness / n * 100 << "%");
    CHECK(same_direction > 0.9 * n);
    CHECK(same_handedness > 0.95 * n);
}
