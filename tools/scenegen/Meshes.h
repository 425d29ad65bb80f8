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

// A round arch in the XY plane: two legs of leg_height on y = 0 and a half ring of
// inner/outer radius on top, depth along Z.
MeshData makeArch(float inner_radius, float outer_radius, float depth, float leg_height,
                  int segments, float uv_scale);

// Expands indices so every triangle has its own three vertices; clears indices.
MeshData deindex(const MeshData& mesh);

// Fills colors from a gradient over the mesh's bounds, for testing COLOR_0.
void paintHeightGradient(MeshData& mesh, glm::vec4 bottom, glm::vec4 top);

}  // namespace lantern::scenegen
