#include "ArenaMaterials.h"

#include <string>

#include "Random.h"
#include "Textures.h"

namespace lantern::scenegen {
namespace {

constexpr int kNearest = 9728;
constexpr int kLinear = 9729;
constexpr int kLinearMipmapLinear = 9987;
constexpr int kRepeat = 10497;
constexpr int kClampToEdge = 33071;

// Big maps for what fills the screen (ground, walls), small ones for props.
constexpr int kLargeMap = 256;
constexpr int kSmallMap = 128;

Json textureRef(int texture, int tex_coord = 0) {
    Json ref{{"index", texture}};
    if (tex_coord != 0) ref["texCoord"] = tex_coord;
    return ref;
}

Json pbr(glm::vec4 base_colour, float metallic, float roughness) {
    return Json{{"baseColorFactor",
                 Json::array({base_colour.r, base_colour.g, base_colour.b, base_colour.a})},
                {"metallicFactor", metallic},
                {"roughnessFactor", roughness}};
}

Json material(const std::string& name, Json pbr_block) {
    return Json{{"name", name}, {"pbrMetallicRoughness", std::move(pbr_block)}};
}

// Textures of one map set; -1 where the set has no such map.
struct MapTextures {
    int base_color = -1;
    int metal_rough = -1;
    int normal = -1;
    int occlusion = -1;
};

MapTextures addMaps(GltfWriter& writer, MaterialMaps maps, int sampler) {
    MapTextures t;
    auto add = [&](Image& image) {
        return image.width > 0 ? writer.addTexture(std::move(image), sampler) : -1;
    };
    t.base_color = add(maps.base_color);
    t.metal_rough = add(maps.metal_rough);
    t.normal = add(maps.normal);
    t.occlusion = add(maps.occlusion);
    return t;
}

// A textured opaque material; factors stay 1 where a map carries the value.
Json texturedMaterial(const std::string& name, const MapTextures& t, float roughness) {
    Json block = pbr(glm::vec4(1.0f), 1.0f, roughness);
    block["baseColorTexture"] = textureRef(t.base_color);
    if (t.metal_rough >= 0) {
        block["metallicRoughnessTexture"] = textureRef(t.metal_rough);
    } else {
        block["metallicFactor"] = 0.0f;  // no map: a plain dielectric
    }
    Json m = material(name, std::move(block));
    m["normalTexture"] = textureRef(t.normal);
    m["normalTexture"]["scale"] = 1.0f;
    if (t.occlusion >= 0) {
        m["occlusionTexture"] = textureRef(t.occlusion);
        m["occlusionTexture"]["strength"] = 1.0f;
    }
    return m;
}

void addSpheres(GltfWriter& writer, ArenaMaterials& out) {
    // Dielectric red and metallic gold: the two classic rows of a roughness chart.
    const glm::vec4 dielectric(0.75f, 0.12f, 0.1f, 1.0f);
    const glm::vec4 gold(1.0f, 0.77f, 0.34f, 1.0f);
    for (int metal = 0; metal < 2; ++metal) {
        for (int step = 0; step < ArenaMaterials::kSphereRoughnessSteps; ++step) {
            const float roughness = 0.1f + 0.2f * static_cast<float>(step);
            const std::string name =
                "sphere_m" + std::to_string(metal) + "_r" + std::to_string(step);
            const Json block = pbr(metal ? gold : dielectric, static_cast<float>(metal), roughness);
            out.spheres[static_cast<std::size_t>(metal * ArenaMaterials::kSphereRoughnessSteps +
                                                 step)] = writer.addMaterial(material(name, block));
        }
    }
}

struct Samplers {
    int repeat = -1;
    int clamp = -1;
    int cutout = -1;
};

Samplers addSamplers(GltfWriter& writer) {
    Samplers s;
    s.repeat = writer.addSampler(Json{{"name", "repeat_trilinear"},
                                      {"magFilter", kLinear},
                                      {"minFilter", kLinearMipmapLinear},
                                      {"wrapS", kRepeat},
                                      {"wrapT", kRepeat}});
    // A baked map spans its surface exactly once: clamping keeps the far edge from
    // bleeding into the near one under bilinear filtering.
    s.clamp = writer.addSampler(Json{{"name", "clamp_linear"},
                                     {"magFilter", kLinear},
                                     {"minFilter", kLinearMipmapLinear},
                                     {"wrapS", kClampToEdge},
                                     {"wrapT", kClampToEdge}});
    // Cut-outs stay crisp up close with nearest magnification.
    s.cutout = writer.addSampler(Json{{"name", "repeat_cutout"},
                                      {"magFilter", kNearest},
                                      {"minFilter", kLinearMipmapLinear},
                                      {"wrapS", kRepeat},
                                      {"wrapT", kRepeat}});
    return s;
}

void addSpecialMaterials(GltfWriter& writer, ArenaMaterials& out, int leaf_texture) {
    Json leaves_block = pbr(glm::vec4(1.0f), 0.0f, 0.7f);
    leaves_block["baseColorTexture"] = textureRef(leaf_texture);
    Json leaves = material("leaf_lattice", std::move(leaves_block));
    leaves["alphaMode"] = "MASK";
    leaves["alphaCutoff"] = 0.5f;
    leaves["doubleSided"] = true;
    out.leaves = writer.addMaterial(std::move(leaves));

    // Dark, clear water: almost all of what shows is the renderer's reflection and
    // refraction; the alpha is the fallback for a renderer that does neither.
    Json water = material("water", pbr({0.02f, 0.05f, 0.06f, 0.6f}, 0.0f, 0.05f));
    water["alphaMode"] = "BLEND";
    water["extras"]["lantern_water"] = true;
    out.water = writer.addMaterial(std::move(water));
}

}  // namespace

LanternMaterials addLanternMaterials(GltfWriter& writer) {
    LanternMaterials out;
    out.iron = writer.addMaterial(material("iron", pbr({0.08f, 0.08f, 0.09f, 1.0f}, 1, 0.45f)));
    // Warm, nearly clear glass: transmission where the renderer has it, else a
    // blended pane that still lets the glow through.
    Json glass = material("lantern_glass", pbr({1.0f, 0.93f, 0.8f, 0.3f}, 0.0f, 0.08f));
    glass["alphaMode"] = "BLEND";
    glass["doubleSided"] = true;
    glass["extensions"]["KHR_materials_transmission"]["transmissionFactor"] = 0.9f;
    writer.useExtension("KHR_materials_transmission");
    out.glass = writer.addMaterial(std::move(glass));
    Json glow = material("lantern_glow", pbr({1.0f, 0.9f, 0.7f, 1.0f}, 0.0f, 0.6f));
    glow["emissiveFactor"] = Json::array({1.0f, 0.66f, 0.32f});
    // Above 1 on purpose: the strength extension exists for emitters brighter than
    // a [0, 1] factor can say.
    glow["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = 6.0f;
    writer.useExtension("KHR_materials_emissive_strength");
    out.glow = writer.addMaterial(std::move(glow));
    return out;
}

ArenaMaterials addArenaMaterials(GltfWriter& writer, std::uint64_t seed) {
    Rng rng(seed);
    const Samplers samplers = addSamplers(writer);
    const int repeat = samplers.repeat;
    ArenaMaterials out;
    // Drawn in a fixed order, one seed each: a new map added at the end leaves the
    // others' pixels be.
    const MapTextures paving = addMaps(writer, makePavingTiles(rng.next(), kLargeMap), repeat);
    const MapTextures stone = addMaps(writer, makeStoneBlocks(rng.next(), kLargeMap), repeat);
    const MapTextures wood = addMaps(writer, makeWoodPlanks(rng.next(), kSmallMap), repeat);
    const int leaf = writer.addTexture(makeLeafLattice(rng.next(), kSmallMap), samplers.cutout);
    const int baked = writer.addTexture(makeEdgeOcclusion(rng.next(), kSmallMap), samplers.clamp);
    const MapTextures plaster = addMaps(writer, makePlaster(rng.next(), kLargeMap), repeat);
    const MapTextures metal = addMaps(writer, makeHammeredMetal(rng.next(), kSmallMap), repeat);
    const MapTextures pool = addMaps(writer, makePoolTiles(rng.next(), kSmallMap), repeat);

    out.paving = writer.addMaterial(texturedMaterial("paving", paving, 1.0f));
    out.stone = writer.addMaterial(texturedMaterial("stone", stone, 0.9f));
    Json stone_baked = texturedMaterial("stone_wall_baked", stone, 0.9f);
    stone_baked["occlusionTexture"] = textureRef(baked, 1);
    stone_baked["occlusionTexture"]["strength"] = 1.0f;
    out.stone_baked = writer.addMaterial(std::move(stone_baked));
    out.wood = writer.addMaterial(texturedMaterial("wood", wood, 1.0f));
    out.plaster = writer.addMaterial(texturedMaterial("plaster", plaster, 0.85f));
    out.metal = writer.addMaterial(texturedMaterial("hammered_steel", metal, 1.0f));
    out.pool_tiles = writer.addMaterial(texturedMaterial("pool_tiles", pool, 1.0f));
    addSpecialMaterials(writer, out, leaf);
    out.lantern = addLanternMaterials(writer);
    addSpheres(writer, out);
    return out;
}

}  // namespace lantern::scenegen
