// Tangents: generated shading frames for primitives that lack NORMAL/TANGENT.
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

#include "scene/GltfInternal.h"

namespace lantern::gltf {
namespace {

constexpr float kTinyLength = 1e-20f;

bool usable(float length) {
    return std::isfinite(length) && length > kTinyLength;
}

glm::vec2 uvOf(const Vertex& vertex, uint32_t uv_set) {
    return uv_set == 1 ? vertex.uv1 : vertex.uv0;
}

// Per-triangle texture-space derivatives summed into each of its vertices.
struct TangentSums {
    std::vector<glm::vec3> dp_du;
    std::vector<glm::vec3> dp_dv;
};

TangentSums sumTriangleDerivatives(const std::vector<Vertex>& vertices,
                                   const std::vector<uint32_t>& indices, uint32_t uv_set) {
    TangentSums sums{std::vector<glm::vec3>(vertices.size(), glm::vec3(0.0f)),
                     std::vector<glm::vec3>(vertices.size(), glm::vec3(0.0f))};
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const uint32_t i0 = indices[t];
        const uint32_t i1 = indices[t + 1];
        const uint32_t i2 = indices[t + 2];
        const glm::vec3 e1 = vertices[i1].position - vertices[i0].position;
        const glm::vec3 e2 = vertices[i2].position - vertices[i0].position;
        const glm::vec2 s1 = uvOf(vertices[i1], uv_set) - uvOf(vertices[i0], uv_set);
        const glm::vec2 s2 = uvOf(vertices[i2], uv_set) - uvOf(vertices[i0], uv_set);
        const float det = s1.x * s2.y - s2.x * s1.y;
        // A triangle with no UV area says nothing about the tangent direction.
        if (!std::isfinite(det) || std::fabs(det) < kTinyLength) continue;
        const float r = 1.0f / det;
        const glm::vec3 du = (e1 * s2.y - e2 * s1.y) * r;
        const glm::vec3 dv = (e2 * s1.x - e1 * s2.x) * r;
        if (!std::isfinite(glm::dot(du, du)) || !std::isfinite(glm::dot(dv, dv))) continue;
        for (uint32_t i : {i0, i1, i2}) {
            sums.dp_du[i] += du;
            sums.dp_dv[i] += dv;
        }
    }
    return sums;
}

}  // namespace

glm::vec3 anyOrthogonal(const glm::vec3& n) {
    const glm::vec3 axis = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 t = axis - n * glm::dot(n, axis);
    const float length = glm::length(t);
    return usable(length) ? t / length : axis;
}

void unweldWithFlatNormals(std::vector<Vertex>& vertices, std::vector<uint32_t>& indices) {
    std::vector<Vertex> corners;
    corners.reserve(indices.size());
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        Vertex a = vertices[indices[t]];
        Vertex b = vertices[indices[t + 1]];
        Vertex c = vertices[indices[t + 2]];
        glm::vec3 n = glm::cross(b.position - a.position, c.position - a.position);
        const float length = glm::length(n);
        // Degenerate triangles cover no pixels; any unit normal will do.
        n = usable(length) ? n / length : glm::vec3(0.0f, 0.0f, 1.0f);
        a.normal = b.normal = c.normal = n;
        corners.push_back(a);
        corners.push_back(b);
        corners.push_back(c);
    }
    vertices = std::move(corners);
    indices.resize(vertices.size());
    std::iota(indices.begin(), indices.end(), 0u);
}

// Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary Mesh" (2001):
// sum dP/du and dP/dv per vertex, Gram-Schmidt dP/du against the normal. glTF
// UVs grow downwards while normal maps store +Y up, so the bitangent the map
// expects is -dP/dv: w is +1 when cross(n, t) points against dP/dv. This is
// the sign that MikkTSpace-on-glTF tools (three.js negateSign) produce too.
void generateTangents(std::vector<Vertex>& vertices, const std::vector<uint32_t>& indices,
                      uint32_t uv_set) {
    const TangentSums sums = sumTriangleDerivatives(vertices, indices, uv_set);
    for (size_t i = 0; i < vertices.size(); ++i) {
        Vertex& vertex = vertices[i];
        const glm::vec3 n = vertex.normal;
        glm::vec3 t = sums.dp_du[i] - n * glm::dot(n, sums.dp_du[i]);
        const float length = glm::length(t);
        if (!usable(length)) {
            vertex.tangent = glm::vec4(anyOrthogonal(n), 1.0f);
            continue;
        }
        t /= length;
        const float w = glm::dot(glm::cross(n, t), sums.dp_dv[i]) > 0.0f ? -1.0f : 1.0f;
        vertex.tangent = glm::vec4(t, w);
    }
}

}  // namespace lantern::gltf
