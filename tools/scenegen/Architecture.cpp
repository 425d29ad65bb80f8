#include "Architecture.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

namespace lantern::scenegen {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// One smooth piece of a lathe profile: (radius, y) as t runs 0..1. A profile runs
// from the bottom centre, up the outside, to the top centre; that direction makes
// every normal face outward. Corners between pieces stay sharp (their vertices are
// not shared).
struct ProfilePiece {
    std::function<glm::vec2(float)> at;
    int rows = 1;
    float flutes = 0.0f;  // depth of the flutes as a share of the radius; 0 = none
    bool flat = false;    // a horizontal ring: planar uvs instead of wrapped ones
};

struct Lathe {
    int segments = 64;
    int flute_count = 16;
    float uv_scale = 1.0f;
};

glm::vec3 lathePoint(const Lathe& lathe, const ProfilePiece& piece, float s, float t) {
    const glm::vec2 rp = piece.at(std::clamp(t, 0.0f, 1.0f));
    const float theta = 2.0f * kPi * s;
    float radius = rp.x;
    if (piece.flutes > 0.0f) {
        // Concave channels that die away just before the ends of the shaft.
        const float fade = std::clamp(std::min(t, 1.0f - t) / 0.04f, 0.0f, 1.0f);
        const float channel = 0.5f - 0.5f * std::cos(theta * static_cast<float>(lathe.flute_count));
        radius *= 1.0f - piece.flutes * fade * (1.0f - channel * channel);
    }
    return glm::vec3(radius * std::sin(theta), rp.y, radius * std::cos(theta));
}

// Normals by central differences of the surface itself, so flutes and curves shade
// as they are cut; on the axis (a disk's centre) the ring next to it decides.
glm::vec3 latheNormal(const Lathe& lathe, const ProfilePiece& piece, float s, float t) {
    constexpr float kStep = 1e-3f;
    for (float nudge : {0.0f, 0.02f}) {
        const float tt = t < 0.5f ? t + nudge : t - nudge;
        const glm::vec3 ds =
            lathePoint(lathe, piece, s + kStep, tt) - lathePoint(lathe, piece, s - kStep, tt);
        const glm::vec3 dt = lathePoint(lathe, piece, s, std::min(tt + kStep, 1.0f)) -
                             lathePoint(lathe, piece, s, std::max(tt - kStep, 0.0f));
        const glm::vec3 n = glm::cross(ds, dt);
        if (glm::length(n) > 1e-10f) return n;
    }
    return glm::vec3(0.0f, 1.0f, 0.0f);
}

MeshData makeLathe(const Lathe& lathe, const std::vector<ProfilePiece>& pieces) {
    MeshData mesh;
    float max_radius = 0.0f;
    for (const ProfilePiece& piece : pieces) max_radius = std::max(max_radius, piece.at(0.0f).x);
    // Whole repeats around, so the texture meets itself at the seam.
    const float repeats = std::max(1.0f, std::round(2.0f * kPi * max_radius * lathe.uv_scale));
    for (std::size_t k = 0; k < pieces.size(); ++k) {
        const ProfilePiece& piece = pieces[k];
        addSurface(mesh, lathe.segments, piece.rows, [&](float s, float t) {
            const glm::vec3 p = lathePoint(lathe, piece, s, t);
            const glm::vec2 uv0 = piece.flat ? glm::vec2(p.x, p.z) * lathe.uv_scale
                                             : glm::vec2(s * repeats, -p.y * lathe.uv_scale);
            const float band = (static_cast<float>(k) + t) / static_cast<float>(pieces.size());
            return SurfacePoint{p, latheNormal(lathe, piece, s, t), uv0, glm::vec2(s, 1.0f - band)};
        });
    }
    computeTangents(mesh);
    return mesh;
}

ProfilePiece line(glm::vec2 from, glm::vec2 to, int rows = 1) {
    return ProfilePiece{[=](float t) { return glm::mix(from, to, t); }, rows, 0.0f, from.y == to.y};
}

// Half a torus seen in profile: from its bottom point round the outside to its top.
ProfilePiece roll(glm::vec2 bottom, float tube, int rows) {
    return ProfilePiece{[=](float t) {
                            const float phi = kPi * (t - 0.5f);
                            return glm::vec2(bottom.x + tube * std::cos(phi),
                                             bottom.y + tube + tube * std::sin(phi));
                        },
                        rows};
}

MeshData addBoxAt(MeshData into, glm::vec3 size, glm::vec3 centre) {
    MeshData box = makeBox(size, 1.0f);
    box.uv0.clear();
    box.uv1.clear();
    box.tangents.clear();
    append(into, translated(std::move(box), centre));
    return into;
}

// A box's top (+Y) and end (+-X) faces, each with its own four vertices.
void appendTopAndEnds(MeshData& mesh, glm::vec3 half, float uv_scale) {
    const MeshData box = makeBox(half * 2.0f, uv_scale);
    for (std::size_t i = 0; i < box.indices.size(); i += 6) {
        const glm::vec3 n = box.normals[box.indices[i]];
        if (n.y < 0.5f && std::fabs(n.x) < 0.5f) continue;
        const auto base = static_cast<std::uint32_t>(mesh.positions.size());
        for (std::uint32_t k = 0; k < 6; ++k) {
            const std::uint32_t v = box.indices[i + k];
            mesh.positions.push_back(box.positions[v]);
            mesh.normals.push_back(box.normals[v]);
            mesh.uv0.push_back(box.uv0[v]);
            mesh.uv1.push_back(box.uv1[v]);
            mesh.indices.push_back(base + k);
        }
    }
}

}  // namespace

MeshData makeColumn(float radius, float half_height, Detail detail, float uv_scale) {
    const float r = radius, top = 2.0f * half_height;
    const float plinth = 0.14f, tube = 0.05f, ring = 0.025f;
    const float rc = r - tube;  // the base torus reaches r exactly
    const float shaft_base = 0.8f * r, shaft_top = 0.72f * r;
    const float neck = top - 0.5f, abacus = top - 0.2f;
    const float echinus = 0.96f * r;
    const int a = detail.along;
    std::vector<ProfilePiece> pieces = {
        line({0.0f, 0.0f}, {r, 0.0f}),
        line({r, 0.0f}, {r, plinth}),
        line({r, plinth}, {rc, plinth}),
        roll({rc, plinth}, tube, 6 * a),
        line({rc, plinth + 2.0f * tube}, {shaft_base, plinth + 2.0f * tube}),
        // Entasis: the shaft narrows faster towards the top, as Greek columns do.
        ProfilePiece{[=](float t) {
                         return glm::vec2(shaft_base - (shaft_base - shaft_top) * t * t,
                                          glm::mix(plinth + 2.0f * tube, neck, t));
                     },
                     10 * a, 0.06f},
        roll({shaft_top, neck}, ring, 4 * a),
        // The capital's cushion: out first, then up.
        ProfilePiece{[=](float t) {
                         const float q = 0.5f * kPi * t;
                         return glm::vec2(shaft_top + (echinus - shaft_top) * std::sin(q),
                                          glm::mix(neck + 2.0f * ring, abacus, 1.0f - std::cos(q)));
                     },
                     6 * a},
        line({echinus, abacus}, {r, abacus}),
        line({r, abacus}, {r, top}),
        line({r, top}, {0.0f, top}),
    };
    const Lathe lathe{64 * detail.around, 16, uv_scale};
    return translated(makeLathe(lathe, pieces), glm::vec3(0.0f, -half_height, 0.0f));
}

MeshData makePost(float radius, float height, Detail detail, float uv_scale) {
    const float r = radius, pole = 0.5f * radius;
    const float foot = 0.1f, flare = 0.35f, collar = height - 0.35f, finial = 0.12f;
    const int a = detail.along;
    std::vector<ProfilePiece> pieces = {
        line({0.0f, 0.0f}, {r, 0.0f}),
        line({r, 0.0f}, {r, foot}),
        // A concave flare from the foot into the pole.
        ProfilePiece{[=](float t) {
                         const float q = 0.5f * kPi * t;
                         return glm::vec2(pole + (r - pole) * (1.0f - std::sin(q)),
                                          foot + (flare - foot) * (1.0f - std::cos(q)));
                     },
                     4 * a},
        line({pole, flare}, {pole, collar}, 2),
        roll({pole, collar}, 0.4f * pole, 3 * a),
        line({pole, collar + 0.8f * pole}, {pole, height - finial}),
        line({pole, height - finial}, {1.4f * pole, height - finial}),
        line({1.4f * pole, height - finial}, {0.0f, height}, 2),
    };
    const Lathe lathe{16 * detail.around, 0, uv_scale};
    return makeLathe(lathe, pieces);
}

MeshData makeArchedLintel(glm::vec3 half, float opening_half, float rise, Detail detail,
                          float uv_scale) {
    // A circular segment through (+-opening_half, -half.y) with its crown `rise` higher.
    const float c = opening_half;
    const float radius = (c * c + rise * rise) / (2.0f * rise);
    const float centre_y = -half.y + rise - radius;
    const int segments = 16 * detail.around;
    // The underside as x runs -half.x..half.x: flat on the piers, curved between.
    auto underside = [&](float x) {
        if (std::fabs(x) >= c) return -half.y;
        return centre_y + std::sqrt(radius * radius - x * x);
    };
    MeshData mesh;
    const float spans[4] = {-half.x, -c, c, half.x};
    for (int part = 0; part < 3; ++part) {
        const bool curved = part == 1;
        const float x0 = spans[part], x1 = spans[part + 1];
        const int cols = curved ? segments : 1;
        auto x_at = [=](float s) { return glm::mix(x0, x1, s); };
        // Front (+Z) and back (-Z) faces: a column of quads from the underside to the top.
        for (float side : {1.0f, -1.0f}) {
            addSurface(mesh, cols, 1, [&](float s, float t) {
                const float x = side > 0 ? x_at(s) : x_at(1.0f - s);
                const glm::vec3 p(x, glm::mix(underside(x), half.y, t), side * half.z);
                return SurfacePoint{
                    p, glm::vec3(0, 0, side), glm::vec2(side * p.x, -p.y) * uv_scale,
                    glm::vec2(0.5f + 0.5f * side * p.x / half.x, 0.5f - 0.5f * p.y / half.y)};
            });
        }
        // The underside, facing down on the flat parts and towards the arch's centre
        // under the curve.
        addSurface(mesh, cols, 1, [&](float s, float t) {
            const float x = x_at(s);
            const glm::vec3 p(x, underside(x), glm::mix(-half.z, half.z, t));
            const glm::vec3 n =
                curved ? glm::vec3(-x, centre_y - p.y, 0.0f) : glm::vec3(0.0f, -1.0f, 0.0f);
            return SurfacePoint{p, n, glm::vec2(p.x, p.z) * uv_scale, glm::vec2(s, t)};
        });
    }
    // Top and end faces are plain rectangles: borrow a box's.
    appendTopAndEnds(mesh, half, uv_scale);
    computeTangents(mesh);
    return mesh;
}

LanternParts makeLanternParts(float size) {
    const float w = 0.12f * size;
    const float bar = 0.012f * size, strap = 0.03f * size, cap = 0.025f * size;
    const float glass = 0.16f * size, plate = 0.023f * size;
    LanternParts parts;
    MeshData frame;
    frame = addBoxAt(std::move(frame), {0.6f * w, bar, bar}, {0, -0.5f * bar, 0});
    for (float side : {-1.0f, 1.0f}) {
        frame = addBoxAt(std::move(frame), {0.7f * bar, strap, 0.7f * bar},
                         {side * 0.3f * w - side * 0.35f * bar, -bar - 0.5f * strap, 0});
    }
    const float cap_top = -bar - strap;
    frame = addBoxAt(std::move(frame), {w, cap, w}, {0, cap_top - 0.5f * cap, 0});
    const float glass_top = cap_top - cap;
    const float glass_mid = glass_top - 0.5f * glass;
    for (float sx : {-1.0f, 1.0f}) {
        for (float sz : {-1.0f, 1.0f}) {
            frame = addBoxAt(std::move(frame), {0.9f * bar, glass, 0.9f * bar},
                             {sx * 0.45f * w, glass_mid, sz * 0.45f * w});
        }
    }
    frame = addBoxAt(std::move(frame), {w, plate, w}, {0, glass_top - glass - 0.5f * plate, 0});
    parts.frame = std::move(frame);
    parts.glass = addBoxAt(MeshData{}, {0.9f * w, glass, 0.9f * w}, {0, glass_mid, 0});
    MeshData glow = makeSphere(0.22f * w, 8, 16);
    glow.uv0.clear();
    glow.uv1.clear();
    glow.tangents.clear();
    parts.glow = translated(std::move(glow), {0, glass_mid, 0});
    parts.height = bar + strap + cap + glass + plate;
    return parts;
}

}  // namespace lantern::scenegen
