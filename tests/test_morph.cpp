// Morph targets (issue 13): sampling of animated weights, import of targets, defaults and node
// weights, and the GPU's morph-then-skin against the CPU on a built-in scene and on the assimp
// corpus's AnimatedMorphCube.
#include <filesystem>

#include <gtest/gtest.h>

#include "dao/error.h"
#include "dao/prepared_scene.h"
#include "dao/renderer.h"
#include "gltf_builder.h"
#include "test_support.h"

using namespace dao;

namespace {

AnimationSampler weightsSampler(Interpolation interpolation, std::vector<float> times, std::vector<float> weights,
                                size_t count) {
    AnimationSampler s;
    s.interpolation = interpolation;
    s.times = std::move(times);
    s.weights = std::move(weights);
    s.weightCount = count;
    return s;
}

// One triangle with two morph targets (POSITION displacements), default weights (0.5, 0) and an
// animation "wave" whose LINEAR weights go from (0, 0) at t = 0 to (1, 0.5) at t = 1.
std::string morphTriangle(const std::string& nodeWeights = "") {
    test::GltfDoc d;
    const size_t pos = d.append<float>({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const size_t t0 = d.append<float>({0, 0, 1, 0, 0, 0, 0, 0, 0});   // target 0 lifts vertex 0
    const size_t t1 = d.append<float>({0, 0, 0, 0, 2, 0, 0, 0, -1});  // target 1 moves vertices 1 and 2
    const size_t times = d.append<float>({0.0f, 1.0f});
    const size_t values = d.append<float>({0.0f, 0.0f, 1.0f, 0.5f});
    d.bufferViews = "[{\"buffer\":0,\"byteOffset\":" + std::to_string(pos) + ",\"byteLength\":36}," +
                    "{\"buffer\":0,\"byteOffset\":" + std::to_string(t0) + ",\"byteLength\":36}," +
                    "{\"buffer\":0,\"byteOffset\":" + std::to_string(t1) + ",\"byteLength\":36}," +
                    "{\"buffer\":0,\"byteOffset\":" + std::to_string(times) + ",\"byteLength\":8}," +
                    "{\"buffer\":0,\"byteOffset\":" + std::to_string(values) + ",\"byteLength\":16}]";
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                      {"bufferView":1,"componentType":5126,"count":3,"type":"VEC3"},
                      {"bufferView":2,"componentType":5126,"count":3,"type":"VEC3"},
                      {"bufferView":3,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]},
                      {"bufferView":4,"componentType":5126,"count":4,"type":"SCALAR"}])";
    d.meshes = R"([{"primitives":[{"attributes":{"POSITION":0},"targets":[{"POSITION":1},{"POSITION":2}]}],
                    "weights":[0.5,0]}])";
    d.nodes = "[{\"mesh\":0" + nodeWeights + "}]";
    d.extra = R"(,"animations":[{"name":"wave","samplers":[{"input":3,"output":4,"interpolation":"LINEAR"}],
                                 "channels":[{"sampler":0,"target":{"node":0,"path":"weights"}}]}])";
    return d.json();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

std::string loadError(const std::string& json) {
    try {
        loadGltfFromMemory(json.data(), json.size(), "morph.gltf");
    } catch (const InputError& e) {
        return e.what();
    }
    return "(loaded)";
}

}  // namespace

TEST(MorphTargets, WeightsSampleStepLinearAndCubicSplinePerWeight) {
    const AnimationSampler step = weightsSampler(Interpolation::Step, {0, 1, 2}, {0, 10, 1, 20, 2, 30}, 2);
    EXPECT_EQ(sampleWeights(step, 1.5f), (std::vector<float>{1, 20}));
    EXPECT_EQ(sampleWeights(step, -1.0f), (std::vector<float>{0, 10}));  // clamped to the first key
    EXPECT_EQ(sampleWeights(step, 9.0f), (std::vector<float>{2, 30}));   // and to the last
    const AnimationSampler linear = weightsSampler(Interpolation::Linear, {0, 1, 2}, {0, 10, 1, 20, 2, 30}, 2);
    const std::vector<float> l = sampleWeights(linear, 1.25f);
    EXPECT_FLOAT_EQ(l[0], 1.25f);
    EXPECT_FLOAT_EQ(l[1], 22.5f);
    // Cubic: (in-tangent, value, out-tangent) per key; zero tangents give the smoothstep between values.
    const AnimationSampler cubic = weightsSampler(Interpolation::CubicSpline, {0, 2}, {0, 0, 4, 8, 0, 0, 0, 0, 6, 12, 0, 0}, 2);
    const std::vector<float> c = sampleWeights(cubic, 0.5f);  // u = 0.25: 3u^2 - 2u^3 = 0.15625
    EXPECT_NEAR(c[0], 4.0f + 2.0f * 0.15625f, 1e-6f);
    EXPECT_NEAR(c[1], 8.0f + 4.0f * 0.15625f, 1e-6f);
    // Tangents scale with the key interval: value 0 -> 0 with out-tangent 1 over dt = 2.
    const AnimationSampler sloped = weightsSampler(Interpolation::CubicSpline, {0, 2}, {0, 0, 1, 0, 0, 0}, 1);
    EXPECT_NEAR(sampleWeights(sloped, 1.0f)[0], 2.0f * (0.125f - 0.5f + 0.5f), 1e-6f);  // (u^3 - 2u^2 + u) * m0 * dt
}

TEST(MorphTargets, ImportedWithDefaultsNodeWeightsAndAnimatedChannels) {
    const std::string json = morphTriangle();
    const Scene s = loadGltfFromMemory(json.data(), json.size(), "morph.gltf");
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].weights, (std::vector<float>{0.5f, 0.0f}));
    const Primitive& p = s.meshes[0].primitives[0];
    ASSERT_EQ(p.morphTargets.size(), 2u);
    EXPECT_EQ(p.morphTargets[0][0], glm::vec3(0, 0, 1));
    EXPECT_EQ(p.morphTargets[1][2], glm::vec3(0, 0, -1));
    EXPECT_EQ(poseMorphWeights(s, -1, 0.0f)[0], (std::vector<float>{0.5f, 0.0f}));  // rest: the mesh's defaults
    const std::vector<float> w = poseMorphWeights(s, 0, 0.5f)[0];
    EXPECT_FLOAT_EQ(w[0], 0.5f);
    EXPECT_FLOAT_EQ(w[1], 0.25f);
    // Morph before skin on the CPU: rest + sum of weight * displacement.
    const PreparedScene prepared(s, SceneOptions{0, "", {}, false});
    const std::vector<glm::vec3> posed = prepared.cageAt(0.5f);
    ASSERT_EQ(posed.size(), 3u);
    EXPECT_NEAR(glm::length(posed[0] - glm::vec3(0, 0, 0.5f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(posed[1] - glm::vec3(1, 0.5f, 0)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(posed[2] - glm::vec3(0, 1, -0.25f)), 0.0f, 1e-6f);
    // Node weights replace the mesh's defaults at rest.
    const std::string withNode = morphTriangle(",\"weights\":[0,1]");
    const Scene n = loadGltfFromMemory(withNode.data(), withNode.size(), "morph.gltf");
    EXPECT_EQ(poseMorphWeights(n, -1, 0.0f)[0], (std::vector<float>{0.0f, 1.0f}));
}

// Closed lips: two triangles that share an edge's positions at rest. Where their morph
// displacements differ the cage keeps the vertices apart (they must open); where they agree it
// welds them as it welds any seam.
TEST(MorphTargets, VerticesThatTouchAtRestButMoveApartAreNotWelded) {
    Scene s;
    Primitive p;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0.5f, -1, 0}};
    p.normals.assign(6, glm::vec3(0, 0, 1));
    p.faceVertexCounts = {3, 3};
    p.faceVertexIndices = {0, 1, 2, 4, 3, 5};
    p.morphTargets = {{{0, 0, 0}, {0, 0.2f, 0}, {0, 0.2f, 0}, {0, 0, 0}, {0, -0.2f, 0}, {0, -0.2f, 0}}};
    s.meshes.push_back({"lips", {p}, {1.0f}});
    Node n;
    n.mesh = 0;
    s.nodes.push_back(n);
    s.roots = {0};
    EXPECT_EQ(buildCage(s).vertices.size(), 5u);  // vertex 0 and 3 agree (no displacement), 1 and 4 do not
    s.meshes[0].primitives[0].morphTargets[0][4] = {0, 0.2f, 0};
    EXPECT_EQ(buildCage(s).vertices.size(), 4u);
}

TEST(MorphTargets, InconsistentCountsAreRefused) {
    std::string j = morphTriangle(",\"weights\":[1,2,3]");
    EXPECT_NE(loadError(j).find("node 0 has 3 morph weights, but its mesh has 2 morph targets"), std::string::npos)
        << loadError(j);
    j = replaced(morphTriangle(), "\"weights\":[0.5,0]", "\"weights\":[0.5]");
    EXPECT_NE(loadError(j).find("mesh 0 has 1 weights for 2 morph targets"), std::string::npos) << loadError(j);
    j = replaced(morphTriangle(), "{\"bufferView\":4,\"componentType\":5126,\"count\":4",
                 "{\"bufferView\":4,\"componentType\":5126,\"count\":3");
    EXPECT_NE(loadError(j).find("has 3 output values for 2 keys of 2 morph weights"), std::string::npos)
        << loadError(j);
    j = replaced(morphTriangle(), "{\"bufferView\":1,\"componentType\":5126,\"count\":3",
                 "{\"bufferView\":1,\"componentType\":5126,\"count\":2");
    EXPECT_NE(loadError(j).find("morph target 0: POSITION has a different count than the primitive's (3)"),
              std::string::npos)
        << loadError(j);
}

namespace {

class MorphFrame : public test::GpuTest {
protected:
    // Renders `scene` at `level` and time t; the GPU's skinned cage and refined positions against
    // the CPU's morph + skin (posedCage) and PrimvarRefiner, relative to the bounding-box diagonal.
    void expectGpuMatchesCpu(const Scene& scene, int level, float t, const std::string& what) {
        SCOPED_TRACE(what);
        const PreparedScene prepared(scene, SceneOptions{level, "", {}, false});
        Renderer renderer(*context, prepared, 32, 32);
        FrameInputs in = prepared.frameAt(t);
        in.occlusion.threshold = 1.0f;
        in.occlusion.darkThreshold = 0.0f;  // (no darkness to take over the clip first)
        in.occlusion.nearField = 0.0f;
        renderer.render(in);
        const std::vector<glm::vec3> cpu = posedCage(prepared.scene, prepared.cage, prepared.animation, t);
        const std::vector<glm::vec4> gpu = renderer.skinnedCage();
        ASSERT_EQ(cpu.size(), gpu.size());
        const float tolerance = 1e-5f * test::diagonal(cpu);
        for (size_t i = 0; i < cpu.size(); ++i)
            ASSERT_LE(glm::length(cpu[i] - glm::vec3(gpu[i])), tolerance) << "cage vertex " << i;
        const std::vector<glm::vec3> refined = refineOnCpu(prepared.cage, level, cpu);
        const std::vector<glm::vec4> gpuRefined = renderer.refinedPositions();
        ASSERT_EQ(refined.size(), gpuRefined.size());
        for (size_t i = 0; i < refined.size(); ++i)
            ASSERT_LE(glm::length(refined[i] - glm::vec3(gpuRefined[i])), tolerance) << "refined vertex " << i;
    }
};

// The built-in tube with two morph targets on its skinned primitive (a bulge along the tube and a
// twist of its end) and a weights channel in its animation: morph, then skin.
Scene morphedTube() {
    Scene s = builtinScene();
    size_t mesh = 0;
    while (mesh < s.meshes.size() && s.meshes[mesh].name == "ground") ++mesh;
    Primitive& p = s.meshes.at(mesh).primitives.at(0);
    std::vector<glm::vec3> bulge(p.positions.size()), twist(p.positions.size());
    for (size_t v = 0; v < p.positions.size(); ++v) {
        const glm::vec3 q = p.positions[v];
        bulge[v] = 0.1f * std::sin(3.0f * q.x) * glm::vec3(0, 1, 0);
        twist[v] = q.x > 1.0f ? glm::vec3(0, -q.z, q.y) * 0.2f : glm::vec3(0.0f);
    }
    p.morphTargets = {bulge, twist};
    for (size_t k = 1; k < s.meshes[mesh].primitives.size(); ++k)
        s.meshes[mesh].primitives[k].morphTargets.assign(2, std::vector<glm::vec3>(s.meshes[mesh].primitives[k].positions.size()));
    s.meshes[mesh].weights = {0.25f, 0.0f};
    Animation& a = s.animations.at(0);
    a.samplers.push_back(weightsSampler(Interpolation::Linear, {a.start, a.end}, {0, 1, 1, 0.5f}, 2));
    int node = 0;
    while (s.nodes[size_t(node)].mesh != int(mesh)) ++node;
    a.channels.push_back({node, AnimationPath::Weights, int(a.samplers.size()) - 1});
    return s;
}

}  // namespace

TEST_F(MorphFrame, GpuMorphThenSkinMatchesTheCpu) {
    const Scene scene = morphedTube();
    for (int level : {0, 1})
        for (float t : {0.0f, 1.1f, 2.5f}) expectGpuMatchesCpu(scene, level, t, "tube level " + std::to_string(level));
    // The weights move the surface: frames at the same pose with other weights differ.
    const PreparedScene prepared(scene, SceneOptions{0, "", {}, false});
    const std::vector<glm::vec3> a = prepared.cageAt(1.1f);
    Scene still = scene;
    still.animations[0].channels.pop_back();
    const PreparedScene unmorphed(still, SceneOptions{0, "", {}, false});
    const std::vector<glm::vec3> b = unmorphed.cageAt(1.1f);
    float moved = 0.0f;
    for (size_t i = 0; i < a.size(); ++i) moved = std::max(moved, glm::length(a[i] - b[i]));
    EXPECT_GT(moved, 0.02f);
}

TEST_F(MorphFrame, AnimatedMorphCubeFromTheAssimpCorpus) {
    const std::string path = "/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "assimp-testmodels is not installed";
    const Scene scene = loadGltf(path);
    ASSERT_EQ(scene.meshes.at(0).weights.size(), 2u);
    const int animation = findAnimation(scene, "");
    ASSERT_GE(animation, 0);
    const Animation& a = scene.animations[size_t(animation)];
    std::vector<std::vector<glm::vec3>> poses;
    for (float u : {0.0f, 0.3f, 0.6f}) {
        const float t = a.start + u * (a.end - a.start);
        expectGpuMatchesCpu(scene, 1, t, "AnimatedMorphCube t " + std::to_string(t));
        poses.push_back(posedCage(scene, buildCage(scene), animation, t));
    }
    float moved = 0.0f;
    for (size_t i = 0; i < poses[0].size(); ++i) moved = std::max(moved, glm::length(poses[1][i] - poses[2][i]));
    EXPECT_GT(moved, 1e-3f) << "the weights channel does not move the cube";
}
