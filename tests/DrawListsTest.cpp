// DrawLists (render/DrawLists.h) on the CPU: a view's draws are frustum-culled, opaque ones
// front to back, and a draw with a coarse level is drawn with it only where it is a few
// pixels wide (kLodRadiusPixels), never where it is larger or without a pixel scale.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "render/DrawLists.h"

using namespace lantern;
using namespace lantern::render;

namespace {

// A firefly-sized box (6 cm radius) at distance `z` in front of a camera at the origin
// looking down -z, with a coarse level at other indices.
DrawItem fireflyAt(float z, uint32_t instance) {
    DrawItem d;
    d.instance = instance;
    d.first_index = 100;
    d.index_count = 768;
    d.vertex_offset = 10;
    d.lod_first_index = 900;
    d.lod_index_count = 192;
    d.lod_vertex_offset = 50;
    d.world_center = glm::vec3(0.0f, 0.0f, -z);
    d.bounds_min = d.world_center - glm::vec3(0.06f);
    d.bounds_max = d.world_center + glm::vec3(0.06f);
    return d;
}

struct View {
    glm::mat4 view_proj;
    float pixels_per_unit;  // 360 pixels high, 65 degrees
};

View view360() {
    const glm::mat4 proj = glm::perspective(glm::radians(65.0f), 16.0f / 9.0f, 0.05f, 250.0f);
    return {proj * glm::lookAt(glm::vec3(0.0f), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0)),
            proj[1][1] * 0.5f * 360.0f};
}

}  // namespace

TEST_CASE("draw lists: a draw a few pixels wide takes its coarse level, a near one keeps its own") {
    const View v = view360();
    // 6 cm at 282 px per metre and metre: radius ~0.104 m * 282 / d px; 4 px at ~7.3 m.
    const std::vector<DrawItem> draws = {fireflyAt(1.0f, 0), fireflyAt(30.0f, 1),
                                         fireflyAt(-5.0f, 2)};  // behind: culled
    const std::vector<DrawItem>* lists[] = {&draws};
    ViewDrawLists out;
    buildViewDraws(lists, 0, v.view_proj, glm::vec3(0.0f), v.pixels_per_unit, out);
    REQUIRE(out.opaque.size() == 2);
    CHECK(out.coarse == 1);
    // Front to back: the near one first, at full detail; the far one coarse.
    CHECK(out.opaque[0].instance == 0);
    CHECK(out.opaque[0].first_index == 100);
    CHECK(out.opaque[0].index_count == 768);
    CHECK(out.opaque[0].vertex_offset == 10);
    CHECK(out.opaque[1].instance == 1);
    CHECK(out.opaque[1].first_index == 900);
    CHECK(out.opaque[1].index_count == 192);
    CHECK(out.opaque[1].vertex_offset == 50);
    // No pixel scale (another lens): every draw at full detail.
    buildViewDraws(lists, 0, v.view_proj, glm::vec3(0.0f), 0.0f, out);
    REQUIRE(out.opaque.size() == 2);
    CHECK(out.coarse == 0);
    CHECK(out.opaque[1].index_count == 768);
}

TEST_CASE("draw lists: the switch to the coarse level is at kLodRadiusPixels on screen") {
    const View v = view360();
    const float radius = 0.06f * std::sqrt(3.0f);  // the box's sphere
    // Where the sphere's radius, seen from its nearest point, is kLodRadiusPixels.
    const float at = radius * v.pixels_per_unit / kLodRadiusPixels + radius;
    const std::vector<DrawItem> near = {fireflyAt(at * 0.98f, 0)};
    const std::vector<DrawItem> far = {fireflyAt(at * 1.02f, 0)};
    ViewDrawLists out;
    const std::vector<DrawItem>* near_lists[] = {&near};
    buildViewDraws(near_lists, 0, v.view_proj, glm::vec3(0.0f), v.pixels_per_unit, out);
    CHECK(out.coarse == 0);
    const std::vector<DrawItem>* far_lists[] = {&far};
    buildViewDraws(far_lists, 0, v.view_proj, glm::vec3(0.0f), v.pixels_per_unit, out);
    CHECK(out.coarse == 1);
    // A draw without a coarse level stays as it is anywhere.
    std::vector<DrawItem> plain = far;
    plain[0].lod_index_count = 0;
    const std::vector<DrawItem>* plain_lists[] = {&plain};
    buildViewDraws(plain_lists, 0, v.view_proj, glm::vec3(0.0f), v.pixels_per_unit, out);
    CHECK(out.coarse == 0);
    CHECK(out.opaque.at(0).index_count == 768);
}
