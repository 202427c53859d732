// Camera framing the scene's bounds.
#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "dao/render.h"

namespace dao {

Camera frameBounds(glm::vec3 lo, glm::vec3 hi, float aspect) {
    const glm::vec3 center = 0.5f * (lo + hi);
    const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
    const float fovY = glm::radians(40.0f);
    // Distance at which the bounding sphere fits both the vertical and the horizontal field of view.
    const float halfFov = 0.5f * fovY;
    const float halfFovX = std::atan(std::tan(halfFov) * aspect);
    const float distance = radius / std::sin(std::min(halfFov, halfFovX)) * 1.02f;
    const glm::vec3 direction = glm::normalize(glm::vec3(0.45f, 0.40f, 1.0f));
    Camera c;
    c.position = center + direction * distance;
    c.view = glm::lookAt(c.position, center, glm::vec3(0.0f, 1.0f, 0.0f));
    c.projection = glm::perspectiveRH_ZO(fovY, aspect, std::max(distance - 1.5f * radius, distance * 0.01f),
                                         distance + 1.5f * radius);
    c.projection[1][1] *= -1.0f;  // Vulkan's clip space has y pointing down
    return c;
}

}  // namespace dao
