#include "Textures.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include <glm/glm.hpp>

#include "Random.h"

namespace lantern::scenegen {
namespace {

constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;

// A square scalar field with wrap-around addressing: every map is sampled with
// REPEAT, so neighbours across the border are the texels of the opposite side.
class Field {
public:
    explicit Field(int size) : m_size(size), m_values(static_cast<std::size_t>(size * size)) {}

    int size() const { return m_size; }
    float& at(int x, int y) { return m_values[index(x, y)]; }
    float at(int x, int y) const { return m_values[index(x, y)]; }

private:
    std::size_t index(int x, int y) const {
        const int wx = ((x % m_size) + m_size) % m_size;
        const int wy = ((y % m_size) + m_size) % m_size;
        return static_cast<std::size_t>(wy * m_size + wx);
    }

    int m_size;
    std::vector<float> m_values;
};

std::uint8_t toByte(float v) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

float smoothstep(float lo, float hi, float x) {
    const float t = std::clamp((x - lo) / (hi - lo), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// Value noise on a lattice of `period` cells per texture side; the lattice wraps,
// so the noise tiles. u, v in [0, 1).
float valueNoise(float u, float v, int period, std::uint64_t seed) {
    const float x = u * static_cast<float>(period);
    const float y = v * static_cast<float>(period);
    const int x0 = static_cast<int>(std::floor(x));
    const int y0 = static_cast<int>(std::floor(y));
    const float fx = smoothstep(0.0f, 1.0f, x - static_cast<float>(x0));
    const float fy = smoothstep(0.0f, 1.0f, y - static_cast<float>(y0));
    auto lattice = [&](int ix, int iy) {
        return hashUnit(((ix % period) + period) % period, ((iy % period) + period) % period, seed);
    };
    const float top = glm::mix(lattice(x0, y0), lattice(x0 + 1, y0), fx);
    const float bottom = glm::mix(lattice(x0, y0 + 1), lattice(x0 + 1, y0 + 1), fx);
    return glm::mix(top, bottom, fy);
}

// Fractal sum of octaves, normalised to [0, 1).
float fbm(float u, float v, int period, int octaves, std::uint64_t seed) {
    float sum = 0.0f, weight = 0.5f, total = 0.0f;
    for (int o = 0; o < octaves; ++o) {
        sum += weight * valueNoise(u, v, period << o, seed + static_cast<std::uint64_t>(o));
        total += weight;
        weight *= 0.5f;
    }
    return sum / total;
}

Image makeImage(std::string name, int size, int channels) {
    Image image;
    image.name = std::move(name);
    image.width = size;
    image.height = size;
    image.channels = channels;
    image.pixels.resize(static_cast<std::size_t>(size * size * channels));
    return image;
}

void setPixel(Image& image, int x, int y, glm::vec4 value) {
    const auto base = static_cast<std::size_t>((y * image.width + x) * image.channels);
    for (int c = 0; c < image.channels; ++c) {
        image.pixels[base + static_cast<std::size_t>(c)] = toByte(value[c]);
    }
}

// Tangent-space normals from a height field by central differences. Image rows
// run downwards while the tangent frame's +Y points up the image, hence the sign
// of the row term.
Image normalsFromHeight(const Field& height, float strength, std::string name) {
    Image image = makeImage(std::move(name), height.size(), 3);
    for (int y = 0; y < height.size(); ++y) {
        for (int x = 0; x < height.size(); ++x) {
            const float dx = height.at(x + 1, y) - height.at(x - 1, y);
            const float dy = height.at(x, y + 1) - height.at(x, y - 1);
            const glm::vec3 n = glm::normalize(glm::vec3(-dx * strength, dy * strength, 1.0f));
            setPixel(image, x, y, glm::vec4(n * 0.5f + 0.5f, 1.0f));
        }
    }
    return image;
}

// Where a texel falls in a wall of cells (running bond shifts odd rows by half a
// cell): which cell, and how far the texel is from that cell's nearest border.
struct Cell {
    int column = 0;
    int row = 0;
    float edge = 0.0f;  // texels to the nearest border
};

Cell cellAt(int x, int y, int cell_w, int cell_h, bool running_bond) {
    Cell cell;
    cell.row = y / cell_h;
    const int shifted = x + ((running_bond && (cell.row % 2 == 1)) ? cell_w / 2 : 0);
    cell.column = shifted / cell_w;
    const float lx = static_cast<float>(shifted % cell_w) + 0.5f;
    const float ly = static_cast<float>(y % cell_h) + 0.5f;
    cell.edge = std::min(std::min(lx, static_cast<float>(cell_w) - lx),
                         std::min(ly, static_cast<float>(cell_h) - ly));
    return cell;
}

// Stable per-cell random values, wrapped so that the cells that straddle the
// texture border (running bond) agree on both sides.
float cellRandom(const Cell& cell, int columns, std::uint64_t seed, int channel) {
    const int column = ((cell.column % columns) + columns) % columns;
    return hashUnit(column * 16 + channel, cell.row, seed);
}

}  // namespace

MaterialMaps makePavingTiles(std::uint64_t seed, int size) {
    const int tiles = 4;
    const int cell = size / tiles;
    const float grout = static_cast<float>(size) / 128.0f;
    const float bevel = grout * 2.5f;
    MaterialMaps maps;
    maps.base_color = makeImage("paving_basecolor", size, 3);
    maps.metal_rough = makeImage("paving_metalrough", size, 3);
    maps.occlusion = makeImage("paving_occlusion", size, 3);
    Field height(size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float u = static_cast<float>(x) / static_cast<float>(size);
            const float v = static_cast<float>(y) / static_cast<float>(size);
            const Cell c = cellAt(x, y, cell, cell, false);
            const float n = fbm(u, v, 8, 5, seed);
            const float pits = smoothstep(0.72f, 0.8f, fbm(u, v, 32, 2, seed + 17));
            const float tint = 0.82f + 0.3f * cellRandom(c, tiles, seed, 0);
            const float lift = 0.15f * cellRandom(c, tiles, seed, 1);
            const float slab = smoothstep(grout, grout + bevel, c.edge);
            const bool in_grout = c.edge < grout;
            height.at(x, y) = in_grout ? 0.0f : 0.55f + 0.3f * slab + lift + 0.1f * n - 0.1f * pits;
            const glm::vec3 stone = glm::vec3(0.56f, 0.53f, 0.49f) * tint * (0.8f + 0.4f * n);
            const glm::vec3 mortar = glm::vec3(0.27f, 0.25f, 0.23f) * (0.8f + 0.3f * n);
            setPixel(maps.base_color, x, y,
                     glm::vec4(in_grout ? mortar : stone * (1.0f - 0.3f * pits), 1));
            const float rough = in_grout ? 0.95f
                                         : 0.55f + 0.25f * cellRandom(c, tiles, seed, 2) +
                                               0.15f * (n - 0.5f) + 0.2f * pits;
            setPixel(maps.metal_rough, x, y, glm::vec4(1.0f, rough, 0.0f, 1.0f));
            const float ao = (in_grout ? 0.5f : 0.6f + 0.4f * slab) * (0.9f + 0.1f * n);
            setPixel(maps.occlusion, x, y, glm::vec4(ao, ao, ao, 1.0f));
        }
    }
    maps.normal = normalsFromHeight(height, 3.0f, "paving_normal");
    return maps;
}

MaterialMaps makeStoneBlocks(std::uint64_t seed, int size) {
    const int columns = 2;
    const int cell_w = size / columns;
    const int cell_h = size / 4;
    const float mortar_width = static_cast<float>(size) / 96.0f;
    MaterialMaps maps;
    maps.base_color = makeImage("stone_basecolor", size, 3);
    Field height(size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float u = static_cast<float>(x) / static_cast<float>(size);
            const float v = static_cast<float>(y) / static_cast<float>(size);
            const Cell c = cellAt(x, y, cell_w, cell_h, true);
            const float n = fbm(u, v, 4, 6, seed);
            const float chips = fbm(u, v, 16, 3, seed + 31);
            // Hewn edges: the mortar line wanders with noise instead of being ruled.
            const float edge = c.edge - 2.0f * mortar_width * chips;
            const bool in_mortar = edge < mortar_width;
            const float face = smoothstep(mortar_width, mortar_width * 4.0f, edge);
            height.at(x, y) = in_mortar ? 0.1f * n : 0.4f + 0.35f * face + 0.25f * n;
            const float tint = 0.8f + 0.35f * cellRandom(c, columns, seed, 0);
            const glm::vec3 warm(0.63f, 0.56f, 0.46f), cool(0.52f, 0.52f, 0.5f);
            const glm::vec3 stone = glm::mix(warm, cool, cellRandom(c, columns, seed, 1)) * tint;
            const glm::vec3 colour = in_mortar ? glm::vec3(0.33f, 0.31f, 0.28f) : stone;
            setPixel(maps.base_color, x, y, glm::vec4(colour * (0.75f + 0.5f * n), 1.0f));
        }
    }
    maps.normal = normalsFromHeight(height, 2.5f, "stone_normal");
    return maps;
}

MaterialMaps makeWoodPlanks(std::uint64_t seed, int size) {
    const int planks = 4;
    const int plank_w = size / planks;
    MaterialMaps maps;
    maps.base_color = makeImage("wood_basecolor", size, 3);
    maps.metal_rough = makeImage("wood_metalrough", size, 3);
    Field height(size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float u = static_cast<float>(x) / static_cast<float>(size);
            const float v = static_cast<float>(y) / static_cast<float>(size);
            const int plank = x / plank_w;
            const float local = static_cast<float>(x % plank_w) + 0.5f;
            const float edge = std::min(local, static_cast<float>(plank_w) - local);
            const float offset = hashUnit(plank, 0, seed);
            // Grain runs along v: the noise is four times finer across u than along v
            // (still tileable, u * 4 wraps whole lattices), and bends the rings.
            const float warp = 3.0f * fbm(u * 4.0f, v, 2, 4, seed + 5);
            const float rings = local / static_cast<float>(plank_w) * 5.0f + warp + offset * 7.0f;
            const float grain = 0.5f + 0.5f * std::sin(kTwoPi * rings);
            const bool groove = edge < 1.5f;
            height.at(x, y) = groove ? 0.15f : 0.75f + 0.12f * grain;
            const glm::vec3 light(0.58f, 0.4f, 0.23f), dark(0.36f, 0.22f, 0.12f);
            const float tone = 0.85f + 0.3f * hashUnit(plank, 1, seed);
            const glm::vec3 wood = glm::mix(light, dark, grain * grain) * tone;
            setPixel(maps.base_color, x, y, glm::vec4(groove ? wood * 0.45f : wood, 1.0f));
            const float rough = groove ? 0.9f : 0.5f + 0.25f * grain;
            setPixel(maps.metal_rough, x, y, glm::vec4(1.0f, rough, 0.0f, 1.0f));
        }
    }
    maps.normal = normalsFromHeight(height, 2.0f, "wood_normal");
    return maps;
}

MaterialMaps makePlaster(std::uint64_t seed, int size) {
    MaterialMaps maps;
    maps.base_color = makeImage("plaster_basecolor", size, 3);
    Field height(size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float u = static_cast<float>(x) / static_cast<float>(size);
            const float v = static_cast<float>(y) / static_cast<float>(size);
            // Broad trowel swirls, fine sand grain, and patches where the coat has
            // fallen off and the rougher, darker render below shows.
            const float swirl = fbm(u, v, 3, 4, seed);
            const float grain = fbm(u, v, 64, 2, seed + 3);
            const float spall = smoothstep(0.7f, 0.76f, fbm(u, v, 4, 5, seed + 7));
            height.at(x, y) = 0.6f + 0.25f * swirl + 0.08f * grain - 0.4f * spall;
            const glm::vec3 lime(0.78f, 0.74f, 0.66f), render(0.62f, 0.55f, 0.47f);
            const glm::vec3 colour = glm::mix(lime * (0.9f + 0.15f * swirl), render, spall);
            setPixel(maps.base_color, x, y, glm::vec4(colour * (0.93f + 0.1f * grain), 1.0f));
        }
    }
    maps.normal = normalsFromHeight(height, 1.5f, "plaster_normal");
    return maps;
}

MaterialMaps makeHammeredMetal(std::uint64_t seed, int size) {
    const int dimples = 8;
    const int cell = size / dimples;
    MaterialMaps maps;
    maps.base_color = makeImage("metal_basecolor", size, 3);
    maps.metal_rough = makeImage("metal_metalrough", size, 3);
    Field height(size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float u = static_cast<float>(x) / static_cast<float>(size);
            const float v = static_cast<float>(y) / static_cast<float>(size);
            const Cell c = cellAt(x, y, cell, cell, true);
            // Hammer marks: one shallow cup per cell; rust gathers where noise says,
            // and rust is a rough dielectric, so the map spans the metal-rough range.
            const float cup = smoothstep(0.0f, static_cast<float>(cell) * 0.5f, c.edge);
            const float n = fbm(u, v, 8, 4, seed);
            const float rust = smoothstep(0.6f, 0.72f, fbm(u, v, 4, 5, seed + 11));
            height.at(x, y) = 0.5f - 0.2f * cup + 0.1f * n + 0.15f * rust;
            const glm::vec3 steel(0.62f, 0.62f, 0.64f), oxide(0.35f, 0.16f, 0.07f);
            const glm::vec3 colour = glm::mix(steel * (0.85f + 0.2f * n), oxide, rust);
            setPixel(maps.base_color, x, y, glm::vec4(colour, 1.0f));
            const float rough = glm::mix(0.22f + 0.2f * n + 0.1f * cup, 0.85f, rust);
            setPixel(maps.metal_rough, x, y, glm::vec4(1.0f, rough, 1.0f - rust, 1.0f));
        }
    }
    maps.normal = normalsFromHeight(height, 2.0f, "metal_normal");
    return maps;
}

MaterialMaps makePoolTiles(std::uint64_t seed, int size) {
    const int tiles = 8;
    const int cell = size / tiles;
    const float grout = static_cast<float>(size) / 128.0f;
    MaterialMaps maps;
    maps.base_color = makeImage("pool_basecolor", size, 3);
    maps.metal_rough = makeImage("pool_metalrough", size, 3);
    Field height(size);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float u = static_cast<float>(x) / static_cast<float>(size);
            const float v = static_cast<float>(y) / static_cast<float>(size);
            const Cell c = cellAt(x, y, cell, cell, false);
            const bool in_grout = c.edge < grout;
            const float n = fbm(u, v, 8, 3, seed);
            // Glazed tiles in two blues with a few pale ones, so refraction through
            // moving water shows as wobbling grout lines.
            const float pick = cellRandom(c, tiles, seed, 0);
            const glm::vec3 deep(0.1f, 0.32f, 0.4f), light(0.3f, 0.55f, 0.6f), pale(0.75f);
            const glm::vec3 tile = pick < 0.1f ? pale : glm::mix(deep, light, pick);
            const glm::vec3 colour = in_grout ? glm::vec3(0.4f, 0.42f, 0.4f) : tile;
            setPixel(maps.base_color, x, y, glm::vec4(colour * (0.9f + 0.15f * n), 1.0f));
            const float rough = in_grout ? 0.9f : 0.12f + 0.1f * n;
            setPixel(maps.metal_rough, x, y, glm::vec4(1.0f, rough, 0.0f, 1.0f));
            height.at(x, y) = in_grout ? 0.0f : 0.8f + 0.05f * n;
        }
    }
    maps.normal = normalsFromHeight(height, 2.0f, "pool_normal");
    return maps;
}

Image makeLeafLattice(std::uint64_t seed, int size) {
    struct Leaf {
        glm::vec2 centre;
        glm::vec2 axis;  // unit, along the leaf
        float length;
        float shade;
    };
    Rng rng(seed);
    std::vector<Leaf> leaves(static_cast<std::size_t>(size / 3));
    for (Leaf& leaf : leaves) {
        // Braced lists evaluate left to right, so the draws keep their order.
        const float draws[] = {rng.range(0.0f, kTwoPi), rng.range(0.0f, 1.0f),
                               rng.range(0.0f, 1.0f), rng.range(0.05f, 0.1f),
                               rng.range(0.6f, 1.0f)};
        const float extent = static_cast<float>(size);
        leaf = Leaf{glm::vec2(draws[1], draws[2]) * extent,
                    glm::vec2(std::cos(draws[0]), std::sin(draws[0])), draws[3] * extent, draws[4]};
    }
    const float period = static_cast<float>(size) / 4.0f;
    const float slat = static_cast<float>(size) / 40.0f;
    Image image = makeImage("leaf_lattice", size, 4);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const glm::vec2 p(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
            const float a = std::fmod(p.x + p.y, period),
                        b = std::fmod(p.x - p.y + 4 * period, period);
            const float d = std::min(std::min(a, period - a), std::min(b, period - b));
            // Transparent texels keep a leaf-like colour so filtering at the cut-out
            // edge doesn't bleed black.
            glm::vec4 colour(0.12f, 0.2f, 0.08f, 0.0f);
            if (d < slat)
                colour = glm::vec4(glm::vec3(0.4f, 0.3f, 0.2f) * (0.8f + 0.2f * d / slat), 1);
            for (const Leaf& leaf : leaves) {
                glm::vec2 delta = p - leaf.centre;
                const float half = static_cast<float>(size) * 0.5f;
                for (int k = 0; k < 2; ++k) {
                    if (delta[k] > half) delta[k] -= float(size);
                    if (delta[k] < -half) delta[k] += float(size);
                }
                const float along = glm::dot(delta, leaf.axis) / leaf.length;
                const float across = (delta.x * leaf.axis.y - delta.y * leaf.axis.x) / leaf.length;
                const float width = 0.35f * (1.0f - along * along);
                if (along * along >= 1.0f || std::fabs(across) >= width) continue;
                const float rib = std::fabs(across) < 0.04f ? 0.75f : 1.0f;
                colour = glm::vec4(glm::vec3(0.2f, 0.42f, 0.12f) * leaf.shade * rib, 1.0f);
            }
            setPixel(image, x, y, colour);
        }
    }
    return image;
}

Image makeEdgeOcclusion(std::uint64_t seed, int size) {
    Image image = makeImage("wall_occlusion", size, 3);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const float u = (static_cast<float>(x) + 0.5f) / static_cast<float>(size);
            const float v = (static_cast<float>(y) + 0.5f) / static_cast<float>(size);
            const float edge = std::min(std::min(u, 1.0f - u), std::min(v, 1.0f - v));
            const float grime = fbm(u, v, 4, 3, seed);
            const float ao =
                (0.45f + 0.55f * smoothstep(0.0f, 0.22f, edge)) * (0.92f + 0.08f * grime);
            setPixel(image, x, y, glm::vec4(ao, ao, ao, 1.0f));
        }
    }
    return image;
}

}  // namespace lantern::scenegen
