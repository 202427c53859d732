// Accuracy of the whole GPU pipeline (default settings) against the Embree ray-traced reference
// on the same refined posed mesh. The bounds sit a margin above what docs/ACCURACY.md measured, so
// a regression in any pass (or in the defaults) fails here.
#include <gtest/gtest.h>

#include "dao/reference.h"
#include "dao/renderer.h"
#include "dao/tool.h"
#include "test_support.h"

using namespace dao;

namespace {

struct Measured {
    AccessibilityError error;
    std::vector<glm::vec3> positions;
    std::vector<float> accessibility;
};

Measured measure(gpu::Context& context, const Scene& scene, float time, int level, uint32_t rays = 512) {
    const int animation = findAnimation(scene, "");
    const Cage cage = buildCage(scene);
    const Refinement refinement = buildRefinement(cage, level);
    const Hierarchy hierarchy = tool::buildSceneHierarchy(scene, cage, refinement, animation, {});
    Renderer renderer(context, cage, refinement, hierarchy, 16, 16);
    FrameInputs in;
    in.palette = scenePalette(scene, cage, poseNodes(scene, animation, time));
    glm::vec3 lo, hi;
    tool::animationBounds(scene, cage, animation, 2, lo, hi);
    in.camera = frameBounds(lo, hi, 1.0f);
    renderer.render(in);
    Measured m;
    std::vector<glm::vec3> normals;
    for (const glm::vec4& p : renderer.refinedPositions()) m.positions.emplace_back(p);
    for (const shader::Disk& d : renderer.disks()) normals.emplace_back(d.normal);
    for (const shader::Occlusion& o : renderer.occlusion()) m.accessibility.push_back(o.bentAccessibility.w);
    ReferenceOptions ro;
    ro.rays = rays;
    const std::vector<float> truth = rayTracedAccessibility(m.positions, normals, refinement.triangles, ro);
    m.error = compareAccessibility(m.accessibility, truth);
    return m;
}

}  // namespace

class Accuracy : public test::GpuTest {};

TEST_F(Accuracy, BuiltinScenesStayWithinTheirBounds) {
    // name, time, MAE bound (measured values in docs/ACCURACY.md)
    const std::vector<std::tuple<std::string, float, double>> cases = {
        {"tube", 2.0f, 0.02}, {"sphere-plane", 0.0f, 0.025}, {"hand", 1.5f, 0.03}, {"ball-bowl", 0.0f, 0.035}};
    for (const auto& [name, time, bound] : cases) {
        const Measured m = measure(*context, builtinScene(name), time, 1);
        std::printf("%-13s MAE %.4f p95 %.4f bias %+.4f\n", name.c_str(), m.error.mae, m.error.p95, m.error.bias);
        EXPECT_LE(m.error.mae, bound) << name;
    }
}

TEST_F(Accuracy, StraightUnderASphereOverAPlaneIsThreeQuarters) {
    const Measured m = measure(*context, builtinScene("sphere-plane"), 0.0f, 2, 64);
    size_t under = 0;
    for (size_t i = 1; i < m.positions.size(); ++i)
        if (glm::length(m.positions[i]) < glm::length(m.positions[under])) under = i;
    ASSERT_LT(glm::length(m.positions[under]), 1e-5f) << "the plane has a vertex at the origin";
    // 1 - R^2/h^2 with R = 0.5, h = 1 (the subdivided sphere is a hair smaller: 0.7525).
    EXPECT_NEAR(m.accessibility[under], 0.75f, 0.04f);
}

TEST_F(Accuracy, SharedModelsStayWithinTheirBounds) {
    const std::vector<std::tuple<std::string, float, double>> cases = {
        {"CesiumMan", 1.0f, 0.012}, {"Fox", 1.0f, 0.012}, {"RiggedFigure", 0.5f, 0.025}, {"RiggedSimple", 1.0f, 0.005}};
    size_t ran = 0;
    for (const auto& [name, time, bound] : cases) {
        const std::string path = test::sharedModel(name);
        if (path.empty()) continue;
        ++ran;
        const Measured m = measure(*context, loadGltf(path), time, 1);
        std::printf("%-13s MAE %.4f p95 %.4f bias %+.4f\n", name.c_str(), m.error.mae, m.error.p95, m.error.bias);
        EXPECT_LE(m.error.mae, bound) << name;
    }
    if (ran == 0) GTEST_SKIP() << "no shared models at " << test::modelsDir();
}
