#include "render/AliasTable.h"

#include <algorithm>

namespace lantern::render {

float lightPower(const gpu::LightGpu& light) {
    const glm::vec3 c{light.color_intensity};
    const float lum = 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b;
    return std::max(lum * light.color_intensity.w, 0.0f);
}

// Vose: scale weights to mean 1, pair each under-full bucket with an over-full one that
// tops it up. Sums in double so 500 lights of very different power stay exact enough.
float buildAliasTable(std::span<const float> weights, std::vector<gpu::AliasEntryGpu>& out) {
    const size_t n = weights.size();
    out.assign(n, gpu::AliasEntryGpu{1.0f, 0u, 0.0f, 0u});
    double total = 0.0;
    for (float w : weights) total += std::max(w, 0.0f);
    if (n == 0 || total <= 0.0) return 0.0f;
    thread_local std::vector<double> scaled;
    thread_local std::vector<uint32_t> small, large;
    scaled.resize(n);
    small.clear();
    large.clear();
    for (size_t i = 0; i < n; ++i) {
        const double w = std::max(weights[i], 0.0f);
        out[i].pdf = float(w / total);
        out[i].alias = uint32_t(i);
        scaled[i] = w * double(n) / total;
        (scaled[i] < 1.0 ? small : large).push_back(uint32_t(i));
    }
    while (!small.empty() && !large.empty()) {
        const uint32_t s = small.back();
        small.pop_back();
        const uint32_t l = large.back();
        out[s].prob = float(scaled[s]);
        out[s].alias = l;
        scaled[l] -= 1.0 - scaled[s];
        if (scaled[l] < 1.0) {
            large.pop_back();
            small.push_back(l);
        }
    }
    // Left-overs are 1 up to rounding: they keep themselves.
    for (uint32_t i : small) out[i].prob = 1.0f;
    for (uint32_t i : large) out[i].prob = 1.0f;
    return float(total);
}

uint32_t sampleAliasTable(std::span<const gpu::AliasEntryGpu> table, float u_index, float u_keep) {
    const uint32_t n = uint32_t(table.size());
    const uint32_t i = std::min(uint32_t(u_index * float(n)), n - 1);
    return u_keep < table[i].prob ? i : table[i].alias;
}

}  // namespace lantern::render
