#include "render/Camera.h"

#include <cmath>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

namespace lantern::render {

glm::mat4 viewMatrix(const Camera& camera) {
    glm::vec3 forward = camera.target - camera.eye;
    glm::vec3 up(0.0f, 1.0f, 0.0f);
    // Looking straight up or down: any other up works.
    if (glm::length(glm::cross(glm::normalize(forward), up)) < 1e-4f) up = glm::vec3(0, 0, 1);
    return glm::lookAt(camera.eye, camera.target, up);
}

glm::mat4 projectionMatrix(const Camera& camera, float aspect) {
    glm::mat4 proj =
        glm::perspective(glm::radians(camera.yfov_degrees), aspect, camera.znear, camera.zfar);
    proj[1][1] *= -1.0f;
    return proj;
}

std::vector<Camera> orbitCameras(glm::vec3 bounds_min, glm::vec3 bounds_max, uint32_t count) {
    const glm::vec3 center = (bounds_min + bounds_max) * 0.5f;
    const float radius = std::max(glm::length(bounds_max - bounds_min) * 0.5f, 1e-3f);
    const float fov = 45.0f;
    // Far enough that the bounding sphere fits the vertical field of view.
    const float distance = radius / std::sin(glm::radians(fov) * 0.5f) * 0.8f;
    const float elevation = glm::radians(20.0f);
    std::vector<Camera> cameras;
    for (uint32_t i = 0; i < count; ++i) {
        const float azimuth = glm::radians(30.0f) + glm::two_pi<float>() * float(i) / float(count);
        Camera c;
        c.target = center;
        c.eye = center + distance * glm::vec3(std::cos(elevation) * std::sin(azimuth),
                                              std::sin(elevation),
                                              std::cos(elevation) * std::cos(azimuth));
        c.yfov_degrees = fov;
        c.znear = std::max(distance - radius * 1.5f, distance * 0.01f);
        c.zfar = distance + radius * 2.0f;
        cameras.push_back(c);
    }
    return cameras;
}

Result<Camera> parseCamera(const std::string& text) {
    std::vector<float> values;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        try {
            size_t used = 0;
            values.push_back(std::stof(item, &used));
            if (used != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            return makeError("--camera '" + text + "': '" + item + "' is not a number");
        }
    }
    if (values.size() != 6 && values.size() != 7) {
        return makeError("--camera '" + text +
                         "': expected ex,ey,ez,tx,ty,tz[,fov_degrees] (6 or 7 numbers), got " +
                         std::to_string(values.size()));
    }
    Camera c;
    c.eye = {values[0], values[1], values[2]};
    c.target = {values[3], values[4], values[5]};
    if (values.size() == 7) c.yfov_degrees = values[6];
    if (glm::length(c.target - c.eye) < 1e-6f) {
        return makeError("--camera '" + text + "': eye and target are the same point");
    }
    if (c.yfov_degrees <= 1.0f || c.yfov_degrees >= 179.0f) {
        return makeError("--camera '" + text + "': fov must be between 1 and 179 degrees");
    }
    c.zfar = std::max(500.0f, glm::length(c.target - c.eye) * 10.0f);
    return c;
}

Result<Lens> parseLens(const std::string& text) {
    if (text == "pinhole") return Lens{};
    const std::string prefix = "fisheye:";
    if (text.rfind(prefix, 0) != 0)
        return makeError("--lens '" + text + "': expected pinhole or fisheye:DEG");
    const std::string number = text.substr(prefix.size());
    float degrees = 0.0f;
    try {
        size_t used = 0;
        degrees = std::stof(number, &used);
        if (used != number.size()) throw std::invalid_argument(number);
    } catch (const std::exception&) {
        return makeError("--lens '" + text + "': '" + number + "' is not a number of degrees");
    }
    if (!(degrees > 0.0f) || degrees > kMaxFisheyeDegrees) {
        return makeError("--lens '" + text +
                         "': a fisheye spans more than 0 and at most 180 degrees");
    }
    return Lens{LensKind::Fisheye, degrees};
}

}  // namespace lantern::render
