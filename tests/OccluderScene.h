// The shadow tests' geometry, built in code: a square ground plane at y = 0 and an axis-aligned
// cube floating above it (rt-shadows, the reference, restir-di). Each primitive goes into its
// own mesh of the builder; materials are the caller's. Test-only.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "GltfTestAssets.h"

namespace lantern::test {

// The ground: x, z in [-half, half], normal +y.
inline void addGround(AssetBuilder& a, float half = 6.0f) {
    const std::vector<float> ground = {-half, 0, -half, -half, 0, half,
                                       half,  0, half,  half,  0, -half};
    const std::vector<float> up = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
    const std::vector<uint32_t> quad = {0, 1, 2, 0, 2, 3};
    const int gp = a.add(ground, kFloat, "VEC3", 3);
    a.gltf["accessors"][size_t(gp)]["min"] = {-half, 0, -half};
    a.gltf["accessors"][size_t(gp)]["max"] = {half, 0, half};
    a.addPrimitive({{"POSITION", gp}, {"NORMAL", a.add(up, kFloat, "VEC3", 3)}},
                   a.add(quad, kUnsignedInt, "SCALAR", 1));
}

// A cube of half-size `half` at `centre`: 6 faces of 4 vertices, outward normals,
// counter-clockwise from outside.
inline void addCube(AssetBuilder& a, glm::vec3 centre, float half) {
    std::vector<float> pos, nrm;
    std::vector<uint32_t> idx;
    for (int axis = 0; axis < 3; ++axis) {
        for (int sign = -1; sign <= 1; sign += 2) {
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const uint32_t base = uint32_t(pos.size() / 3);
            const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
            for (const auto& c : corners) {
                float p[3], n[3] = {0, 0, 0};
                p[axis] = float(sign);
                p[u] = c[0] * float(sign);  // flipping u keeps the winding outward
                p[v] = c[1];
                n[axis] = float(sign);
                pos.insert(pos.end(), {centre.x + p[0] * half, centre.y + p[1] * half,
                                       centre.z + p[2] * half});
                nrm.insert(nrm.end(), {n[0], n[1], n[2]});
            }
            idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
    }
    const int cp = a.add(pos, kFloat, "VEC3", 3);
    a.gltf["accessors"][size_t(cp)]["min"] = {centre.x - half, centre.y - half, centre.z - half};
    a.gltf["accessors"][size_t(cp)]["max"] = {centre.x + half, centre.y + half, centre.z + half};
    a.addPrimitive({{"POSITION", cp}, {"NORMAL", a.add(nrm, kFloat, "VEC3", 3)}},
                   a.add(idx, kUnsignedInt, "SCALAR", 1));
}

}  // namespace lantern::test
