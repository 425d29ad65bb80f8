#include "session/ReferenceRender.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "session/TierCalibration.h"
#include "spv/AlphaCutout.frag.h"
#include "spv/Forward.frag.h"
#include "spv/Forward.vert.h"
#include "spv/Gbuffer.frag.h"
#include "spv/GbufferMasked.frag.h"
#include "spv/Reference.comp.h"
#include "spv/Shadow.vert.h"

namespace lantern::session {

namespace {

// Bump when C++ code that shapes the reference changes meaning (light packing, the
// G-buffer's formats): the shaders' hash does not see it.
constexpr uint64_t kReferenceCacheVersion = 1;

constexpr uint64_t kFnvBasis = 0xcbf29ce484222325ull;

uint64_t fnv(uint64_t h, const void* data, size_t bytes) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < bytes; ++i) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

template <typename T>
uint64_t fnvValue(uint64_t h, const T& v) {
    return fnv(h, &v, sizeof(v));
}

Result<uint64_t> hashFile(uint64_t h, const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(path.string() + ": cannot read (scene hash)");
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                  std::istreambuf_iterator<char>()};
    return fnv(fnvValue(h, bytes.size()), bytes.data(), bytes.size());
}

}  // namespace

std::string ReferenceKey::fileName() const {
    uint64_t h = fnvValue(kFnvBasis, kReferenceCacheVersion);
    h = fnvValue(h, shaders);
    h = fnvValue(h, scene);
    for (float f : {camera.eye.x, camera.eye.y, camera.eye.z, camera.target.x, camera.target.y,
                    camera.target.z, camera.yfov_degrees, camera.znear, camera.zfar})
        h = fnvValue(h, f);
    h = fnvValue(h, width);
    h = fnvValue(h, height);
    h = fnvValue(h, spp);
    char name[32];
    std::snprintf(name, sizeof(name), "ref-%016llx.pfm", static_cast<unsigned long long>(h));
    return name;
}

uint64_t referenceShaderHash() {
    uint64_t h = kFnvBasis;
    h = fnv(h, kSpv_Reference_comp, sizeof(kSpv_Reference_comp));
    h = fnv(h, kSpv_Forward_vert, sizeof(kSpv_Forward_vert));
    h = fnv(h, kSpv_Gbuffer_frag, sizeof(kSpv_Gbuffer_frag));
    h = fnv(h, kSpv_GbufferMasked_frag, sizeof(kSpv_GbufferMasked_frag));
    h = fnv(h, kSpv_Forward_frag, sizeof(kSpv_Forward_frag));
    h = fnv(h, kSpv_Shadow_vert, sizeof(kSpv_Shadow_vert));
    return fnv(h, kSpv_AlphaCutout_frag, sizeof(kSpv_AlphaCutout_frag));
}

Result<uint64_t> sceneFileHash(const std::filesystem::path& scene) {
    auto h = hashFile(kFnvBasis, scene);
    if (!h) return h;
    if (scene.extension() != ".gltf") return h;
    std::ifstream in(scene);
    const nlohmann::json gltf = nlohmann::json::parse(in, nullptr, false);
    if (gltf.is_discarded()) return makeError(scene.string() + ": not JSON (scene hash)");
    uint64_t out = *h;
    for (const char* list : {"buffers", "images"}) {
        if (!gltf.contains(list) || !gltf[list].is_array()) continue;
        for (const auto& item : gltf[list]) {
            if (!item.contains("uri") || !item["uri"].is_string()) continue;
            const std::string uri = item["uri"];
            if (uri.rfind("data:", 0) == 0) continue;
            auto file = hashFile(out, scene.parent_path() / uri);
            if (!file) return file;
            out = *file;
        }
    }
    return out;
}

std::filesystem::path defaultReferenceCacheDir() {
    const std::filesystem::path base = vk::userCacheDir();
    return base.empty() ? base : base / "reference";
}

std::optional<ImageF> ReferenceCache::load(const ReferenceKey& key) const {
    if (m_dir.empty()) return std::nullopt;
    std::error_code ec;
    if (!std::filesystem::exists(pathOf(key), ec)) return std::nullopt;
    auto image = readPfm(pathOf(key));
    if (!image || image->width != key.width || image->height != key.height) return std::nullopt;
    return std::move(*image);
}

Result<void> ReferenceCache::store(const ReferenceKey& key, const ImageF& image) const {
    if (m_dir.empty()) return {};
    std::error_code ec;
    std::filesystem::create_directories(m_dir, ec);
    if (ec) return makeError(m_dir.string() + ": " + ec.message());
    const auto final_path = pathOf(key);
    auto temp = final_path;
    temp += ".tmp" + std::to_string(::getpid());
    if (auto w = writePfm(temp, image); !w) return w;
    std::filesystem::rename(temp, final_path, ec);
    if (ec) return makeError(final_path.string() + ": " + ec.message());
    return {};
}

ImageF toImageF(const render::HdrImage& hdr) {
    ImageF out = ImageF::make(hdr.width, hdr.height);
    for (size_t i = 0; i < hdr.texels.size(); ++i)
        for (int c = 0; c < 3; ++c) out.rgb[i * 3 + size_t(c)] = hdr.texels[i][c];
    return out;
}

Result<ImageF> renderHdr(RenderSession& session, const render::Camera& camera, uint32_t width,
                         uint32_t height, const render::FrameContent& content) {
    render::Renderer& renderer = session.renderer();
    if (!renderer.desc().debug_hdr_readback)
        return makeError("HDR readback: the renderer was made without debug_hdr_readback");
    if (width > renderer.desc().max_width || height > renderer.desc().max_height)
        return makeError("HDR readback: " + std::to_string(width) + "x" + std::to_string(height) +
                         " is larger than the renderer's views");
    render::ViewRequest request{camera, width, height, false, 0};
    request.read_hdr = true;
    ImageF out;
    auto keep = [&](const render::CompletedFrame& frame) {
        for (const render::HdrImage& h : frame.hdr) out = toImageF(h);
    };
    renderer.render(std::span(&request, 1), keep, content);
    renderer.flush(keep);
    if (!out.valid() || out.width != width) return makeError("HDR readback: no image came back");
    return out;
}

Result<ReferenceKey> referenceKeyFor(const RenderSession& session, const render::Camera& camera) {
    auto scene = sceneFileHash(session.scene().source);
    if (!scene) return makeError(scene.error());
    ReferenceKey key;
    key.shaders = referenceShaderHash();
    key.scene = *scene;
    key.camera = camera;
    return key;
}

Result<ReferenceImage> referenceImage(RenderSession& session, const ReferenceKey& key,
                                      const ReferenceCache* cache,
                                      const render::FrameContent& content) {
    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&] {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
    };
    if (cache != nullptr) {
        if (auto hit = cache->load(key)) return ReferenceImage{std::move(*hit), true, elapsed()};
    }
    render::Renderer& renderer = session.renderer();
    if (!renderer.referenceAvailable())
        return makeError(
            "the reference needs a device with ray query (VK_KHR_ray_query) and "
            "compute lighting passes; this renderer traces by " +
            std::string(vk::rayPathName(renderer.rtPath())));
    const render::RenderToggles before = renderer.toggles();
    render::RenderToggles toggles = before;
    toggles.reference = true;
    renderer.setToggles(toggles);
    auto image = renderHdr(session, key.camera, key.width, key.height, content);
    renderer.setToggles(before);
    if (!image) return makeError(image.error());
    ReferenceImage out{std::move(*image), false, elapsed()};
    if (cache != nullptr) {
        if (auto stored = cache->store(key, out.image); !stored)
            std::fprintf(stderr, "reference cache: %s\n", stored.error().c_str());
    }
    return out;
}

Result<double> relmseAgainstReference(RenderSession& session, tier::Tier tier,
                                      const ReferenceKey& key, const ImageF& reference,
                                      const render::FrameContent& content) {
    auto series = relmseSeries(session, tier, key, reference, 1, content);
    if (!series) return makeError(series.error());
    return series->front();
}

Result<std::vector<double>> relmseSeries(RenderSession& session, tier::Tier tier,
                                         const ReferenceKey& key, const ImageF& reference,
                                         uint32_t frames, const render::FrameContent& content) {
    render::Renderer& renderer = session.renderer();
    const render::RenderToggles before = renderer.toggles();
    render::RenderToggles toggles = before;
    toggles.reference = false;
    renderer.setToggles(toggles);
    applyTier(renderer, tier);
    std::vector<double> out;
    for (uint32_t f = 0; f < frames; ++f) {
        auto image = renderHdr(session, key.camera, key.width, key.height, content);
        if (!image) {
            renderer.setToggles(before);
            return makeError(image.error());
        }
        auto e = relMse(*image, reference, renderer.desc().exposure);
        if (!e) {
            renderer.setToggles(before);
            return makeError(e.error());
        }
        out.push_back(*e);
    }
    renderer.setToggles(before);
    return out;
}

}  // namespace lantern::session
