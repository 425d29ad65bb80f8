// Camera: a view of the scene from eye toward target. Plain data, any thread.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/Result.h"

namespace lantern::render {

// How a view maps directions to pixels. Pinhole: yfov_degrees' perspective (every tier).
// Fisheye: equidistant, r = f theta, the view's width spanning fov_degrees (≤ 180) about the
// view axis; only with ray-traced primary visibility (RenderToggles::rt_primary): a raster
// cannot draw it (shaders/Lens.glsl).
enum class LensKind : uint32_t { Pinhole = 0, Fisheye = 1 };
struct Lens {
    LensKind kind = LensKind::Pinhole;
    float fov_degrees = 180.0f;  // fisheye only
};
inline constexpr float kMaxFisheyeDegrees = 180.0f;
// "pinhole" or "fisheye:DEG" (0 < DEG ≤ 180), as --lens takes it (after an optional "V:").
Result<Lens> parseLens(const std::string& text);

struct Camera {
    glm::vec3 eye{0.0f, 1.0f, 3.0f};
    glm::vec3 target{0.0f};
    float yfov_degrees = 45.0f;
    float znear = 0.05f;
    float zfar = 500.0f;
    Lens lens;
};

glm::mat4 viewMatrix(const Camera& camera);
// Vulkan clip space: depth 0..1 and y pointing down the image, so images come out upright.
glm::mat4 projectionMatrix(const Camera& camera, float aspect);

// `count` cameras spread evenly around the bounds, a little above, all framing it.
std::vector<Camera> orbitCameras(glm::vec3 bounds_min, glm::vec3 bounds_max, uint32_t count);

// "ex,ey,ez,tx,ty,tz[,fov_degrees]" as given to --camera.
Result<Camera> parseCamera(const std::string& text);

}  // namespace lantern::render
