// More than four influences per vertex (issue 13): JOINTS_1/WEIGHTS_1 are kept exactly, and the
// GPU's skin pass matches a CPU skinning with all eight influences, computed here from the file's
// own numbers.
#include <cmath>

#include <gtest/gtest.h>

#include "dao/prepared_scene.h"
#include "dao/renderer.h"
#include "gltf_builder.h"
#include "test_support.h"

using namespace dao;

namespace {

constexpr int kVertices = 6;  // two triangles apart, every vertex its own

// The eight weights of vertex v, summing to 1 (exactly, in float, as a file would hold them).
std::vector<float> weightsOf(int v) {
    std::vector<float> w(8);
    float sum = 0.0f;
    for (int k = 0; k < 7; ++k) {
        w[size_t(k)] = float(1 + ((k + v) % 5)) / 32.0f;
        sum += w[size_t(k)];
    }
    w[7] = 1.0f - sum;
    return w;
}

// Joint k of vertex v (a permutation of 0..7, so every joint appears in both sets).
uint8_t jointOf(int v, int k) { return uint8_t((k + 3 * v) % 8); }

// A mesh of two triangles (no indices) skinned to eight joints (nodes 1..8), each joint translated and turned
// differently, every vertex influenced by all eight.
std::string eightInfluences() {
    test::GltfDoc d;
    const size_t pos = d.append<float>({0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 3, 0, 0, 2, 1, 0});
    std::vector<uint8_t> j0, j1;
    std::vector<float> w0, w1;
    for (int v = 0; v < kVertices; ++v) {
        const std::vector<float> w = weightsOf(v);
        for (int k = 0; k < 4; ++k) {
            j0.push_back(jointOf(v, k));
            j1.push_back(jointOf(v, k + 4));
            w0.push_back(w[size_t(k)]);
            w1.push_back(w[size_t(k + 4)]);
        }
    }
    const size_t joints0 = test::appendValues<uint8_t>(d.bin, j0), joints1 = test::appendValues<uint8_t>(d.bin, j1);
    const size_t weights0 = test::appendValues<float>(d.bin, w0), weights1 = test::appendValues<float>(d.bin, w1);
    const auto view = [](size_t offset, size_t length) {
        return "{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" + std::to_string(length) + "}";
    };
    d.bufferViews = "[" + view(pos, 72) + "," + view(joints0, 24) + "," + view(joints1, 24) + "," + view(weights0, 96) +
                    "," + view(weights1, 96) + "]";
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":6,"type":"VEC3","min":[0,0,0],"max":[3,1,0]},
                      {"bufferView":1,"componentType":5121,"count":6,"type":"VEC4"},
                      {"bufferView":2,"componentType":5121,"count":6,"type":"VEC4"},
                      {"bufferView":3,"componentType":5126,"count":6,"type":"VEC4"},
                      {"bufferView":4,"componentType":5126,"count":6,"type":"VEC4"}])";
    d.meshes = R"([{"primitives":[{"attributes":{"POSITION":0,"JOINTS_0":1,"JOINTS_1":2,"WEIGHTS_0":3,"WEIGHTS_1":4}}]}])";
    std::string nodes = R"([{"mesh":0,"skin":0})";
    for (int k = 0; k < 8; ++k) {
        const float a = 0.2f * float(k + 1), c = std::cos(0.5f * a), s = std::sin(0.5f * a);
        nodes += ",{\"translation\":[" + std::to_string(0.1 * k) + "," + std::to_string(-0.05 * k) + ",0.3],\"rotation\":[0,0," +
                 std::to_string(s) + "," + std::to_string(c) + "]}";
    }
    d.nodes = nodes + "]";
    d.scenes = R"([{"nodes":[0,1,2,3,4,5,6,7,8]}])";
    d.extra = R"(,"skins":[{"joints":[1,2,3,4,5,6,7,8]}])";
    return d.json();
}

}  // namespace

TEST(Influences, EveryJointsAndWeightsSetIsKeptExactly) {
    const std::string json = eightInfluences();
    const Scene s = loadGltfFromMemory(json.data(), json.size(), "eight.gltf");
    const Primitive& p = s.meshes.at(0).primitives.at(0);
    ASSERT_EQ(p.moreJoints.size(), 1u);
    ASSERT_EQ(p.moreWeights.size(), 1u);
    for (int v = 0; v < kVertices; ++v) {
        const std::vector<float> w = weightsOf(v);
        for (int k = 0; k < 4; ++k) {
            EXPECT_EQ(p.joints[size_t(v)][k], jointOf(v, k));
            EXPECT_EQ(p.moreJoints[0][size_t(v)][k], jointOf(v, k + 4));
            EXPECT_EQ(p.weights[size_t(v)][k], w[size_t(k)]);  // bit for bit: they already sum to 1
            EXPECT_EQ(p.moreWeights[0][size_t(v)][k], w[size_t(k + 4)]);
        }
    }
}

class InfluencesOnGpu : public test::GpuTest {};

TEST_F(InfluencesOnGpu, SkinningWithEightInfluencesMatchesTheCpu) {
    const std::string json = eightInfluences();
    const Scene scene = loadGltfFromMemory(json.data(), json.size(), "eight.gltf");
    const PreparedScene prepared(scene, SceneOptions{0, "", {}, false});
    ASSERT_EQ(prepared.cage.vertices.size(), size_t(kVertices));  // no two positions alike: no welding
    Renderer renderer(*context, prepared, 16, 16);
    renderer.render(prepared.frameAt(0.0f));
    const std::vector<glm::vec4> gpu = renderer.skinnedCage();
    // The reference, from the file's numbers: sum over the eight of w_k * world(joint k) * p (the
    // inverse bind matrices are identities).
    const std::vector<glm::mat4> world = poseNodes(scene, -1, 0.0f);
    const glm::vec3 positions[kVertices] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {2, 1, 0}};
    float fourOnlyError = 0.0f;
    for (int v = 0; v < kVertices; ++v) {
        const std::vector<float> w = weightsOf(v);
        glm::vec3 all(0.0f), firstFour(0.0f);
        for (int k = 0; k < 8; ++k) {
            const glm::vec3 q = glm::vec3(world[size_t(1 + jointOf(v, k))] * glm::vec4(positions[v], 1.0f));
            all += w[size_t(k)] * q;
            if (k < 4) firstFour += w[size_t(k)] * q;
        }
        const float wFour = w[0] + w[1] + w[2] + w[3];
        fourOnlyError = std::max(fourOnlyError, glm::length(firstFour / wFour - all));
        // The cage keeps the file's vertex order here (each vertex first used in order).
        EXPECT_LE(glm::length(glm::vec3(gpu.at(size_t(v))) - all), 1e-5f) << "vertex " << v;
    }
    // Four renormalised influences would be far off: the test can tell them apart.
    EXPECT_GT(fourOnlyError, 1e-2f);
}
