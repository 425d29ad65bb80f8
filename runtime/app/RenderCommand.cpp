// `lantern render` and `lantern demo`: N cameras of one scene in one frame → PNGs.
#include <cstdio>
#include <filesystem>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/RenderOptions.h"
#include "image/HdrImage.h"
#include "image/Image.h"
#include "session/ReferenceRender.h"
#include "session/RenderSession.h"
#include "session/TierCalibration.h"

namespace lantern::app {

namespace {

void printTimings(const render::FrameTimings& t, uint32_t views) {
    if (!t.valid) {
        std::printf("GPU times: this device has no timestamps\n");
        return;
    }
    std::printf("GPU times of the last frame (ms): shadow %.3f tlas %.3f", t.shadow_ms, t.tlas_ms);
    for (uint32_t v = 0; v < views; ++v) {
        std::printf(
            " | view%u forward %.3f (rays %.3f restir %.3f gi %.3f) tonemap %.3f "
            "readback %.3f",
            v, t.forward_ms[v], t.rt_shadow_ms[v], t.restir_ms[v], t.restir_gi_ms[v],
            t.tonemap_ms[v], t.readback_ms[v]);
    }
    std::printf(" | frame %.3f; CPU record %.3f\n", t.gpu_total_ms, t.cpu_record_ms);
}

int runRender(RenderOptions& options, const char* who) {
    auto session = session::RenderSession::create(options.session);
    if (!session) {
        std::fprintf(stderr, "%s: %s\n", who, session.error().c_str());
        return 1;
    }
    if (auto why = session::checkForcedTier(**session, options.tier); !why.empty()) {
        std::fprintf(stderr, "%s: %s\n", who, why.c_str());
        return 2;
    }
    session::applyTier((*session)->renderer(), options.tier);
    if (options.reference) {
        auto& r = (*session)->renderer();
        if (!r.referenceAvailable()) {
            std::fprintf(stderr,
                         "%s: --reference: needs a device that traces rays (ray query or an RT "
                         "pipeline) and compute lighting passes; this one traces by %s\n",
                         who, vk::rayPathName(r.rtPath()));
            return 2;
        }
        render::RenderToggles toggles = r.toggles();
        toggles.reference = true;
        toggles.reference_spp = options.spp;
        r.setToggles(toggles);
        std::printf(
            "reference: every light with its own ray, %u emissive samples per pixel "
            "(delta lights: 1 is exact)\n",
            options.spp);
    }
    if (options.restir_unbiased) {
        render::RenderToggles toggles = (*session)->renderer().toggles();
        toggles.restir_unbiased = true;
        (*session)->renderer().setToggles(toggles);
    }
    if (options.rt_primary) {
        auto& r = (*session)->renderer();
        if (!r.rtPrimaryAvailable()) {
            std::fprintf(
                stderr, "%s: --primary rt: needs ray tracing and restir-di: %s\n", who,
                r.restirBlocker().empty() ? "no RT G-buffer pass" : r.restirBlocker().c_str());
            return 2;
        }
        render::RenderToggles toggles = r.toggles();
        toggles.rt_primary = true;
        r.setToggles(toggles);
    }
    if (options.tier != tier::Tier::Raster)
        std::printf("tier %s, rays by %s\n", tier::tierName(options.tier),
                    vk::rayPathName((*session)->renderer().rtPath()));
    auto requests = options.requests((*session)->scene());
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec) {
        std::fprintf(stderr, "%s: --out %s: %s\n", who, options.out_dir.c_str(),
                     ec.message().c_str());
        return 1;
    }
    render::CompletedFrame last;
    std::vector<Image8> images(requests.size());
    std::vector<ImageF> hdr(requests.size());
    for (auto& request : requests) request.read_hdr = options.reference;
    auto keep = [&](const render::CompletedFrame& frame) {
        for (const auto& view : frame.hdr) hdr[view.view] = session::toImageF(view);
        last.frame = frame.frame;
        last.timings = frame.timings;
        for (const auto& view : frame.images) {
            Image8& img = images[view.view];
            img.width = view.width;
            img.height = view.height;
            img.rgba.assign(view.rgba, view.rgba + size_t(view.width) * view.height * 4);
        }
    };
    auto& renderer = (*session)->renderer();
    for (uint32_t f = 0; f < options.frames; ++f) renderer.render(requests, keep);
    renderer.flush(keep);
    for (size_t i = 0; i < images.size(); ++i) {
        const auto path = options.out_dir / ("view" + std::to_string(i) + ".png");
        if (auto written = writePng(path, images[i]); !written) {
            std::fprintf(stderr, "%s: %s\n", who, written.error().c_str());
            return 1;
        }
        std::printf("wrote %s (%ux%u)\n", path.c_str(), images[i].width, images[i].height);
        if (!options.reference) continue;
        const auto pfm = options.out_dir / ("view" + std::to_string(i) + ".pfm");
        if (auto written = writePfm(pfm, hdr[i]); !written) {
            std::fprintf(stderr, "%s: %s\n", who, written.error().c_str());
            return 1;
        }
        std::printf("wrote %s (HDR radiance before exposure, float32 RGB)\n", pfm.c_str());
    }
    printTimings(last.timings, static_cast<uint32_t>(requests.size()));
    const uint32_t errors = (*session)->device().validationErrorCount();
    if (errors > 0) {
        std::fprintf(stderr, "%s: %u validation error(s)\n", who, errors);
        return 3;
    }
    return 0;
}

}  // namespace

int renderCommand(int argc, char** argv) {
    auto line = parseRenderOptions(argc, argv, {});
    if (!line) {
        std::fprintf(stderr, "lantern render: %s\n", line.error().c_str());
        return 2;
    }
    if (line->help) return 0;
    return runRender(line->options, "lantern render");
}

}  // namespace lantern::app
