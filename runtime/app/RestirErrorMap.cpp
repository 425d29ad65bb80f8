#include "app/RestirErrorMap.h"

#include <algorithm>
#include <functional>
#include <numeric>

#include "session/TierCalibration.h"
#include "shared/Gpu.h"

namespace lantern::app {

using nlohmann::json;

const char* pixelClassName(PixelClass c) {
    switch (c) {
        case PixelClass::Dark:
            return "dark";
        case PixelClass::NoRestirLight:
            return "no_restir_light";
        case PixelClass::Umbra:
            return "umbra";
        case PixelClass::PenumbraPoints:
            return "penumbra_points";
        case PixelClass::PenumbraEmissive:
            return "penumbra_emissive";
        case PixelClass::LitPoints:
            return "lit_points";
        case PixelClass::LitEmissive:
            return "lit_emissive";
        case PixelClass::Count:
            break;
    }
    return "?";
}

namespace {

double luminanceAt(const ImageF& image, size_t p, double exposure) {
    const float* c = &image.rgb[p * 3];
    return exposure * (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
}

}  // namespace

PixelClasses classify(const BruteLight& light, const ImageF& reference, double exposure) {
    PixelClasses out;
    out.width = reference.width;
    out.height = reference.height;
    const size_t pixels = size_t(reference.width) * reference.height;
    out.of.resize(pixels, PixelClass::NoRestirLight);
    for (size_t p = 0; p < pixels; ++p) {
        bool dark = true;
        for (size_t c = 0; c < 3; ++c) {
            const double r = double(reference.rgb[p * 3 + c]) * exposure;
            dark = dark && r * r < kRelMseEpsilon;
        }
        const double unshadowed = light.unshadowed[p], shadowed = light.shadowed[p];
        PixelClass k = PixelClass::NoRestirLight;
        if (dark) {
            k = PixelClass::Dark;
        } else if (unshadowed > 0.01 * luminanceAt(reference, p, exposure)) {
            const double v = std::clamp(shadowed / unshadowed, 0.0, 1.0);
            // Most of the pixel's light from emissive triangles: of what reaches it where any
            // does, else of what would unshadowed (the point-only image is shadowed too).
            const double points = light.points[p];
            const bool emissive = shadowed > 0.0 ? points < 0.5 * shadowed : false;
            if (v < kUmbra)
                k = PixelClass::Umbra;
            else if (v <= kLit)
                k = emissive ? PixelClass::PenumbraEmissive : PixelClass::PenumbraPoints;
            else
                k = emissive ? PixelClass::LitEmissive : PixelClass::LitPoints;
        }
        out.of[p] = k;
        ++out.count[size_t(k)];
    }
    return out;
}

Result<PixelClasses> classifyPixels(session::RenderSession& session,
                                    const session::ReferenceKey& key, const ImageF& reference,
                                    ImageF& brute) {
    render::Renderer& renderer = session.renderer();
    const render::RenderToggles before = renderer.toggles();
    const double exposure = renderer.desc().exposure;
    session::applyTier(renderer, tier::Tier::RestirDi);
    const render::RenderToggles restir = renderer.toggles();
    // Sun, sky and the surfaces' own emission (no ReSTIR light), then each way with them.
    const uint32_t ways[4] = {LANTERN_RESTIR_BRUTE_NO_POINTS | LANTERN_RESTIR_BRUTE_NO_TRIANGLES,
                              0u, LANTERN_RESTIR_BRUTE_NO_VISIBILITY,
                              LANTERN_RESTIR_BRUTE_NO_TRIANGLES};
    std::vector<ImageF> images;
    for (const uint32_t flags : ways) {
        render::RenderToggles t = restir;
        t.restir_brute_force = true;
        t.restir_brute_flags = flags;
        renderer.setToggles(t);
        auto image = session::renderHdr(session, key.camera, key.width, key.height);
        renderer.setToggles(before);
        if (!image) return makeError("error map: brute force: " + image.error());
        images.push_back(std::move(*image));
    }
    brute = images[1];
    const size_t pixels = size_t(key.width) * key.height;
    BruteLight light;
    for (std::vector<double>* v : {&light.shadowed, &light.unshadowed, &light.points})
        v->resize(pixels);
    for (size_t p = 0; p < pixels; ++p) {
        const double base = luminanceAt(images[0], p, exposure);
        light.shadowed[p] = std::max(luminanceAt(images[1], p, exposure) - base, 0.0);
        light.unshadowed[p] = std::max(luminanceAt(images[2], p, exposure) - base, 0.0);
        light.points[p] = std::max(luminanceAt(images[3], p, exposure) - base, 0.0);
    }
    return classify(light, reference, exposure);
}

std::vector<double> pixelErrors(const ImageF& image, const ImageF& reference, double exposure) {
    const size_t pixels = size_t(reference.width) * reference.height;
    std::vector<double> out(pixels, 0.0);
    for (size_t p = 0; p < pixels; ++p) {
        for (size_t c = 0; c < 3; ++c) {
            const double a = double(image.rgb[p * 3 + c]) * exposure;
            const double r = double(reference.rgb[p * 3 + c]) * exposure;
            out[p] += (a - r) * (a - r) / (r * r + kRelMseEpsilon);
        }
    }
    return out;
}

namespace {

double medianOf(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// The share of `errors`' sum in its `n` largest entries.
double topShare(std::vector<double> errors, size_t n) {
    const double total = std::accumulate(errors.begin(), errors.end(), 0.0);
    n = std::min(n, errors.size());
    std::partial_sort(errors.begin(), errors.begin() + ptrdiff_t(n), errors.end(),
                      std::greater<>());
    const double top = std::accumulate(errors.begin(), errors.begin() + ptrdiff_t(n), 0.0);
    return total > 0.0 ? top / total : 0.0;
}

}  // namespace

json errorShares(const std::vector<ImageF>& frames, const ImageF& reference, double exposure,
                 const PixelClasses& classes) {
    std::array<double, kPixelClasses> sum{};
    double total = 0.0;
    std::vector<double> top16, top1pc;
    json worst = json::array();
    const size_t pixels = classes.of.size();
    for (const ImageF& image : frames) {
        const std::vector<double> e = pixelErrors(image, reference, exposure);
        const double frame_total = std::accumulate(e.begin(), e.end(), 0.0);
        for (size_t p = 0; p < pixels; ++p) sum[size_t(classes.of[p])] += e[p];
        total += frame_total;
        top16.push_back(topShare(e, 16));
        top1pc.push_back(topShare(e, std::max<size_t>(pixels / 100, 1)));
        const size_t w = size_t(std::max_element(e.begin(), e.end()) - e.begin());
        worst.push_back({{"x", w % classes.width},
                         {"y", w / classes.width},
                         {"class", pixelClassName(classes.of[w])},
                         {"share", frame_total > 0.0 ? e[w] / frame_total : 0.0},
                         {"luminance", luminanceAt(image, w, exposure)},
                         {"reference", luminanceAt(reference, w, exposure)}});
    }
    json by_class = json::object();
    for (size_t k = 0; k < kPixelClasses; ++k) {
        const double n = double(classes.count[k]) * 3.0 * double(frames.size());
        by_class[pixelClassName(PixelClass(k))] = {{"pixels", classes.count[k]},
                                                   {"share", total > 0.0 ? sum[k] / total : 0.0},
                                                   {"relmse", n > 0.0 ? sum[k] / n : 0.0}};
    }
    return {{"frames", frames.size()},
            {"relmse", pixels > 0 && !frames.empty()
                           ? total / (double(pixels) * 3.0 * double(frames.size()))
                           : 0.0},
            {"classes", by_class},
            {"top16_share_median", medianOf(top16)},
            {"top1pc_share_median", medianOf(top1pc)},
            {"worst_pixel_per_frame", worst}};
}

json restirErrorMap(session::RenderSession& session, const session::ReferenceKey& key,
                    const ImageF& reference, const std::vector<ModeFrames>& modes, size_t judged) {
    const double exposure = session.renderer().desc().exposure;
    json out = {{"umbra_below", kUmbra}, {"lit_above", kLit}};
    ImageF brute_image;
    auto classes = classifyPixels(session, key, reference, brute_image);
    if (!classes) {
        out["error"] = classes.error();
        return out;
    }
    if (auto e = relMse(brute_image, reference, exposure)) out["brute"] = *e;
    session::ReferenceKey fine_key = key;
    fine_key.spp = key.spp * kFineSpp;
    const session::ReferenceCache cache(session::defaultReferenceCacheDir());
    auto fine = session::referenceImage(session, fine_key, &cache);
    if (fine) {
        out["fine_spp"] = fine_key.spp;
        if (auto e = relMse(reference, fine->image, exposure)) out["reference_noise"] = *e;
        if (auto e = relMse(brute_image, fine->image, exposure)) out["brute_vs_fine"] = *e;
    } else {
        out["fine_error"] = fine.error();
    }
    json pixel_counts = json::object();
    for (size_t k = 0; k < kPixelClasses; ++k)
        pixel_counts[pixelClassName(PixelClass(k))] = classes->count[k];
    out["pixels"] = pixel_counts;
    for (const ModeFrames& m : modes) {
        const size_t n = std::min(judged, m.frames.size());
        const std::vector<ImageF> last(m.frames.end() - ptrdiff_t(n), m.frames.end());
        json mode = errorShares(last, reference, exposure, *classes);
        mode["worst_pixel_per_frame"] =
            errorShares(m.frames, reference, exposure, *classes)["worst_pixel_per_frame"];
        if (fine) {
            std::vector<double> e;
            for (const ImageF& image : last)
                if (auto r = relMse(image, fine->image, exposure)) e.push_back(*r);
            mode["relmse_vs_fine"] = medianOf(e);
            mode["classes_vs_fine"] = errorShares(last, fine->image, exposure, *classes)["classes"];
        }
        out[m.name] = std::move(mode);
    }
    return out;
}

}  // namespace lantern::app
