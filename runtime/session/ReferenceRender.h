// ReferenceRender: the reference of the direct light (render::ReferencePass) as an HDR image,
// its on-disk cache, and relMSE of a tier's HDR image against it — what `lantern render
// --reference`, `lantern bench --tiers` and the tests use.
//
// Contract: render thread (the session's); the cache touches only its own directory and may
// be shared by processes (a file is written under a temporary name and renamed into place,
// so a reader sees a whole reference or none). The session's renderer must have been made
// with RendererDesc::debug_hdr_readback (and, for the reference, PassKind::Compute on a CPU
// device and DeviceDesc::ray_tracing on a ray-query device); each function says so otherwise.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/Result.h"
#include "image/HdrImage.h"
#include "render/Renderer.h"
#include "session/RenderSession.h"
#include "tier/TierPolicy.h"

namespace lantern::session {

// The size the bench and tests compare at (the references are 160x90).
constexpr uint32_t kReferenceWidth = 160, kReferenceHeight = 90;

// What a cached reference depends on. `shaders`: referenceShaderHash(); `scene`:
// sceneFileHash() of the scene file; the camera, the size and the samples per pixel.
struct ReferenceKey {
    uint64_t shaders = 0;
    uint64_t scene = 0;
    render::Camera camera;
    uint32_t width = kReferenceWidth, height = kReferenceHeight;
    uint32_t spp = render::kReferenceDefaultSpp;
    // "ref-<16 hex digits>.pfm", a hash of every field and kReferenceCacheVersion.
    std::string fileName() const;
};

// FNV-1a 64 over the SPIR-V of every shader the reference image goes through: Reference.comp
// (and what it includes, compiled in), the G-buffer pass, the blended forward pass and the
// shadow map it samples. A changed shader is a new key.
uint64_t referenceShaderHash();
// FNV-1a 64 over the scene file's bytes and, for a .gltf, each file its buffers and images
// name by a relative uri (data: uris are in the file already). Errors name the file.
Result<uint64_t> sceneFileHash(const std::filesystem::path& scene);

// <user cache dir>/reference (XDG_CACHE_HOME or ~/.cache, as the pipeline cache); empty
// where there is no home: no caching.
std::filesystem::path defaultReferenceCacheDir();

class ReferenceCache {
public:
    explicit ReferenceCache(std::filesystem::path dir) : m_dir(std::move(dir)) {}
    std::filesystem::path pathOf(const ReferenceKey& key) const { return m_dir / key.fileName(); }
    // The image of `key`, or nothing (a miss: absent, unreadable or the wrong size).
    std::optional<ImageF> load(const ReferenceKey& key) const;
    Result<void> store(const ReferenceKey& key, const ImageF& image) const;

private:
    std::filesystem::path m_dir;
};

// A read-back HDR target as RGB floats (alpha dropped).
ImageF toImageF(const render::HdrImage& hdr);

// One frame of one view of `camera` at width x height (with `content`: extra lights and
// instances) drawn with the renderer's current toggles: its HDR target (radiance before
// exposure) as RGB floats.
Result<ImageF> renderHdr(RenderSession& session, const render::Camera& camera, uint32_t width,
                         uint32_t height, const render::FrameContent& content = {});

struct ReferenceImage {
    ImageF image;
    bool cached = false;  // loaded from the cache, not drawn
    double ms = 0.0;      // wall time to draw it (a cache hit: to load it)
};
// The reference at `key`'s camera and size: from `cache` where it has it, else drawn (and
// stored there). The renderer's toggles come back as they were.
// The key covers the scene file, not `content`: pass a cache only for frames without content.
Result<ReferenceImage> referenceImage(RenderSession& session, const ReferenceKey& key,
                                      const ReferenceCache* cache,
                                      const render::FrameContent& content = {});
// The key of `camera` at the default size and spp for this session's scene.
Result<ReferenceKey> referenceKeyFor(const RenderSession& session, const render::Camera& camera);

// relMSE (image/HdrImage.h, on exposed radiance, kRelMseEpsilon) of `tier`'s HDR image of
// the reference's camera and size against `reference`. The hook TierBench calls per tier:
// raster and rt-shadows today, the ReSTIR tiers when they are in. The renderer's toggles come
// back as they were.
Result<double> relmseAgainstReference(RenderSession& session, tier::Tier tier,
                                      const ReferenceKey& key, const ImageF& reference,
                                      const render::FrameContent& content = {});
// The same for `frames` consecutive frames with the camera still: each frame's relMSE alone
// (no averaging of output frames), in order. The ReSTIR tiers' reservoirs accumulate over
// them (the first frame starts without history: the call before ends with other toggles).
Result<std::vector<double>> relmseSeries(RenderSession& session, tier::Tier tier,
                                         const ReferenceKey& key, const ImageF& reference,
                                         uint32_t frames, const render::FrameContent& content = {});

}  // namespace lantern::session
