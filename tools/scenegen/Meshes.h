// Meshes: procedural triangle meshes in metres, Y up, counter-clockwise front faces
// (glTF's convention). Contract: pure functions returning values; no state, safe
// from any thread. Every generator fills positions, normals, tangents and uv0;
// uv1 is a per-face 0..1 layout (for baked maps), colors is empty unless asked.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace lantern::scenegen {

struct MeshData {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec4> tangents;     // xyz along +u, w = sign so B = cross(N, T) * w
    std::vector<glm::vec2> uv0;          // tiled in metres * uv scale
    std::vector<glm::vec2> uv1;          // 0..1 per face or surface
    std::vector<glm::vec4> colors;       // linear RGBA; empty = none
    std::vector<std::uint32_t> indices;  // empty = non-indexed triangle list

    std::size_t vertexCount() const { return positions.size(); }
};

// Building blocks for generators of their own (Architecture.cpp).

struct SurfacePoint {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec2 uv0;
    glm::vec2 uv1;
};

// A (cols+1) x (rows+1) vertex grid over a parametric surface fn(s, t), s and t in
// [0, 1]. The caller orients it so that cross(dP/ds, dP/dt) points along the
// normal, which makes the triangles counter-clockwise seen from the front.
// Triangles that collapse (poles, disk centres) are dropped rather than emitted
// with zero area. Fills positions, normals, uv0, uv1 and indices, not tangents.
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

// Per-vertex tangents from uv0 and normals (replaces any there are).
void computeTangents(MeshData& mesh);

// size: full extents; centred on the origin. uv_scale: texture repeats per metre.
MeshData makeBox(glm::vec3 size, float uv_scale);

// Axis along +Y from y = 0 to y = height, with caps.
MeshData makeCylinder(float radius, float height, int segments, float uv_scale);

// Centred on the origin; poles on the Y axis.
MeshData makeSphere(float radius, int rings, int segments);

// In the XZ plane facing +Y, centred; subdivisions per side; uv_repeat over the whole plane.
MeshData makePlane(glm::vec2 size, int subdivisions, float uv_repeat);

// A vertical quad in the XY plane facing +Z, bottom edge on y = 0; uv0 shows the
// texture uv_repeat times across it, uv1 is 0..1.
MeshData makePanel(glm::vec2 size, glm::vec2 uv_repeat);

// A floor rectangle at y = 0 facing +Y over [lo, hi] in world X and Z; uv0 is the
// world position times uv_scale, so neighbouring rectangles tile seamlessly.
MeshData makeFloorRect(glm::vec2 lo, glm::vec2 hi, glm::ivec2 cells, float uv_scale);

// An open box seen from inside: four walls from y = -depth to 0 around
// [-half_size, half_size] in X and Z, facing the centre, and a floor at -depth.
MeshData makeBasin(glm::vec2 half_size, float depth, float uv_scale);

MeshData translated(MeshData mesh, glm::vec3 offset);

// Adds part's triangles to into; both indexed, with the same attributes present.
// Misuse throws std::logic_error (a generator bug).
void append(MeshData& into, const MeshData& part);

// Expands indices so every triangle has its own three vertices; clears indices.
MeshData deindex(const MeshData& mesh);

// Fills colors from a gradient over the mesh's bounds, for testing COLOR_0.
void paintHeightGradient(MeshData& mesh, glm::vec4 bottom, glm::vec4 top);

}  // namespace lantern::scenegen
