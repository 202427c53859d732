// Accuracy of the whole GPU pipeline (default settings) against the Embree ray-traced reference
// on the same refined posed mesh. Both sides are deterministic, so each MAE bound is about 1.25x the
// value measured (and printed) here at the time it was set: a regression of a quarter in any pass
// (or in the defaults) fails.
#include <gtest/gtest.h>

#include "dao/reference.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "test_support.h"

using namespace dao;

namespace {

struct Measured {
    AccessibilityError error;
    std::vector<glm::vec3> positions;
    std::vector<float> accessibility;
    std::vector<float> truth;  // ray traced
};

Measured measure(gpu::Context& context, const Scene& scene, float time, int level, uint32_t rays = 512,
                 const HierarchySettings& hierarchySettings = {}, Coverage coverage = OcclusionSettings{}.coverage) {
    SceneOptions so;
    so.subdiv = level;
    so.hierarchy = hierarchySettings;
    const PreparedScene prepared(scene, so);
    Renderer renderer(context, prepared, 16, 16);
    FrameInputs in = prepared.frameAt(time);
    in.occlusion.coverage = coverage;
    renderer.render(in);
    Measured m;
    std::vector<glm::vec3> normals;
    for (const glm::vec4& p : renderer.refinedPositions()) m.positions.emplace_back(p);
    for (const shader::Disk& d : renderer.disks()) normals.emplace_back(d.normal);
    for (const shader::Occlusion& o : renderer.occlusion()) m.accessibility.push_back(o.bentAccessibility.w);
    ReferenceOptions ro;
    ro.rays = rays;
    m.truth = rayTracedAccessibility(m.positions, normals, prepared.refinement.triangles, ro);
    m.error = compareAccessibility(m.accessibility, m.truth);
    return m;
}

}  // namespace

class Accuracy : public test::GpuTest {};

TEST_F(Accuracy, BuiltinScenesStayWithinTheirBounds) {
    // name, time, MAE bound (measured 2026-12-25, 512 rays, with session 28's defaults, the cells
    // with a footprint by the scene and the dark threshold: tube 0.0065, sphere-plane 0.0043 and
    // merged 0.0044, open-tube 0.0145, ball-bowl 0.0113; the hand, whose finger bases are buried in
    // the palm, so without a footprint: 0.0093. Session 27's defaults, the bins and tau 16
    // everywhere: 0.0073, 0.0039, 0.0135, 0.0148 and 0.0105)
    const std::vector<std::tuple<std::string, float, double>> cases = {
        {"tube", 2.0f, 0.0081}, {"sphere-plane", 0.0f, 0.0054}, {"merged-sphere-plane", 0.0f, 0.0055},
        {"open-tube", 0.0f, 0.0181}, {"hand", 1.5f, 0.0116}, {"ball-bowl", 0.0f, 0.0141}};
    for (const auto& [name, time, bound] : cases) {
        const Measured m = measure(*context, builtinScene(name), time, 1);
        std::printf("%-13s MAE %.4f p95 %.4f bias %+.4f\n", name.c_str(), m.error.mae, m.error.p95, m.error.bias);
        EXPECT_LE(m.error.mae, bound) << name;
    }
}

// The plane vertex nearest to `point`.
size_t nearestTo(const Measured& m, glm::vec3 point) {
    size_t best = 0;
    for (size_t i = 1; i < m.positions.size(); ++i)
        if (glm::length(m.positions[i] - point) < glm::length(m.positions[best] - point)) best = i;
    return best;
}

TEST_F(Accuracy, StraightUnderASphereOverAPlaneIsThreeQuarters) {
    // The same geometry as two primitives and merged into one: the facing rule decides per
    // connected component, so the merged plane casts from both faces and the sphere from one.
    for (const char* name : {"sphere-plane", "merged-sphere-plane"}) {
        const Measured m = measure(*context, builtinScene(name), 0.0f, 2, 64);
        const size_t under = nearestTo(m, glm::vec3(0.0f));
        ASSERT_LT(glm::length(m.positions[under]), 1e-5f) << "the plane has a vertex at the origin";
        // 1 - R^2/h^2 with R = 0.5, h = 1 (the subdivided sphere is a hair smaller: 0.7525).
        EXPECT_NEAR(m.accessibility[under], 0.75f, 0.03f) << name;
    }
}

TEST_F(Accuracy, ABodyInsideAnotherCastsNoSecondShadow) {
    // sphere-plane with a second sphere (radius 0.3) inside the first: under them the value stays
    // 0.75, because the inner sphere's disks are buried and cast nothing.
    Scene scene = builtinScene("sphere-plane");
    Mesh inner = scene.meshes[1];
    inner.name = "inner sphere";
    for (glm::vec3& p : inner.primitives[0].positions) p = glm::vec3(0.0f, 1.0f, 0.0f) + 0.6f * (p - glm::vec3(0.0f, 1.0f, 0.0f));
    scene.meshes.push_back(inner);
    Node node;
    node.name = "inner sphere";
    node.mesh = int(scene.meshes.size()) - 1;
    node.parent = 0;
    scene.nodes.push_back(node);
    scene.nodes[0].children.push_back(int(scene.nodes.size()) - 1);
    const Measured m = measure(*context, scene, 0.0f, 2, 64);
    const size_t under = nearestTo(m, glm::vec3(0.0f));
    ASSERT_LT(glm::length(m.positions[under]), 1e-5f);
    EXPECT_NEAR(m.accessibility[under], 0.75f, 0.03f);
    // With the bins, whose clamp counts the two spheres' shadows twice, the inner sphere darkens
    // the plane when it casts, and dropping its buried disks takes that away. (The cells, the
    // default, clamp layers behind one another in the same cells, so there it darkens by less
    // than 0.01 even when it casts.)
    HierarchySettings keep;
    keep.dropBuriedEmitters = false;
    const Measured dropped = measure(*context, scene, 0.0f, 2, 64, {}, Coverage::Bins);
    const Measured kept = measure(*context, scene, 0.0f, 2, 64, keep, Coverage::Bins);
    std::printf("under the spheres: %.4f (the defaults); with the bins %.4f dropping buried disks, %.4f keeping them\n",
                m.accessibility[under], dropped.accessibility[under], kept.accessibility[under]);
    EXPECT_NEAR(dropped.accessibility[under], 0.75f, 0.03f);
    EXPECT_LT(kept.accessibility[under], dropped.accessibility[under] - 0.03f) << "the inner sphere darkens when it casts";
}

TEST_F(Accuracy, UnderAnOpenTubeTheShadowIsCountedOnce) {
    // An open pipe has a far side: cast from both faces, the rays through both walls would count
    // twice (about 0.2 too dark under it). Cast from its back faces (the upper wall, seen from
    // below), the rays that enter the lower wall and leave through an open end do not count: from
    // under the middle, those with 0.25 < tan(elevation) < 0.75 along the axis. So dao is a little
    // too light there (about 0.05 at subdiv 1), never too dark.
    const Measured m = measure(*context, builtinScene("open-tube"), 0.0f, 1, 1024);
    const size_t under = nearestTo(m, glm::vec3(0.0f));
    ASSERT_LT(glm::length(m.positions[under]), 1e-5f);
    EXPECT_LT(m.truth[under], 0.6f) << "the pipe shadows the plane under it";
    EXPECT_GT(m.accessibility[under], m.truth[under] - 0.03f) << "counted twice";
    EXPECT_LT(m.accessibility[under], m.truth[under] + 0.07f);
}

TEST_F(Accuracy, SharedModelsStayWithinTheirBounds) {
    // Measured 2026-12-25, 512 rays, session 28's defaults: CesiumMan 0.0029, Fox 0.0045,
    // RiggedFigure 0.0079, RiggedSimple 0.0009 (session 27's: 0.0036, 0.0046, 0.0104, 0.0009).
    const std::vector<std::tuple<std::string, float, double>> cases = {
        {"CesiumMan", 1.0f, 0.0036}, {"Fox", 1.0f, 0.0056}, {"RiggedFigure", 0.5f, 0.0099}, {"RiggedSimple", 1.0f, 0.001}};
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

TEST_F(Accuracy, BrainStemsLayeredPartsStayWithinTheirBounds) {
    // 59 parts, many open, plates pushed into plates: per-component facing, buried disks and,
    // the scene being layered, coverage cells (docs/ACCURACY.md). Per primitive the MAE was
    // 0.119; per component with the buried disks still casting, 0.076; with the bins 0.066 (bias
    // -0.042). Issue 10 asks for 0.05 with a bias within +-0.03.
    const std::string path = test::sharedModel("BrainStem");
    if (path.empty()) GTEST_SKIP() << "no BrainStem at " << test::modelsDir();
    const Measured m = measure(*context, loadGltf(path), 5.0f, 0, 256);
    std::printf("BrainStem     MAE %.4f p95 %.4f bias %+.4f\n", m.error.mae, m.error.p95, m.error.bias);
    // Measured 0.0479 with session 28's defaults (0.0455 with session 27's): the dark threshold
    // costs it 0.0025, a least footprint 0.005 more, so layered scenes take none (cellFootprintFor).
    EXPECT_LE(m.error.mae, 0.05);
    EXPECT_GT(m.error.bias, -0.03) << "too dark";  // measured -0.0101
    EXPECT_LT(m.error.bias, 0.03) << "too light";
}
