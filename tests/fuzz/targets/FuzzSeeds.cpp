// lantern_fuzz_seeds OUT: writes the seed corpus of every fuzz target into
// OUT/<target>/ (tests/fuzz/README.md), each seed made by the real encoder of its
// format: net/Wire encode of every sample message (tests/NetTestUtil.h, one per type),
// encodeBeacon, encodeSnapshot of a played game, chunkSnapshot, JpegSlicer's tables
// and slices, and small generated glTF/GLB files (tests/GltfTestAssets.h). Names are
// stable, so a rerun rewrites the same files. Not a fuzz target: no libFuzzer main.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <stb/stb_image_write.h>

#include "FuzzUtil.h"
#include "GltfTestAssets.h"
#include "NetTestUtil.h"
#include "game/Simulation.h"
#include "net/Beacon.h"
#include "net/SnapshotChunks.h"
#include "stream/JpegSlicer.h"

namespace fs = std::filesystem;
using namespace lantern;

namespace {

fs::path g_out;
size_t g_written = 0;

void seed(const std::string& target, const std::string& name, std::span<const uint8_t> bytes) {
    const fs::path dir = g_out / target;
    fs::create_directories(dir);
    std::ofstream(dir / name, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    ++g_written;
}

std::vector<uint8_t> concat(std::initializer_list<uint8_t> head, std::span<const uint8_t> tail) {
    std::vector<uint8_t> out(head);
    out.insert(out.end(), tail.begin(), tail.end());
    return out;
}

void wireSeeds() {
    const auto write = [](const std::string& prefix, const std::vector<net::Message>& messages) {
        for (const net::Message& m : messages) {
            const net::MessageType type = net::messageType(m);
            const std::string name = net::receiveRule(uint8_t(type))->name;
            const std::vector<uint8_t> bytes = net::encode(m);
            LANTERN_FUZZ_CHECK(!bytes.empty(), "%s does not encode", name.c_str());
            seed("wire", prefix + "raw-" + name, concat({0}, bytes));
            seed("wire", prefix + "framed-" + name,
                 concat({1, uint8_t(type)}, fuzz::payloadOf(bytes)));
        }
    };
    write("", net::test::sampleMessages());
    write("max-", net::test::maximalMessages());
}

void beaconSeeds() {
    for (uint8_t role = 0; role <= net::kBeaconRoleMax; ++role) {
        net::Beacon b;
        b.session = "friday";
        b.machine_id = 0x1122334455667788ull;
        b.display_name = role == 0 ? "" : "Zoë";
        b.score = 4321;
        b.term = 7;
        b.role = net::BeaconRole(role);
        b.host_port = b.role == net::BeaconRole::Host ? 47300 : 0;
        b.following = b.role == net::BeaconRole::Peer ? 0x99ull : 0;
        b.roster_hash = 0xA1B2C3D4E5F60718ull;
        b.player_count = role;
        const std::vector<uint8_t> bytes = net::encodeBeacon(b);
        LANTERN_FUZZ_CHECK(!bytes.empty(), "beacon does not encode");
        seed("beacon", std::string("role-") + net::beaconRoleName(b.role), bytes);
    }
}

// A game played for a while: players that moved, fireflies caught.
std::vector<uint8_t> playedSnapshot(uint32_t fireflies, uint32_t players, int ticks) {
    game::GameConfig config;
    config.seed = 7;
    config.firefly_count = fireflies;
    game::Simulation sim(config);
    std::vector<game::PlayerId> ids;
    for (uint32_t i = 0; i < players; ++i) ids.push_back(sim.joinPlayer(i ? "bot" : "ann"));
    for (int t = 0; t < ticks; ++t) {
        for (size_t i = 0; i < ids.size(); ++i) {
            game::PlayerInput in;
            in.sequence = uint32_t(t + 1);
            in.move_x = i % 2 ? 1.0f : -0.5f;
            in.move_y = 1.0f;
            in.jump = t % 40 == 0;
            (void)sim.submitInput(ids[i], in);
        }
        sim.tick();
    }
    return sim.saveSnapshot();
}

void snapshotSeeds() {
    const std::vector<uint8_t> small = playedSnapshot(4, 2, 30);
    const std::vector<uint8_t> full = playedSnapshot(240, 8, 120);
    seed("snapshot", "small-resealed", concat({1}, small));
    seed("snapshot", "small", concat({0}, small));
    seed("snapshot", "default-resealed", concat({1}, full));
    std::vector<uint8_t> records;
    for (const net::SnapshotChunk& c : net::chunkSnapshot(120, full)) {
        fuzz::appendRecord(records, 0, fuzz::payloadOf(net::encode(c)));
    }
    seed("snapshot_chunks", "default", records);
    records.clear();
    for (const net::SnapshotChunk& c : net::chunkSnapshot(30, small)) {
        fuzz::appendRecord(records, 0, fuzz::payloadOf(net::encode(c)));
    }
    seed("snapshot_chunks", "small", records);
}

// A frame with gradients and a hard-edged box, so slices differ from each other.
std::vector<uint8_t> testPicture(uint32_t w, uint32_t h) {
    std::vector<uint8_t> px(size_t(w) * h * 4);
    for (uint32_t y = 0; y < h; ++y) {
        for (uint32_t x = 0; x < w; ++x) {
            uint8_t* p = &px[(size_t(y) * w + x) * 4];
            const bool box = x > w / 2 && x < w * 3 / 4 && y > h / 4 && y < h / 2;
            p[0] = uint8_t(255 * x / w), p[1] = uint8_t(255 * y / h), p[2] = box ? 255 : 40;
            p[3] = 255;
        }
    }
    return px;
}

void sliceSeed(const std::string& name, uint32_t w, uint32_t h, int quality, size_t budget,
               int frames) {
    stream::JpegSlicer slicer;
    const std::vector<uint8_t> px = testPicture(w, h);
    stream::SliceConfig config;
    config.quality = quality;
    config.byte_budget = budget;
    std::vector<uint8_t> records;
    for (int f = 1; f <= frames; ++f) {
        Result<stream::SlicedFrame> sliced =
            slicer.encode({px.data(), w, h, size_t(w) * 4}, config);
        LANTERN_FUZZ_CHECK(sliced.ok(), "slicer: %s", sliced.error().c_str());
        if (f == 1) {
            const net::JpegTables tables{uint8_t(quality), sliced->tables->bytes};
            fuzz::appendRecord(records, 0, fuzz::payloadOf(net::encode(tables)));
        }
        const auto& slices = sliced->slices;
        for (size_t i = 0; i < slices.size(); ++i) {
            net::FrameSlice s;
            s.view = 1;
            s.frame_id = uint32_t(f);
            s.tick = uint32_t(f * 2);
            s.last_input_applied = uint32_t(f);
            s.slice_index = uint8_t(i);
            s.slice_count = uint8_t(slices.size());
            s.view_width = uint16_t(w), s.view_height = uint16_t(h);
            s.x = uint16_t(slices[i].x), s.y = uint16_t(slices[i].y);
            s.width = uint16_t(slices[i].width), s.height = uint16_t(slices[i].height);
            s.quality = uint8_t(quality);
            s.render_done_us = 100, s.readback_done_us = 200, s.encode_done_us = 300;
            s.send_us = 400;
            s.jpeg.assign(slices[i].bytes.begin(), slices[i].bytes.end());
            const std::vector<uint8_t> bytes = net::encode(s);
            LANTERN_FUZZ_CHECK(!bytes.empty(), "slice %zu does not encode", i);
            const bool last = i + 1 == slices.size();
            fuzz::appendRecord(records, last ? 3 : 1, fuzz::payloadOf(bytes));
        }
    }
    seed("slice", name, records);
}

void sliceSeeds() {
    sliceSeed("bands-64x48-q75", 64, 48, 75, stream::kDefaultSliceBudget, 2);
    sliceSeed("tiles-96x32-q90", 96, 32, 90, 300, 1);
    sliceSeed("odd-40x24-q40", 40, 24, 40, stream::kDefaultSliceBudget, 1);
}

std::string base64(const std::vector<uint8_t>& b) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < b.size(); i += 3) {
        const uint32_t n = uint32_t(b[i]) << 16 | (i + 1 < b.size() ? uint32_t(b[i + 1]) << 8 : 0) |
                           (i + 2 < b.size() ? b[i + 2] : 0);
        out += k[n >> 18 & 63];
        out += k[n >> 12 & 63];
        out += i + 1 < b.size() ? k[n >> 6 & 63] : '=';
        out += i + 2 < b.size() ? k[n & 63] : '=';
    }
    return out;
}

std::vector<uint8_t> tinyPng() {
    const std::vector<uint8_t> px = testPicture(4, 4);
    std::vector<uint8_t> png;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* out = static_cast<std::vector<uint8_t>*>(ctx);
            out->insert(out->end(), static_cast<uint8_t*>(data),
                        static_cast<uint8_t*>(data) + size);
        },
        &png, 4, 4, 4, px.data(), 16);
    return png;
}

std::vector<uint8_t> readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void gltfSeeds() {
    using test::json;
    const auto embedded = [](test::AssetBuilder asset, const std::string& name) {
        asset.gltf["buffers"] =
            json::array({{{"uri", "data:application/octet-stream;base64," + base64(asset.bin)},
                          {"byteLength", asset.bin.size()}}});
        const std::string text = asset.gltf.dump();
        seed("gltf", name, {reinterpret_cast<const uint8_t*>(text.data()), text.size()});
    };
    test::TempDir dir;
    test::AssetBuilder quad = test::quadAsset(true);
    embedded(quad, "quad.gltf");
    seed("gltf", "quad.glb", readFile(quad.writeGlb(dir.path(), "quad")));

    // Textured, the PNG in the GLB's BIN chunk; a light, a camera, a child node.
    test::AssetBuilder textured = test::quadAsset(false);
    const std::vector<uint8_t> png = tinyPng();
    const int view = textured.addView(png.data(), png.size());
    textured.gltf["images"] = json::array({{{"bufferView", view}, {"mimeType", "image/png"}}});
    textured.gltf["samplers"] = json::array({{{"magFilter", 9728}, {"wrapS", 33071}}});
    textured.gltf["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
    textured.gltf["materials"] = json::array(
        {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0}}},
          {"normalTexture", {{"index", 0}, {"scale", 0.5}}},
          {"alphaMode", "MASK"},
          {"doubleSided", true}}});
    textured.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    textured.gltf["extensionsUsed"] = json::array({"KHR_lights_punctual"});
    textured.gltf["extensions"] = {
        {"KHR_lights_punctual",
         {{"lights", json::array({{{"type", "spot"}, {"intensity", 3}, {"range", 10}}})}}}};
    textured.gltf["cameras"] =
        json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}}}}});
    textured.gltf["nodes"][0]["children"] = json::array({1, 2});
    textured.gltf["nodes"].push_back(
        {{"translation", {0, 2, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    textured.gltf["nodes"].push_back({{"camera", 0}, {"rotation", {0, 0.7071, 0, 0.7071}}});
    seed("gltf", "textured.glb", readFile(textured.writeGlb(dir.path(), "textured")));
    embedded(textured, "textured.gltf");

    // A triangle strip without indices, u8 normalized UVs (KHR_mesh_quantization), a
    // sparse accessor.
    test::AssetBuilder strip;
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const std::vector<uint8_t> uvs = {0, 255, 255, 255, 0, 0, 255, 0};
    const int pos = strip.add(positions, test::kFloat, "VEC3", 3);
    strip.gltf["accessors"][size_t(pos)]["min"] = {0, 0, 0};
    strip.gltf["accessors"][size_t(pos)]["max"] = {1, 1, 0};
    const std::vector<uint16_t> sparse_index = {2};
    const std::vector<float> sparse_value = {0, 2, 0};
    const int si = strip.addView(sparse_index.data(), 2);
    const int sv = strip.addView(sparse_value.data(), 12);
    strip.gltf["accessors"][size_t(pos)]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", si}, {"componentType", test::kUnsignedShort}}},
        {"values", {{"bufferView", sv}}}};
    const int uv = strip.add(uvs, test::kUnsignedByte, "VEC2", 2, true);
    strip.addPrimitive({{"POSITION", pos}, {"TEXCOORD_0", uv}}, -1, 5);
    strip.gltf["extensionsUsed"] = json::array({"KHR_mesh_quantization"});
    strip.gltf["extensionsRequired"] = json::array({"KHR_mesh_quantization"});
    embedded(strip, "strip-sparse.gltf");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: lantern_fuzz_seeds OUT (writes OUT/<target>/...)\n");
        return 2;
    }
    g_out = argv[1];
    wireSeeds();
    beaconSeeds();
    snapshotSeeds();
    sliceSeeds();
    gltfSeeds();
    std::printf("lantern_fuzz_seeds: %zu seeds under %s\n", g_written, g_out.c_str());
    return 0;
}
