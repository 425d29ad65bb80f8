// Materials: glTF materials, textures and samplers to MaterialData/SamplerData.
// Indices are kept (materials[i] stays materials[i]) so that primitives and
// samplers need no remapping; only images are remapped, per colour space.
#include <algorithm>

#include "scene/GltfInternal.h"

namespace lantern::gltf {
namespace {

struct MinFilter {
    Filter filter;
    MipFilter mip;
};

// A missing filter means "implementation defined"; we choose full trilinear.
MinFilter minFilterOf(int gl_filter, bool& known) {
    known = true;
    switch (gl_filter) {
        case -1:
            return {Filter::Linear, MipFilter::Linear};
        case TINYGLTF_TEXTURE_FILTER_NEAREST:
            return {Filter::Nearest, MipFilter::None};
        case TINYGLTF_TEXTURE_FILTER_LINEAR:
            return {Filter::Linear, MipFilter::None};
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
            return {Filter::Nearest, MipFilter::Nearest};
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
            return {Filter::Linear, MipFilter::Nearest};
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
            return {Filter::Nearest, MipFilter::Linear};
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR:
            return {Filter::Linear, MipFilter::Linear};
        default:
            known = false;
            return {Filter::Linear, MipFilter::Linear};
    }
}

Filter magFilterOf(int gl_filter, bool& known) {
    known = gl_filter == -1 || gl_filter == TINYGLTF_TEXTURE_FILTER_NEAREST ||
            gl_filter == TINYGLTF_TEXTURE_FILTER_LINEAR;
    return gl_filter == TINYGLTF_TEXTURE_FILTER_NEAREST ? Filter::Nearest : Filter::Linear;
}

Wrap wrapOf(int gl_wrap, bool& known) {
    known = true;
    switch (gl_wrap) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT:
            return Wrap::Repeat;
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
            return Wrap::ClampToEdge;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
            return Wrap::MirroredRepeat;
        default:
            known = false;
            return Wrap::Repeat;
    }
}

// One texture slot of a material, as the glTF JSON spells it.
struct TextureSlot {
    int texture = -1;
    int tex_coord = 0;
    double scale = 1.0;
    bool srgb = false;
    std::string field;  // e.g. "materials[0].normalTexture"
};

Result<TextureRef> convertTexture(const LoadContext& ctx, const TextureSlot& slot,
                                  ImageTable& images, SceneData& scene) {
    TextureRef ref;
    if (slot.texture < 0) return ref;
    const auto& model = ctx.model;
    if (auto problem = rangeProblem(slot.texture, model.textures.size(), "textures");
        !problem.empty()) {
        return ctx.fail(slot.field + ".index", problem);
    }
    const auto& texture = model.textures[size_t(slot.texture)];
    const std::string texture_field = indexed("textures", size_t(slot.texture));
    if (texture.sampler >= 0) {
        if (auto problem = rangeProblem(texture.sampler, model.samplers.size(), "samplers");
            !problem.empty()) {
            return ctx.fail(texture_field + ".sampler", problem);
        }
        ref.sampler = texture.sampler;
    }
    if (texture.source < 0) {
        // Only an extension (KTX2, WebP, ...) could supply it; none is supported.
        ctx.warn(texture_field + " has no source image; " + slot.field + " is ignored");
        return TextureRef{};
    }
    if (auto problem = rangeProblem(texture.source, model.images.size(), "images");
        !problem.empty()) {
        return ctx.fail(texture_field + ".source", problem);
    }
    if (slot.tex_coord < 0 || slot.tex_coord > 1) {
        ctx.warn(slot.field + ".texCoord " + std::to_string(slot.tex_coord) +
                 " is not loaded (only TEXCOORD_0/1); TEXCOORD_0 is used");
    } else {
        ref.tex_coord = uint32_t(slot.tex_coord);
    }
    ref.scale = float(slot.scale);
    auto image = images.imageFor(texture.source, slot.srgb, scene);
    if (!image) return makeError(image.error());
    ref.image = *image;
    return ref;
}

float emissiveStrength(const tinygltf::Material& material) {
    auto found = material.extensions.find("KHR_materials_emissive_strength");
    if (found == material.extensions.end() || !found->second.IsObject()) return 1.0f;
    const auto& value = found->second.Get("emissiveStrength");
    return value.IsNumber() ? float(value.GetNumberAsDouble()) : 1.0f;
}

// KHR_materials_transmission's factor: the renderer approximates transmission by
// blending (it has no refraction pass), so only the factor is kept.
float transmissionFactor(const tinygltf::Material& material) {
    auto found = material.extensions.find("KHR_materials_transmission");
    if (found == material.extensions.end() || !found->second.IsObject()) return 0.0f;
    const auto& value = found->second.Get("transmissionFactor");
    return value.IsNumber() ? float(value.GetNumberAsDouble()) : 0.0f;
}

// Lantern's own marker (glTF extras, so other viewers ignore it): animated water.
bool isWater(const tinygltf::Material& material) {
    if (!material.extras.IsObject() || !material.extras.Has("lantern_water")) return false;
    const auto& value = material.extras.Get("lantern_water");
    return value.IsBool() && value.Get<bool>();
}

AlphaMode alphaModeOf(const LoadContext& ctx, const tinygltf::Material& material,
                      const std::string& field) {
    if (material.alphaMode == "MASK") return AlphaMode::Mask;
    if (material.alphaMode == "BLEND") return AlphaMode::Blend;
    if (material.alphaMode != "OPAQUE") {
        ctx.warn(field + ".alphaMode '" + material.alphaMode + "' is unknown; OPAQUE is used");
    }
    return AlphaMode::Opaque;
}

// Factors only; textures are filled in by convertMaterialTextures().
MaterialData materialFactors(const LoadContext& ctx, const tinygltf::Material& material,
                             const std::string& field) {
    MaterialData data;
    data.name = material.name;
    const auto& pbr = material.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4) {
        data.base_color_factor = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1],
                                           pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
    }
    if (material.emissiveFactor.size() == 3) {
        data.emissive_factor = glm::vec3(material.emissiveFactor[0], material.emissiveFactor[1],
                                         material.emissiveFactor[2]);
    }
    data.emissive_strength = emissiveStrength(material);
    data.metallic_factor = float(pbr.metallicFactor);
    data.roughness_factor = float(pbr.roughnessFactor);
    data.alpha_cutoff = float(material.alphaCutoff);
    data.alpha_mode = alphaModeOf(ctx, material, field);
    data.double_sided = material.doubleSided;
    data.transmission = transmissionFactor(material);
    data.water = isWater(material);
    return data;
}

Result<void> convertMaterialTextures(const LoadContext& ctx, const tinygltf::Material& material,
                                     const std::string& field, ImageTable& images, SceneData& scene,
                                     MaterialData& data) {
    const auto& pbr = material.pbrMetallicRoughness;
    const std::string pbr_field = field + ".pbrMetallicRoughness";
    // Colour maps are sRGB-encoded; every other map holds linear data.
    const std::pair<TextureSlot, TextureRef*> slots[] = {
        {{pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, 1.0, true,
          pbr_field + ".baseColorTexture"},
         &data.base_color},
        {{pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, 1.0, false,
          pbr_field + ".metallicRoughnessTexture"},
         &data.metallic_roughness},
        {{material.normalTexture.index, material.normalTexture.texCoord,
          material.normalTexture.scale, false, field + ".normalTexture"},
         &data.normal},
        {{material.occlusionTexture.index, material.occlusionTexture.texCoord,
          material.occlusionTexture.strength, false, field + ".occlusionTexture"},
         &data.occlusion},
        {{material.emissiveTexture.index, material.emissiveTexture.texCoord, 1.0, true,
          field + ".emissiveTexture"},
         &data.emissive},
    };
    for (const auto& [slot, target] : slots) {
        auto ref = convertTexture(ctx, slot, images, scene);
        if (!ref) return makeError(ref.error());
        *target = *ref;
    }
    return {};
}

}  // namespace

void convertSamplers(const LoadContext& ctx, SceneData& scene) {
    for (size_t i = 0; i < ctx.model.samplers.size(); ++i) {
        const auto& sampler = ctx.model.samplers[i];
        SamplerData data;
        bool known_min = true;
        bool known_mag = true;
        bool known_s = true;
        bool known_t = true;
        const MinFilter min = minFilterOf(sampler.minFilter, known_min);
        data.min_filter = min.filter;
        data.mip_filter = min.mip;
        data.mag_filter = magFilterOf(sampler.magFilter, known_mag);
        data.wrap_s = wrapOf(sampler.wrapS, known_s);
        data.wrap_t = wrapOf(sampler.wrapT, known_t);
        if (!known_min || !known_mag || !known_s || !known_t) {
            ctx.warn(indexed("samplers", i) +
                     " has an unknown filter or wrap value; linear/repeat "
                     "is used for it");
        }
        scene.samplers.push_back(data);
    }
}

Result<void> convertMaterials(const LoadContext& ctx, ImageTable& images, SceneData& scene) {
    for (size_t i = 0; i < ctx.model.materials.size(); ++i) {
        const auto& material = ctx.model.materials[i];
        const std::string field = indexed("materials", i);
        MaterialData data = materialFactors(ctx, material, field);
        auto textures = convertMaterialTextures(ctx, material, field, images, scene, data);
        if (!textures) return textures;
        scene.materials.push_back(std::move(data));
    }
    return {};
}

}  // namespace lantern::gltf
