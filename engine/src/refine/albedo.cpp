// The base colour of each refined vertex (vertexAlbedo in geometry.h), for the indirect light.
#include <cmath>

#include "dao/geometry.h"

namespace dao {

namespace {

float srgbToLinear(uint8_t byte) {
    const float c = float(byte) / 255.0f;
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// The texel of `image` nearest to uv, repeating outside [0, 1), decoded to linear RGB.
glm::vec3 texel(const Image& image, glm::vec2 uv) {
    if (image.width == 0 || image.height == 0) return glm::vec3(1.0f);
    const glm::vec2 wrapped = uv - glm::floor(uv);
    const uint32_t x = std::min(image.width - 1, uint32_t(wrapped.x * float(image.width)));
    const uint32_t y = std::min(image.height - 1, uint32_t(wrapped.y * float(image.height)));
    const uint8_t* p = &image.rgba[(size_t(y) * image.width + x) * 4];
    return glm::vec3(srgbToLinear(p[0]), srgbToLinear(p[1]), srgbToLinear(p[2]));
}

}  // namespace

std::vector<glm::vec4> vertexAlbedo(const Cage& cage, const Refinement& refinement) {
    // Each surface point's texture, from the draw that uses it.
    std::vector<int> textureOf(refinement.surfacePoints.size(), -1);
    for (const SurfaceDraw& draw : refinement.draws)
        for (uint32_t k = draw.firstIndex; k < draw.firstIndex + draw.indexCount; ++k)
            textureOf[refinement.surfaceTriangles[k]] = draw.texture;
    std::vector<glm::vec3> sum(refinement.vertexCount(), glm::vec3(0.0f));
    std::vector<uint32_t> count(refinement.vertexCount(), 0);
    for (size_t i = 0; i < refinement.surfacePoints.size(); ++i) {
        const shader::SurfacePoint& point = refinement.surfacePoints[i];
        glm::vec3 c = glm::clamp(glm::vec3(point.color), 0.0f, 1.0f);
        if (textureOf[i] >= 0) {
            const CageTexture& t = cage.textures[size_t(textureOf[i])];
            if (std::isfinite(point.uv.x) && std::isfinite(point.uv.y)) c *= texel(cage.images[t.image], point.uv);
        }
        sum[point.vertex] += c;
        ++count[point.vertex];
    }
    std::vector<glm::vec4> out(refinement.vertexCount(), glm::vec4(1.0f));
    for (size_t v = 0; v < out.size(); ++v)
        if (count[v] > 0) out[v] = glm::vec4(sum[v] / float(count[v]), 1.0f);
    return out;
}

}  // namespace dao
