// Images: glTF images to RGBA8. tinygltf only fetches the encoded bytes (see
// keepEncodedImage, our image loader callback: tinygltf's own would decode every
// image at once, whatever its size); decoding happens here, on first use by a
// material, so unused images cost nothing and each colour space is decoded once.
// Before a decode, the size in the image's header is checked against the limits:
// a 16384² PNG used to reach a 3.5 GB peak inside stb before anything could say no.
#include <algorithm>
#include <climits>
#include <cstring>
#include <filesystem>

#include <stb_image.h>

#include "scene/GltfInternal.h"

namespace lantern::gltf {

bool keepEncodedImage(tinygltf::Image* image, int /*image_index*/, std::string* /*err*/,
                      std::string* /*warn*/, int /*req_width*/, int /*req_height*/,
                      const unsigned char* bytes, int size, void* /*user_data*/) {
    // tinygltf hands over bufferView images without checking the view against
    // its buffer; those bytes are taken later through bufferViewBytes().
    if (image->bufferView >= 0) return true;
    image->image.assign(bytes, bytes + std::max(size, 0));
    image->as_is = true;
    return true;
}

namespace {

std::string imageLabel(const tinygltf::Image& image, size_t index) {
    std::string label = indexed("images", index);
    if (!image.uri.empty()) label += " ('" + image.uri + "')";
    return label;
}

Result<ImageData> decodeImage(const LoadContext& ctx, size_t index, const ByteSpan& bytes,
                              bool srgb) {
    const auto& image = ctx.model.images[index];
    const std::string label = imageLabel(image, index);
    if (bytes.size == 0) return ctx.fail(label, "no image data");
    if (bytes.size > size_t(INT_MAX)) return ctx.fail(label, "encoded image larger than 2 GiB");
    int width = 0;
    int height = 0;
    int channels = 0;
    // Asking for 4 channels makes stb expand grey/RGB to RGBA and reduce
    // 16-bit PNGs to 8 bits, which is exactly the ImageData format.
    stbi_uc* pixels =
        stbi_load_from_memory(bytes.data, int(bytes.size), &width, &height, &channels, 4);
    if (pixels == nullptr) {
        const char* reason = stbi_failure_reason();
        return ctx.fail(label, std::string("cannot decode: ") + (reason ? reason : "unknown"));
    }
    ImageData data;
    data.name = image.uri.empty() ? indexed("images", index) : image.uri;
    data.source = ctx.file;
    data.field = label;
    data.width = uint32_t(width);
    data.height = uint32_t(height);
    data.srgb = srgb;
    data.rgba.assign(pixels, pixels + size_t(width) * size_t(height) * 4);
    stbi_image_free(pixels);
    return data;
}

}  // namespace

// stb reads the size from the header alone (PNG IHDR, JPEG SOF) without decoding.
Result<void> ImageTable::checkSize(size_t index, const ByteSpan& bytes) {
    const std::string label = imageLabel(m_ctx.model.images[index], index);
    if (bytes.size == 0) return m_ctx.fail(label, "no image data");
    if (bytes.size > size_t(INT_MAX)) return m_ctx.fail(label, "encoded image larger than 2 GiB");
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(bytes.data, int(bytes.size), &width, &height, &channels)) {
        const char* reason = stbi_failure_reason();
        return m_ctx.fail(label, std::string("cannot decode: cannot read the image header: ") +
                                     (reason ? reason : "unknown"));
    }
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    const uint32_t max_side = m_ctx.limits.max_image_side;
    if (width <= 0 || height <= 0 || uint32_t(width) > max_side || uint32_t(height) > max_side) {
        return m_ctx.fail(label, size + " exceeds the largest image side " +
                                     std::to_string(max_side) + "; refused before decoding");
    }
    const uint64_t pixels = uint64_t(width) * uint64_t(height);
    const uint64_t budget = m_ctx.limits.max_scene_pixels;
    if (pixels > budget || m_pixels > budget - pixels) {
        return m_ctx.fail(label, size + " would bring the scene's decoded images to " +
                                     std::to_string(m_pixels + pixels) +
                                     " pixels, over the budget of " + std::to_string(budget) +
                                     "; refused before decoding");
    }
    m_pixels += pixels;
    return {};
}

Result<int32_t> ImageTable::imageFor(int gltf_image, bool srgb, SceneData& scene) {
    const auto key = std::make_pair(gltf_image, srgb);
    if (auto found = m_emitted.find(key); found != m_emitted.end()) return found->second;
    const auto& image = m_ctx.model.images[size_t(gltf_image)];
    ByteSpan bytes{image.image.data(), image.image.size()};
    if (image.bufferView >= 0) {
        auto view = bufferViewBytes(m_ctx, image.bufferView,
                                    imageLabel(image, size_t(gltf_image)) + ".bufferView");
        if (!view) return makeError(view.error());
        bytes = *view;
    }
    if (auto r = checkSize(size_t(gltf_image), bytes); !r) return makeError(r.error());
    auto decoded = decodeImage(m_ctx, size_t(gltf_image), bytes, srgb);
    if (!decoded) return makeError(decoded.error());
    const auto index = int32_t(scene.images.size());
    scene.images.push_back(std::move(*decoded));
    m_emitted.emplace(key, index);
    return index;
}

Result<void> checkImagesPresent(const LoadContext& ctx, const std::string& base_dir,
                                const UriGuard& guard) {
    for (size_t i = 0; i < ctx.model.images.size(); ++i) {
        const auto& image = ctx.model.images[i];
        if (image.bufferView >= 0 || !image.image.empty()) continue;
        if (const std::string why = guard.refusal(decodeUri(image.uri)); !why.empty())
            return ctx.fail(indexed("images", i) + ".uri", "'" + image.uri + "' refused: " + why);
        const auto expected = std::filesystem::path(base_dir) / image.uri;
        return ctx.fail(imageLabel(image, i),
                        "image file not found or empty: " + expected.string());
    }
    return {};
}

}  // namespace lantern::gltf
