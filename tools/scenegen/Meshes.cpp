#include "Meshes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lantern::scenegen {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

struct SurfacePoint {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec2 uv0;
    glm::vec2 uv1;
};

// A (cols+1) x (rows+1) vertex grid over a parametric surface. The caller orients
// it so that cross(dP/ds, dP/dt) points along the normal, which makes the
// triangles below counter-clockwise seen from the front. Triangles that collapse
// (poles, disk centres) are dropped rather than emitted with zero area.
template <typename Fn>
void addSurface(MeshData& mesh, int cols, int rows, Fn&& fn) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    for (int j = 0; j <= rows; ++j) {
        for (int i = 0; i <= cols; ++i) {
            const SurfacePoint p = fn(static_cast<float>(i) / static_cast<float>(cols),
                                      static_cast<float>(j) / static_cast<float>(rows));
            mesh.positions.push_back(p.position);
            mesh.normals.push_back(glm::normalize(p.normal));
            mesh.uv0.push_back(p.uv0);
            mesh.uv1.push_back(p.uv1);
        }
    }
    const auto stride = static_cast<std::uint32_t>(cols + 1);
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        const glm::vec3 e1 = mesh.positions[b] - mesh.positions[a];
        const glm::vec3 e2 = mesh.positions[c] - mesh.positions[a];
        if (glm::length(glm::cross(e1, e2)) < 1e-9f) return;
        mesh.indices.insert(mesh.indices.end(), {a, b, c});
    };
    for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(rows); ++j) {
        for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(cols); ++i) {
            const std::uint32_t a = base + j * stride + i;
            emit(a, a + 1, a + stride + 1);
            emit(a, a + stride + 1, a + stride);
        }
    }
}

// Any unit vector perpendicular to n, for vertices whose uv gives no direction.
glm::vec3 anyPerpendicular(glm::vec3 n) {
    const glm::vec3 axis = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    return glm::normalize(glm::cross(axis, n));
}

// Per-vertex tangents from uv0 (Lengyel's method). The bitangent glTF derives,
// cross(N, T) * w, must point toward decreasing v (image up, since glTF's uv
// origin is the top-left corner), which fixes the sign of w.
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

MeshData makeArch(float inner_radius, float outer_radius, float depth, float leg_height,
                  int segments, float uv_scale) {
    MeshData mesh;
    const float half_depth = depth * 0.5f;
    auto ring = [&](float theta, float r, float z, glm::vec3 n, glm::vec2 uv1) {
        const glm::vec3 dir(std::cos(theta), std::sin(theta), 0.0f);
        const glm::vec3 p = dir * r + glm::vec3(0.0f, leg_height, z);
        const bool curved = n.z == 0.0f;
        const glm::vec2 uv0 = curved ? glm::vec2(theta * r, z) : glm::vec2(p.x, -p.y);
        return SurfacePoint{p, curved ? dir * n.x : n, uv0 * uv_scale, uv1};
    };
    // s runs the half circle from +X over the top to -X; t is chosen per face so
    // that cross(dP/ds, dP/dt) faces outward.
    addSurface(mesh, segments, 1, [&](float s, float t) {
        return ring(kPi * s, outer_radius, -half_depth + depth * t, glm::vec3(1, 0, 0), {s, t});
    });
    addSurface(mesh, segments, 1, [&](float s, float t) {
        return ring(kPi * s, inner_radius, half_depth - depth * t, glm::vec3(-1, 0, 0), {s, t});
    });
    addSurface(mesh, segments, 1, [&](float s, float t) {
        const float r = outer_radius + (inner_radius - outer_radius) * t;
        return ring(kPi * s, r, half_depth, glm::vec3(0, 0, 1), {s, t});
    });
    addSurface(mesh, segments, 1, [&](float s, float t) {
        const float r = inner_radius + (outer_radius - inner_radius) * t;
        return ring(kPi * s, r, -half_depth, glm::vec3(0, 0, -1), {s, t});
    });
    // The ring's open ends rest on topless legs: together one closed surface.
    const float leg_width = outer_radius - inner_radius;
    const float leg_x = (inner_radius + outer_radius) * 0.5f;
    for (float side : {-1.0f, 1.0f}) {
        addBoxFaces(mesh, glm::vec3(leg_width, leg_height, depth),
                    glm::vec3(side * leg_x, leg_height * 0.5f, 0.0f), false, uv_scale);
    }
    computeTangents(mesh);
    return mesh;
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
