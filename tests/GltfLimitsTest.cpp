// loadGltf() against hostile files (issue 12): JSON nested 20 000 deep, a valid 16384²
// PNG, uris that climb out of the scene's folder, accessors with absurd counts. Each
// is refused before the expensive or dangerous work, with an error naming the file,
// the field and the limit.
#include <doctest/doctest.h>

#include <sys/resource.h>

#include <array>
#include <initializer_list>

#include "GltfTestAssets.h"
#include "scene/GltfLoader.h"

using namespace lantern;
using namespace lantern::test;

namespace {

std::string loadError(const fs::path& file, std::initializer_list<std::string> parts,
                      const GltfLimits& limits = {}) {
    auto scene = loadGltf(file, limits);
    REQUIRE_FALSE(scene.ok());
    const std::string& error = scene.error();
    MESSAGE(error);
    CHECK_MESSAGE(error.find(file.string() + ": ") == 0, error);
    for (const auto& part : parts) CHECK_MESSAGE(error.find(part) != std::string::npos, error);
    return error;
}

void loadsFine(const fs::path& file, const GltfLimits& limits = {}) {
    auto scene = loadGltf(file, limits);
    REQUIRE_MESSAGE(scene.ok(), (scene.ok() ? "" : scene.error()));
}

// The quad with `extras` nested `depth` arrays deep (spliced in as text: nlohmann
// would recurse building it).
fs::path deepAsset(const fs::path& dir, size_t depth, bool glb) {
    AssetBuilder asset = quadAsset();
    asset.gltf["extras"] = "DEEP";
    const fs::path file = glb ? asset.writeGlb(dir, "deep") : asset.writeGltf(dir, "deep");
    std::ifstream in(file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string nested = std::string(depth, '[') + std::string(depth, ']');
    const size_t at = bytes.find("\"DEEP\"");
    REQUIRE(at != std::string::npos);
    bytes.replace(at, 6, nested);
    if (glb) {
        // Keep the JSON chunk a multiple of 4 bytes (spaces are JSON whitespace) and the
        // chunk and file lengths honest.
        const size_t delta = nested.size() - 6;
        const size_t pad = (4 - delta % 4) % 4;
        bytes.insert(at + nested.size(), pad, ' ');
        const auto get32 = [&bytes](size_t offset) {
            uint32_t v = 0;
            for (int i = 0; i < 4; ++i)
                v |= uint32_t(uint8_t(bytes[offset + size_t(i)])) << (8 * i);
            return v;
        };
        const auto put32 = [&bytes](size_t offset, uint32_t v) {
            for (int i = 0; i < 4; ++i) bytes[offset + size_t(i)] = char(v >> (8 * i));
        };
        put32(12, get32(12) + uint32_t(delta + pad));
        put32(8, uint32_t(bytes.size()));
    }
    std::ofstream(file, std::ios::binary) << bytes;
    return file;
}

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0) {
    static const auto table = [] {
        std::array<uint32_t, 256> t{};
        for (uint32_t n = 0; n < 256; ++n) {
            uint32_t c = n;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[n] = c;
        }
        return t;
    }();
    crc = ~crc;
    for (size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
    return ~crc;
}

// A valid side x side PNG, 1-bit grey, all black, in stored (uncompressed) deflate
// blocks: a few MB on disk, side² x 4 bytes once decoded to RGBA8.
void writeHugePng(const fs::path& path, uint32_t side) {
    std::vector<uint8_t> raw;
    const size_t row = side / 8 + 1;  // filter byte + packed bits
    raw.assign(row * side, 0);
    std::vector<uint8_t> z = {0x78, 0x01};
    for (size_t at = 0; at < raw.size();) {
        const size_t n = std::min<size_t>(65535, raw.size() - at);
        z.push_back(at + n == raw.size() ? 1 : 0);
        z.insert(z.end(), {uint8_t(n), uint8_t(n >> 8), uint8_t(~n), uint8_t(~n >> 8)});
        z.insert(z.end(), raw.begin() + long(at), raw.begin() + long(at + n));
        at += n;
    }
    uint32_t a = 1, b = 0;  // adler32 of all zeros
    for (size_t i = 0; i < raw.size(); ++i) b = (b + a) % 65521;
    const uint32_t adler = (b << 16) | a;
    z.insert(z.end(),
             {uint8_t(adler >> 24), uint8_t(adler >> 16), uint8_t(adler >> 8), uint8_t(adler)});
    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    const auto chunk = [&png](const char* type, const std::vector<uint8_t>& data) {
        const uint32_t n = uint32_t(data.size());
        png.insert(png.end(), {uint8_t(n >> 24), uint8_t(n >> 16), uint8_t(n >> 8), uint8_t(n)});
        std::vector<uint8_t> body(type, type + 4);
        body.insert(body.end(), data.begin(), data.end());
        png.insert(png.end(), body.begin(), body.end());
        const uint32_t c = crc32(body.data(), body.size());
        png.insert(png.end(), {uint8_t(c >> 24), uint8_t(c >> 16), uint8_t(c >> 8), uint8_t(c)});
    };
    const uint8_t s3 = uint8_t(side >> 24), s2 = uint8_t(side >> 16), s1 = uint8_t(side >> 8),
                  s0 = uint8_t(side);
    chunk("IHDR", {s3, s2, s1, s0, s3, s2, s1, s0, 1, 0, 0, 0, 0});
    chunk("IDAT", z);
    chunk("IEND", {});
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
}

long peakRssMiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss / 1024;
}

}  // namespace

TEST_CASE("gltf limits: 20 000-deep nested extras are refused before parsing, naming the depth") {
    TempDir dir;
    for (const bool glb : {false, true}) {
        CAPTURE(glb);
        loadError(deepAsset(dir.path(), 20000, glb),
                  {"JSON nested deeper than 64 levels", "refused before parsing"});
        // Within the limit (the top-level object and `extras` are two of the 64): fine.
        loadsFine(deepAsset(dir.path(), 60, glb));
    }
    // Brackets inside a string are text, not nesting.
    AssetBuilder asset = quadAsset();
    asset.gltf["extras"] = std::string(5000, '[') + "\\\"" + std::string(5000, '{');
    loadsFine(asset.writeGltf(dir.path(), "brackets-in-string"));
    // The limit is the caller's to set.
    GltfLimits tight;
    tight.max_json_depth = 3;
    loadError(quadAsset().writeGltf(dir.path(), "tight"), {"deeper than 3 levels"}, tight);
}

TEST_CASE("gltf limits: a valid 16384x16384 PNG is refused from its header, never decoded") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());
    writeHugePng(dir.path() / "logo.png", 16384);
    const long before = peakRssMiB();
    loadError(asset.writeGltf(dir.path(), "huge"),
              {"images[0] ('logo.png')", "16384x16384 exceeds the largest image side 8192",
               "refused before decoding"});
    // Decoding would have taken 1 GiB of RGBA alone; the file itself is 32 MiB.
    CHECK(peakRssMiB() - before < 300);
}

TEST_CASE("gltf limits: image side and the scene's pixel budget come from the caller") {
    TempDir dir;
    AssetBuilder asset = quadAsset();
    addTexturedMaterial(asset, dir.path());  // one image, used as sRGB and as linear data
    const fs::path file = asset.writeGltf(dir.path(), "budget");
    loadsFine(file);
    GltfLimits small_device;
    small_device.max_image_side = 64;  // as a device's maxImageDimension2D would say
    loadError(file, {"images[0] ('logo.png')", "exceeds the largest image side 64"}, small_device);
    // The budget counts every decode: the second (linear) use of the image is refused.
    auto scene = loadGltf(file);
    REQUIRE(scene.ok());
    REQUIRE(scene->images.size() == 2);
    const uint64_t one = uint64_t(scene->images[0].width) * scene->images[0].height;
    GltfLimits budget;
    budget.max_scene_pixels = one + one / 2;
    loadError(file,
              {"images[0] ('logo.png')", "over the budget of " + std::to_string(one + one / 2),
               "refused before decoding"},
              budget);
    budget.max_scene_pixels = 2 * one;
    loadsFine(file, budget);
}

TEST_CASE("gltf limits: uris stay inside the scene's folder") {
    TempDir dir;
    const fs::path scene_dir = dir.path() / "scene";
    fs::create_directories(scene_dir / "textures");
    // Real files outside the folder: without the check these would load.
    fs::copy_file(samplesDir() / "BoxTextured" / "CesiumLogoFlat.png", dir.path() / "secret.png");
    AssetBuilder base = quadAsset();
    addTexturedMaterial(base, scene_dir);
    fs::create_symlink(dir.path() / "secret.png", scene_dir / "link.png");
    const std::pair<std::string, std::string> refused[] = {
        {"../secret.png", "leads outside the scene's folder"},
        {"%2E%2E/secret.png", "leads outside the scene's folder"},  // percent-escaped ..
        {"textures/../../secret.png", "leads outside the scene's folder"},
        {(dir.path() / "secret.png").string(), "an absolute path"},
        {"link.png", "leads outside the scene's folder"},  // a symlink out
        {"logo.png%00.txt", "control character"},
    };
    for (const auto& c : refused) {
        CAPTURE(c.first);
        AssetBuilder asset = base;
        asset.gltf["images"][0]["uri"] = c.first;
        loadError(asset.writeGltf(scene_dir, "climb"), {"images[0].uri", "refused", c.second});
    }
    // A buffer may not climb out either.
    AssetBuilder buffer = quadAsset();
    buffer.writeGltf(dir.path(), "outside");  // dir/outside.bin exists
    json gltf = buffer.gltf;
    gltf["buffers"] = json::array({{{"uri", "../outside.bin"}, {"byteLength", buffer.bin.size()}}});
    writeText(scene_dir / "buffer.gltf", gltf.dump());
    loadError(scene_dir / "buffer.gltf", {"buffers[0].uri", "'../outside.bin' refused"});
    // Inside is fine, through a subfolder and back.
    fs::copy_file(scene_dir / "logo.png", scene_dir / "textures" / "logo.png");
    for (const char* uri : {"textures/logo.png", "textures/../logo.png", "textures%2Flogo.png"}) {
        CAPTURE(uri);
        AssetBuilder asset = base;
        asset.gltf["images"][0]["uri"] = uri;
        loadsFine(asset.writeGltf(scene_dir, "inside"));
    }
}

TEST_CASE("gltf limits: every accessor's count is capped, with or without a bufferView") {
    TempDir dir;
    const std::string over = std::to_string((uint64_t(1) << 22) + 1);
    {
        AssetBuilder asset = quadAsset();
        asset.gltf["accessors"][0].erase("bufferView");  // all zeros, nothing to read
        asset.gltf["accessors"][0]["count"] = (uint64_t(1) << 22) + 1;
        loadError(asset.writeGltf(dir.path(), "zeros"),
                  {"accessors[0].count (POSITION of meshes[0].primitives[0])",
                   over + " elements exceed the limit of 4194304 per accessor"});
    }
    {
        AssetBuilder asset = quadAsset();
        asset.gltf["accessors"][2]["count"] = uint64_t(1) << 40;  // indices, with a view
        loadError(asset.writeGltf(dir.path(), "huge-count"),
                  {"accessors[2].count (indices of meshes[0].primitives[0])", "exceed the limit"});
    }
    {
        AssetBuilder asset = quadAsset();
        const std::vector<uint8_t> index = {1};
        const std::vector<float> value = {5, 5, 5};
        const int index_view = asset.addView(index.data(), index.size());
        const int value_view = asset.addView(value.data(), value.size() * 4);
        asset.gltf["accessors"][0]["sparse"] = {
            {"count", 100},
            {"indices", {{"bufferView", index_view}, {"componentType", kUnsignedByte}}},
            {"values", {{"bufferView", value_view}}}};
        loadError(asset.writeGltf(dir.path(), "sparse"),
                  {"accessors[0].sparse.count (POSITION of meshes[0].primitives[0])",
                   "100 is not in [1, count 4]"});
    }
    GltfLimits three;
    three.max_accessor_elements = 3;
    loadError(quadAsset().writeGltf(dir.path(), "capped"),
              {"accessors[0].count", "4 elements exceed the limit of 3 per accessor"}, three);
    GltfLimits scene_cap;
    scene_cap.max_scene_vertices = 3;
    loadError(quadAsset(true).writeGltf(dir.path(), "scene-cap"),
              {"meshes[0].primitives[0]", "4 vertices, over the limit of 3"}, scene_cap);
}
