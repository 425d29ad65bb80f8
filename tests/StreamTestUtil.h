// Synthetic views for the stream tests (EncoderPool, StreamFloor): what a rendered or
// photographed frame looks like to JPEG, cheaply made and reproducible from a phase.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace lantern::test {

// Tight RGBA8 rows. Smooth sky and ground gradients, soft blobs and hills (the bulk of
// a lit scene), a few hard edges, and sensor-like grain of +-`grain`/2; `phase` shifts
// the content like a camera pan, so consecutive phases look like consecutive frames.
inline std::vector<uint8_t> photoLikeFrame(uint32_t width, uint32_t height, uint32_t phase,
                                           int grain = 6) {
    std::vector<uint8_t> pixels(size_t{width} * height * 4);
    uint32_t noise = 2463534242u + phase * 7919u;
    const double shift = double(phase) * 3.0;
    for (uint32_t y = 0; y < height; ++y) {
        const double v = double(y) / height;
        for (uint32_t x = 0; x < width; ++x) {
            const double u = (double(x) + shift) / width;
            const double horizon = 0.55 + 0.08 * std::sin(u * 9.0) + 0.04 * std::sin(u * 23.0);
            double r, g, b;
            if (v < horizon) {  // sky: blue to pale, a soft sun
                const double sun =
                    std::exp(-((u - 0.7) * (u - 0.7) + (v - 0.2) * (v - 0.2)) * 60.0);
                r = 90 + 120 * v + 150 * sun;
                g = 140 + 90 * v + 130 * sun;
                b = 220 - 40 * v + 60 * sun;
            } else {  // ground: green-brown with soft shading and a few stones
                const double shade = 0.6 + 0.4 * std::sin(u * 31.0 + v * 17.0);
                r = 70 + 50 * shade;
                g = 90 + 60 * shade;
                b = 40 + 20 * shade;
                const double cx = std::fmod(u * 8.0, 1.0) - 0.5, cy = (v - 0.8) * 6.0;
                if (cx * cx + cy * cy < 0.05) r = g = b = 150 + 60 * cy;  // hard-edged stone
            }
            noise ^= noise << 13;
            noise ^= noise >> 17;
            noise ^= noise << 5;
            const double n = grain > 0 ? double(int(noise % uint32_t(grain + 1)) - grain / 2) : 0.0;
            uint8_t* p = &pixels[(size_t{y} * width + x) * 4];
            p[0] = uint8_t(std::clamp(r + n, 0.0, 255.0));
            p[1] = uint8_t(std::clamp(g + n, 0.0, 255.0));
            p[2] = uint8_t(std::clamp(b + n, 0.0, 255.0));
            p[3] = 255;
        }
    }
    return pixels;
}

// PSNR in dB of two tight RGBA8 images over RGB.
inline double psnrRgb(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    double sum = 0.0;
    size_t count = 0;
    for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
        if (i % 4 == 3) continue;
        const double d = double(a[i]) - double(b[i]);
        sum += d * d;
        ++count;
    }
    const double mse = count ? sum / double(count) : 0.0;
    return mse == 0.0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace lantern::test
