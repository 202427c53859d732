// GPU passes against independent CPU computations of the same frame, on the built-in scene and
// the shared models: skinning vs dao::skinPoint, refinement vs Far::PrimvarRefiner, disks vs a
// CPU gather; plus a render that is not blank and reproducible. Validation is on throughout.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "test_support.h"

using namespace dao;

namespace {

struct FrameCheck {
    float skinError = 0, refineError = 0, normalError = 0, areaError = 0, diagonal = 0;
    double coverage = 0;  // share of pixels that are not background
};

std::vector<glm::vec3> xyz(const std::vector<glm::vec4>& v) {
    std::vector<glm::vec3> out;
    for (const glm::vec4& p : v) out.emplace_back(p);
    return out;
}

FrameCheck renderAndCompare(gpu::Context& context, const Scene& scene, int level, float time,
                            std::vector<uint8_t>* pixels = nullptr) {
    const PreparedScene prepared(scene, SceneOptions{level, "", {}, false});
    const Cage& cage = prepared.cage;
    const Refinement& refinement = prepared.refinement;
    Renderer renderer(context, prepared, 96, 72);
    FrameInputs in = prepared.frameAt(time, 96.0f / 72.0f);
    in.mode = DAO_MODE_NORMALS;  // vivid against the background, so coverage is easy to measure
    // The occlusion passes are tested elsewhere: keep them cheap here (big models on lavapipe).
    in.occlusion.threshold = 1.0f;
    in.occlusion.darkThreshold = 0.0f;  // (no darkness to take over the clip first)
    in.occlusion.nearField = 0.0f;
    in.occlusion.directional = false;
    renderer.render(in);

    FrameCheck c;
    const std::vector<glm::vec3> cpuSkinned = skinCage(cage, in.palette, in.morphWeights);
    const std::vector<glm::vec3> gpuSkinned = xyz(renderer.skinnedCage());
    c.diagonal = test::diagonal(cpuSkinned);
    for (size_t i = 0; i < cpuSkinned.size(); ++i)
        c.skinError = std::max(c.skinError, glm::length(cpuSkinned[i] - gpuSkinned[i]));

    const std::vector<glm::vec3> cpuRefined = refineOnCpu(cage, level, cpuSkinned);
    const std::vector<glm::vec3> gpuRefined = xyz(renderer.refinedPositions());
    EXPECT_EQ(cpuRefined.size(), gpuRefined.size());
    for (size_t i = 0; i < std::min(cpuRefined.size(), gpuRefined.size()); ++i)
        c.refineError = std::max(c.refineError, glm::length(cpuRefined[i] - gpuRefined[i]));

    // Disks: the same gather on the CPU over the GPU's refined positions.
    const std::vector<shader::Disk> disks = renderer.disks();
    for (uint32_t v = 0; v < refinement.vertexCount(); ++v) {
        glm::vec3 sum(0.0f);
        float area = 0.0f, reach = 0.0f;
        const auto a = refinement.adjacencyRanges[v];
        for (uint32_t k = a.begin; k < a.begin + a.count; ++k) {
            const glm::uvec4 f = refinement.faces[refinement.adjacentFaces[k]];
            const glm::vec3 p0 = gpuRefined[f.x], p1 = gpuRefined[f.y], p2 = gpuRefined[f.z];
            const bool tri = f.w == DAO_NO_VERTEX;
            const glm::vec3 n2 = tri ? glm::cross(p1 - p0, p2 - p0) : glm::cross(p2 - p0, gpuRefined[f.w] - p1);
            sum += n2;
            area += 0.5f * glm::length(n2) / (tri ? 3.0f : 4.0f);
        }
        const auto owned = refinement.ownedRanges[v];
        for (uint32_t k = owned.begin; k < owned.begin + owned.count; ++k)
            for (uint32_t j = 0; j < 4; ++j) {
                const uint32_t corner = shader::nearCorner(refinement.ownedPolygons[k], j);
                if (corner != DAO_NO_VERTEX) reach = std::max(reach, glm::length(gpuRefined[corner] - gpuRefined[v]));
            }
        c.areaError = std::max(c.areaError, std::abs(reach - disks[v].normal.w) / std::max(reach, 1e-20f));
        if (glm::length(sum) > 1e-12f)
            c.normalError = std::max(c.normalError, glm::length(glm::normalize(sum) - glm::vec3(disks[v].normal)));
        c.areaError = std::max(c.areaError, std::abs(area - disks[v].positionArea.w) / std::max(area, 1e-20f));
        c.refineError = std::max(c.refineError, glm::length(glm::vec3(disks[v].positionArea) - gpuRefined[v]));
    }

    const std::vector<uint8_t> px = renderer.pixels();
    size_t covered = 0;
    for (size_t i = 0; i < px.size(); i += 4) {
        // Background is the clear colour (0.92, 0.93, 0.95) in sRGB: about (246, 247, 250).
        if (std::abs(int(px[i]) - 246) + std::abs(int(px[i + 1]) - 247) + std::abs(int(px[i + 2]) - 250) > 12)
            ++covered;
    }
    c.coverage = double(covered) / double(px.size() / 4);
    if (pixels) *pixels = px;
    return c;
}

void expectMatches(const FrameCheck& c, const std::string& what) {
    const float tol = 1e-5f * c.diagonal;
    EXPECT_LE(c.skinError, tol) << what << ": GPU skinning differs from the CPU";
    EXPECT_LE(c.refineError, tol) << what << ": GPU refinement differs from Far::PrimvarRefiner";
    EXPECT_LE(c.normalError, 1e-4f) << what << ": disk normals differ from the CPU gather";
    EXPECT_LE(c.areaError, 1e-4f) << what << ": disk areas differ from the CPU gather";
    EXPECT_GT(c.coverage, 0.02) << what << ": the render is blank";
}

}  // namespace

class BuiltinFrame : public test::GpuTest {};

TEST_F(BuiltinFrame, GpuMatchesCpuAtEveryLevel) {
    const Scene scene = builtinScene();
    for (int level = 0; level <= 2; ++level)
        for (float t : {0.0f, 1.3f, 2.7f})
            expectMatches(renderAndCompare(*context, scene, level, t),
                          "builtin level " + std::to_string(level) + " t " + std::to_string(t));
}

TEST_F(BuiltinFrame, TwoRunsGiveIdenticalPixels) {
    const Scene scene = builtinScene();
    std::vector<uint8_t> a, b;
    renderAndCompare(*context, scene, 1, 1.0f, &a);
    renderAndCompare(*context, scene, 1, 1.0f, &b);
    EXPECT_EQ(a, b);
}

TEST_F(BuiltinFrame, PosesDiffer) {
    const Scene scene = builtinScene();
    std::vector<uint8_t> a, b;
    renderAndCompare(*context, scene, 0, 0.0f, &a);
    renderAndCompare(*context, scene, 0, 2.0f, &b);
    EXPECT_NE(a, b) << "the animation does not move the tube";
}

class SharedModels : public test::GpuTest {};

TEST_F(SharedModels, EveryModelMatchesCpuAndRenders) {
    const std::vector<std::string> models = test::sharedModels();
    if (models.empty()) GTEST_SKIP() << "no shared models at " << test::modelsDir();
    for (const std::string& path : models) {
        SCOPED_TRACE(path);
        const Scene scene = loadGltf(path);
        const int animation = findAnimation(scene, "");
        const float start = animation >= 0 ? scene.animations[animation].start : 0.0f;
        const float end = animation >= 0 ? scene.animations[animation].end : 0.0f;
        const bool big = std::filesystem::path(path).stem() == "BrainStem";
        for (int level : {0, big ? 1 : 2})
            expectMatches(renderAndCompare(*context, scene, level, start + 0.37f * (end - start)),
                          std::filesystem::path(path).stem().string() + " level " + std::to_string(level));
    }
}
