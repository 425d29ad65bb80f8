#include "Meshes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace lantern::scenegen {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Any unit vector perpendicular to n, for vertices whose uv gives no direction.
glm::vec3 anyPerpendicular(glm::vec3 n) {
    const glm::vec3 axis = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    return glm::normalize(glm::cross(axis, n));
}

}  // namespace

// Lengyel's method. The bitangent glTF derives, cross(N, T) * w, must point toward
// decreasing v (image up, since glTF's uv origin is the top-left corner), which
// fixes the sign of w.
void computeTangents(MeshData& mesh) {
    const std::size_t count = mesh.positions.size();
    std::vector<glm::vec3> tan_u(count, glm::vec3(0.0f));
    std::vector<glm::vec3> tan_v(count, glm::vec3(0.0f));
    auto corner = [&](std::size_t k) {
        return mesh.indices.empty() ? static_cast<std::uint32_t>(k) : mesh.indices[k];
    };
    const std::size_t corners = mesh.indices.empty() ? count : mesh.indices.size();
    for (std::size_t k = 0; k + 2 < corners; k += 3) {
        const std::uint32_t a = corner(k), b = corner(k + 1), c = corner(k + 2);
        const glm::vec3 e1 = mesh.positions[b] - mesh.positions[a];
        const glm::vec3 e2 = mesh.positions[c] - mesh.positions[a];
        const glm::vec2 d1 = mesh.uv0[b] - mesh.uv0[a];
        const glm::vec2 d2 = mesh.uv0[c] - mesh.uv0[a];
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (std::fabs(det) < 1e-12f) continue;
        const glm::vec3 du = (e1 * d2.y - e2 * d1.y) / det;
        const glm::vec3 dv = (e2 * d1.x - e1 * d2.x) / det;
        for (std::uint32_t v : {a, b, c}) {
            tan_u[v] += du;
            tan_v[v] += dv;
        }
    }
    mesh.tangents.resize(count);
    for (std::size_t v = 0; v < count; ++v) {
        const glm::vec3 n = mesh.normals[v];
        glm::vec3 t = tan_u[v] - n * glm::dot(n, tan_u[v]);
        t = glm::length(t) > 1e-8f ? glm::normalize(t) : anyPerpendicular(n);
        const float w = glm::dot(glm::cross(n, t), -tan_v[v]) < 0.0f ? -1.0f : 1.0f;
        mesh.tangents[v] = glm::vec4(t, w);
    }
}

namespace {

// A flat rectangle from origin spanned by edge_u and edge_v; faces cross(edge_u, edge_v).
void addQuad(MeshData& mesh, glm::vec3 origin, glm::vec3 edge_u, glm::vec3 edge_v, float uv_scale) {
    const glm::vec3 normal = glm::normalize(glm::cross(edge_u, edge_v));
    const float len_u = glm::length(edge_u);
    const float len_v = glm::length(edge_v);
    addSurface(mesh, 1, 1, [&](float s, float t) {
        return SurfacePoint{origin + edge_u * s + edge_v * t, normal,
                            glm::vec2(s * len_u, (1.0f - t) * len_v) * uv_scale,
                            glm::vec2(s, 1.0f - t)};
    });
}

// Sides keep +Y as the texture's up; cross(edge_u, edge_v) is the outward normal.
// Without its top, a box can stand under another surface and still close it.
void addBoxFaces(MeshData& mesh, glm::vec3 size, glm::vec3 centre, bool top, float uv_scale) {
    const glm::vec3 h = size * 0.5f;
    const glm::vec3 x(size.x, 0, 0), y(0, size.y, 0), z(0, 0, size.z);
    addQuad(mesh, centre + glm::vec3(h.x, -h.y, h.z), -z, y, uv_scale);
    addQuad(mesh, centre + glm::vec3(-h.x, -h.y, -h.z), z, y, uv_scale);
    addQuad(mesh, centre + glm::vec3(-h.x, -h.y, h.z), x, y, uv_scale);
    addQuad(mesh, centre + glm::vec3(h.x, -h.y, -h.z), -x, y, uv_scale);
    if (top) addQuad(mesh, centre + glm::vec3(-h.x, h.y, h.z), x, -z, uv_scale);
    addQuad(mesh, centre + glm::vec3(-h.x, -h.y, -h.z), x, z, uv_scale);
}

// A disk of radius r at height y, facing +Y or -Y, as a surface whose inner ring
// collapses onto the centre.
void addDisk(MeshData& mesh, float radius, float y, bool up, int segments, float uv_scale) {
    const glm::vec3 normal(0.0f, up ? 1.0f : -1.0f, 0.0f);
    addSurface(mesh, segments, 1, [&](float s, float t) {
        const float theta = 2.0f * kPi * s;
        const float r = radius * (up ? 1.0f - t : t);
        const glm::vec3 p(r * std::sin(theta), y, r * std::cos(theta));
        const glm::vec2 planar(p.x, p.z);
        return SurfacePoint{p, normal, planar * uv_scale,
                            planar / (2.0f * radius) + glm::vec2(0.5f)};
    });
}

}  // namespace

MeshData makeBox(glm::vec3 size, float uv_scale) {
    MeshData mesh;
    addBoxFaces(mesh, size, glm::vec3(0.0f), true, uv_scale);
    computeTangents(mesh);
    return mesh;
}

MeshData makeCylinder(float radius, float height, int segments, float uv_scale) {
    MeshData mesh;
    // Whole repeats around, so the texture meets itself at the seam.
    const float repeats = std::max(1.0f, std::round(2.0f * kPi * radius * uv_scale));
    addSurface(mesh, segments, 1, [&](float s, float t) {
        const float theta = 2.0f * kPi * s;
        const glm::vec3 dir(std::sin(theta), 0.0f, std::cos(theta));
        return SurfacePoint{dir * radius + glm::vec3(0, height * t, 0), dir,
                            glm::vec2(s * repeats, (1.0f - t) * height * uv_scale),
                            glm::vec2(s, 1.0f - t)};
    });
    addDisk(mesh, radius, height, true, segments, uv_scale);
    addDisk(mesh, radius, 0.0f, false, segments, uv_scale);
    computeTangents(mesh);
    return mesh;
}

MeshData makeSphere(float radius, int rings, int segments) {
    MeshData mesh;
    addSurface(mesh, segments, rings, [&](float s, float t) {
        const float theta = 2.0f * kPi * s;
        const float phi = kPi * (t - 0.5f);
        // Exact zeros at the poles so their triangles are exactly degenerate.
        const float cos_phi = (t == 0.0f || t == 1.0f) ? 0.0f : std::cos(phi);
        const float sin_phi = t == 0.0f ? -1.0f : (t == 1.0f ? 1.0f : std::sin(phi));
        const glm::vec3 dir(cos_phi * std::sin(theta), sin_phi, cos_phi * std::cos(theta));
        const glm::vec2 uv(s, 1.0f - t);
        return SurfacePoint{dir * radius, dir, uv, uv};
    });
    computeTangents(mesh);
    return mesh;
}

MeshData makePlane(glm::vec2 size, int subdivisions, float uv_repeat) {
    MeshData mesh;
    addSurface(mesh, subdivisions, subdivisions, [&](float s, float t) {
        const glm::vec3 p(size.x * (s - 0.5f), 0.0f, size.y * (0.5f - t));
        const glm::vec2 uv(s, 1.0f - t);
        return SurfacePoint{p, glm::vec3(0, 1, 0), uv * uv_repeat, uv};
    });
    computeTangents(mesh);
    return mesh;
}

MeshData makePanel(glm::vec2 size, glm::vec2 uv_repeat) {
    MeshData mesh;
    addQuad(mesh, glm::vec3(-size.x * 0.5f, 0.0f, 0.0f), glm::vec3(size.x, 0, 0),
            glm::vec3(0, size.y, 0), 1.0f);
    // addQuad tiles uv0 by metres; a panel repeats its texture a set number of times.
    for (std::size_t v = 0; v < mesh.uv0.size(); ++v) mesh.uv0[v] = mesh.uv1[v] * uv_repeat;
    computeTangents(mesh);
    return mesh;
}

MeshData makeFloorRect(glm::vec2 lo, glm::vec2 hi, glm::ivec2 cells, float uv_scale) {
    MeshData mesh;
    // s runs along +X and t along -Z, so cross(dP/ds, dP/dt) points up.
    addSurface(mesh, cells.x, cells.y, [&](float s, float t) {
        const glm::vec3 p(glm::mix(lo.x, hi.x, s), 0.0f, glm::mix(hi.y, lo.y, t));
        return SurfacePoint{p, glm::vec3(0, 1, 0), glm::vec2(p.x, p.z) * uv_scale,
                            glm::vec2(s, 1.0f - t)};
    });
    computeTangents(mesh);
    return mesh;
}

MeshData makeBasin(glm::vec2 half_size, float depth, float uv_scale) {
    MeshData mesh;
    const glm::vec3 h(half_size.x, 0.0f, half_size.y);
    const glm::vec3 x(2.0f * h.x, 0, 0), z(0, 0, 2.0f * h.z), y(0, depth, 0);
    // Four walls seen from inside (the normals point at the pool's centre), then
    // the floor; each wall's texture keeps +Y up.
    addQuad(mesh, glm::vec3(-h.x, -depth, -h.z), x, y, uv_scale);
    addQuad(mesh, glm::vec3(h.x, -depth, h.z), -x, y, uv_scale);
    addQuad(mesh, glm::vec3(-h.x, -depth, h.z), -z, y, uv_scale);
    addQuad(mesh, glm::vec3(h.x, -depth, -h.z), z, y, uv_scale);
    addQuad(mesh, glm::vec3(-h.x, -depth, h.z), x, -z, uv_scale);
    computeTangents(mesh);
    return mesh;
}

MeshData translated(MeshData mesh, glm::vec3 offset) {
    for (glm::vec3& p : mesh.positions) p += offset;
    return mesh;
}

void append(MeshData& into, const MeshData& part) {
    if (part.indices.empty() || (!into.positions.empty() && into.indices.empty())) {
        throw std::logic_error("scenegen: append() joins indexed meshes only");
    }
    const auto base = static_cast<std::uint32_t>(into.positions.size());
    auto join = [&](auto& to, const auto& from) {
        if (!into.positions.empty() && to.empty() != from.empty()) {
            throw std::logic_error("scenegen: append() needs the same attributes");
        }
        to.insert(to.end(), from.begin(), from.end());
    };
    join(into.normals, part.normals);
    join(into.tangents, part.tangents);
    join(into.uv0, part.uv0);
    join(into.uv1, part.uv1);
    join(into.colors, part.colors);
    into.positions.insert(into.positions.end(), part.positions.begin(), part.positions.end());
    for (std::uint32_t i : part.indices) into.indices.push_back(base + i);
}

MeshData deindex(const MeshData& mesh) {
    MeshData out;
    auto copy = [](auto& to, const auto& from, std::uint32_t i) {
        if (!from.empty()) to.push_back(from[i]);
    };
    for (std::uint32_t i : mesh.indices) {
        copy(out.positions, mesh.positions, i);
        copy(out.normals, mesh.normals, i);
        copy(out.tangents, mesh.tangents, i);
        copy(out.uv0, mesh.uv0, i);
        copy(out.uv1, mesh.uv1, i);
        copy(out.colors, mesh.colors, i);
    }
    return out;
}

void paintHeightGradient(MeshData& mesh, glm::vec4 bottom, glm::vec4 top) {
    float lo = mesh.positions.front().y, hi = lo;
    for (const glm::vec3& p : mesh.positions) {
        lo = std::min(lo, p.y);
        hi = std::max(hi, p.y);
    }
    const float span = std::max(hi - lo, 1e-6f);
    mesh.colors.clear();
    for (const glm::vec3& p : mesh.positions) {
        mesh.colors.push_back(glm::mix(bottom, top, (p.y - lo) / span));
    }
}

}  // namespace lantern::scenegen
