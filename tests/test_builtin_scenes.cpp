// Tests of the built-in scenes by name (dao::builtinScene(name)) and of dao::addGroundPlane: every
// cage is welded and manifold with outward faces, skins are normalised, the exact sphere-plane
// set-up holds, and the hand's fingers come to rest on the palm without sinking into it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "dao/error.h"
#include "dao/scene.h"

namespace {

using Key = std::tuple<uint32_t, uint32_t, uint32_t>;

Key bitsOf(const glm::vec3& p) {
    uint32_t b[3];
    std::memcpy(b, &p, sizeof b);
    return {b[0], b[1], b[2]};
}

// Directed edge (a, b) -> number of faces using it.
std::map<std::pair<uint32_t, uint32_t>, int> directedEdges(const dao::Primitive& p) {
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    size_t offset = 0;
    for (uint32_t count : p.faceVertexCounts) {
        for (uint32_t k = 0; k < count; ++k)
            ++edges[{p.faceVertexIndices[offset + k], p.faceVertexIndices[offset + (k + 1) % count]}];
        offset += count;
    }
    return edges;
}

// The volume enclosed by a closed surface, positive when its faces wind counter-clockwise seen
// from outside (the divergence theorem over a fan triangulation of each face).
double signedVolume(const dao::Primitive& p) {
    double volume = 0.0;
    size_t offset = 0;
    for (uint32_t count : p.faceVertexCounts) {
        const glm::dvec3 a(p.positions[p.faceVertexIndices[offset]]);
        for (uint32_t k = 1; k + 1 < count; ++k) {
            const glm::dvec3 b(p.positions[p.faceVertexIndices[offset + k]]);
            const glm::dvec3 c(p.positions[p.faceVertexIndices[offset + k + 1]]);
            volume += glm::dot(a, glm::cross(b, c)) / 6.0;
        }
        offset += count;
    }
    return volume;
}

bool isGround(const dao::Mesh& mesh) { return mesh.name == "ground"; }
// Surfaces that are neither a ground nor closed: the open pipe, the sphere merged with its ground, the wall.
bool isOpenSurface(const dao::Mesh& mesh) {
    return mesh.name == "pipe" || mesh.name == "sphere and ground" || mesh.name == "wall";
}

// The structural checks of the brief for one primitive: polygons, indices, welding, manifold and
// orientation (closed surfaces), open grids facing up (grounds), normalised skin weights.
void expectGoodPrimitive(const dao::Primitive& p, bool ground, bool skinned, bool openSurface = false) {
    ASSERT_FALSE(p.positions.empty());
    ASSERT_EQ(p.normals.size(), p.positions.size());
    size_t total = 0;
    for (uint32_t c : p.faceVertexCounts) {
        ASSERT_TRUE(c == 3 || c == 4) << c;
        total += c;
    }
    ASSERT_EQ(total, p.faceVertexIndices.size());
    for (uint32_t i : p.faceVertexIndices) ASSERT_LT(i, p.positions.size());

    std::set<Key> seen;
    for (const glm::vec3& q : p.positions)
        EXPECT_TRUE(seen.insert(bitsOf(q)).second) << "repeated position " << q.x << " " << q.y << " " << q.z;
    for (const glm::vec3& n : p.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);

    // Every vertex is used, and every directed edge at most once (consistent orientation). On a
    // closed surface each edge's reverse is used too; on a ground only its outer boundary is open.
    std::vector<bool> used(p.positions.size(), false);
    for (uint32_t i : p.faceVertexIndices) used[i] = true;
    EXPECT_EQ(std::count(used.begin(), used.end(), false), 0) << "unreferenced vertices";
    const auto edges = directedEdges(p);
    size_t open = 0;
    for (const auto& [edge, uses] : edges) {
        EXPECT_EQ(uses, 1) << "directed edge " << edge.first << " -> " << edge.second;
        if (edges.count({edge.second, edge.first}) == 0) ++open;
    }
    if (ground) {
        EXPECT_GT(open, 0u);
        for (const glm::vec3& n : p.normals) EXPECT_EQ(n, glm::vec3(0, 1, 0));
        const float y = p.positions[0].y;
        for (const glm::vec3& q : p.positions) EXPECT_EQ(q.y, y);
        // Open edges run along the grid's bounding rectangle only.
        glm::vec2 lo(INFINITY), hi(-INFINITY);
        for (const glm::vec3& q : p.positions) {
            lo = glm::min(lo, glm::vec2(q.x, q.z));
            hi = glm::max(hi, glm::vec2(q.x, q.z));
        }
        const auto onRim = [&](glm::vec3 q) { return q.x == lo.x || q.x == hi.x || q.z == lo.y || q.z == hi.y; };
        for (const auto& edge : edges) {
            const auto [a, b] = edge.first;
            if (edges.count({b, a}) == 0) {
                EXPECT_TRUE(onRim(p.positions[a]) && onRim(p.positions[b])) << "open edge inside the ground";
            }
        }
    } else {
        if (openSurface) {
            EXPECT_GT(open, 0u);
        } else {
            EXPECT_EQ(open, 0u) << "a closed surface has boundary edges";
            EXPECT_GT(signedVolume(p), 0.0) << "faces wind inward";
        }
        // Each face's (Newell) normal agrees with its vertex normals.
        size_t offset = 0;
        for (uint32_t count : p.faceVertexCounts) {
            glm::vec3 newell(0.0f), normal(0.0f);
            for (uint32_t k = 0; k < count; ++k) {
                const uint32_t a = p.faceVertexIndices[offset + k], b = p.faceVertexIndices[offset + (k + 1) % count];
                newell += glm::cross(p.positions[a], p.positions[b]);
                normal += p.normals[a];
            }
            EXPECT_GT(glm::dot(glm::normalize(newell), glm::normalize(normal)), 0.5f);
            offset += count;
        }
    }
    if (skinned) {
        ASSERT_EQ(p.joints.size(), p.positions.size());
        ASSERT_EQ(p.weights.size(), p.positions.size());
        for (const glm::vec4& w : p.weights) {
            EXPECT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-6f);
            EXPECT_TRUE(w.x >= 0 && w.y >= 0 && w.z >= 0 && w.w >= 0);
        }
    }
}

// Posed positions of one primitive of one instance.
std::vector<glm::vec3> posed(const dao::Scene& s, const dao::Instance& inst, const dao::Primitive& p,
                             const std::vector<glm::mat4>& world) {
    const auto palette = dao::instancePalette(s, inst, world);
    std::vector<glm::vec3> out;
    for (size_t v = 0; v < p.positions.size(); ++v) {
        const glm::uvec4 j = p.joints.empty() ? glm::uvec4(0) : p.joints[v];
        const glm::vec4 w = p.weights.empty() ? glm::vec4(1, 0, 0, 0) : p.weights[v];
        out.push_back(dao::skinPoint(palette, j, w, p.positions[v]));
    }
    return out;
}

TEST(BuiltinScenes, NamesStartWithTheTube) {
    const auto names = dao::builtinSceneNames();
    ASSERT_GE(names.size(), 4u);
    EXPECT_EQ(names.front(), "tube");
    for (const char* n : {"sphere-plane", "ball-bowl", "hand"})
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(BuiltinScenes, EveryScenesCageIsWeldedManifoldAndOutward) {
    for (const std::string& name : dao::builtinSceneNames()) {
        SCOPED_TRACE(name);
        const dao::Scene s = dao::builtinScene(name);
        const auto instances = dao::sceneInstances(s);
        ASSERT_FALSE(instances.empty());
        size_t vertices = 0;
        for (const dao::Instance& inst : instances) {
            const dao::Mesh& mesh = s.meshes[size_t(inst.mesh)];
            for (const dao::Primitive& p : mesh.primitives) {
                SCOPED_TRACE(mesh.name);
                expectGoodPrimitive(p, isGround(mesh), inst.skin >= 0, isOpenSurface(mesh));
                if (inst.skin >= 0) {
                    for (const glm::uvec4& j : p.joints)
                        for (int c = 0; c < 4; ++c) EXPECT_LT(j[c], s.skins[size_t(inst.skin)].joints.size());
                }
                vertices += p.positions.size();
            }
        }
        EXPECT_LE(vertices, 2500u) << "cage larger than intended";
        // The rest pose reproduces the bind positions.
        const auto world = dao::poseNodes(s, -1, 0.0f);
        for (const dao::Instance& inst : instances)
            for (const dao::Primitive& p : s.meshes[size_t(inst.mesh)].primitives) {
                const auto q = posed(s, inst, p, world);
                for (size_t v = 0; v < q.size(); ++v) ASSERT_LT(glm::length(q[v] - p.positions[v]), 1e-5f);
            }
    }
}

TEST(BuiltinScenes, TubeIsTheDefaultScene) {
    const dao::Scene a = dao::builtinScene("tube"), b = dao::builtinScene();
    ASSERT_EQ(a.meshes.size(), b.meshes.size());
    for (size_t m = 0; m < a.meshes.size(); ++m) {
        const auto &pa = a.meshes[m].primitives.at(0).positions, &pb = b.meshes[m].primitives.at(0).positions;
        ASSERT_EQ(pa.size(), pb.size());
        EXPECT_EQ(0, std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(glm::vec3)));
    }
}

TEST(BuiltinScenes, AreDeterministic) {
    for (const std::string& name : dao::builtinSceneNames()) {
        const dao::Scene a = dao::builtinScene(name), b = dao::builtinScene(name);
        ASSERT_EQ(a.meshes.size(), b.meshes.size()) << name;
        for (size_t m = 0; m < a.meshes.size(); ++m)
            for (size_t i = 0; i < a.meshes[m].primitives.size(); ++i) {
                const auto &pa = a.meshes[m].primitives[i], &pb = b.meshes[m].primitives[i];
                ASSERT_EQ(pa.positions.size(), pb.positions.size());
                EXPECT_EQ(0, std::memcmp(pa.positions.data(), pb.positions.data(),
                                         pa.positions.size() * sizeof(glm::vec3)))
                    << name;
                EXPECT_EQ(pa.faceVertexIndices, pb.faceVertexIndices) << name;
            }
    }
}

TEST(BuiltinScenes, UnknownNameThrowsListingTheNames) {
    try {
        dao::builtinScene("teapot");
        FAIL() << "no exception";
    } catch (const dao::InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("teapot"), std::string::npos) << what;
        for (const std::string& n : dao::builtinSceneNames()) EXPECT_NE(what.find(n), std::string::npos) << what;
    }
    EXPECT_THROW(dao::builtinScene(""), dao::InputError);
}

TEST(BuiltinScenes, SpherePlaneIsTheExactCase) {
    const dao::Scene s = dao::builtinScene("sphere-plane");
    EXPECT_TRUE(s.animations.empty());
    EXPECT_TRUE(s.skins.empty());
    const dao::Primitive *plane = nullptr, *sphere = nullptr;
    for (const dao::Mesh& m : s.meshes) (isGround(m) ? plane : sphere) = &m.primitives.at(0);
    ASSERT_TRUE(plane && sphere);
    EXPECT_NE(std::find(plane->positions.begin(), plane->positions.end(), glm::vec3(0.0f)), plane->positions.end());
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& q : plane->positions) lo = glm::min(lo, q), hi = glm::max(hi, q);
    EXPECT_EQ(lo.y, 0.0f);
    EXPECT_EQ(hi.y, 0.0f);
    EXPECT_GE(std::min({-lo.x, hi.x, -lo.z, hi.z}), 10.0f) << "plane half-size below 20 R";
    // The plane is finer at the centre than at its edges.
    float nearest = INFINITY, farthest = 0.0f;
    for (const glm::vec3& q : plane->positions)
        if (q.z == 0.0f && q.x > 0.0f) nearest = std::min(nearest, q.x), farthest = std::max(farthest, q.x);
    EXPECT_LT(nearest, 0.1f);
    float belowEdge = -INFINITY;
    for (const glm::vec3& q : plane->positions)
        if (q.z == 0.0f && q.x < farthest) belowEdge = std::max(belowEdge, q.x);
    EXPECT_GT(farthest - belowEdge, 10.0f * nearest);

    float lowest = INFINITY;
    for (const glm::vec3& q : sphere->positions) {
        lowest = std::min(lowest, q.y);
        EXPECT_NEAR(glm::length(q - glm::vec3(0, 1, 0)), 0.5f, 1e-6f);
    }
    EXPECT_EQ(lowest, 0.5f);
    EXPECT_NE(std::find(sphere->positions.begin(), sphere->positions.end(), glm::vec3(0, 0.5f, 0)),
              sphere->positions.end());
}

TEST(BuiltinScenes, BallRestsInTheBowlOnTheGround) {
    const dao::Scene s = dao::builtinScene("ball-bowl");
    std::map<std::string, const dao::Primitive*> parts;
    for (const dao::Mesh& m : s.meshes) parts[m.name] = &m.primitives.at(0);
    ASSERT_TRUE(parts.count("ground") && parts.count("bowl") && parts.count("ball"));
    const auto lowestY = [](const dao::Primitive* p) {
        float y = INFINITY;
        for (const glm::vec3& q : p->positions) y = std::min(y, q.y);
        return y;
    };
    const float ground = parts["ground"]->positions.at(0).y;
    const float bowlBottom = lowestY(parts["bowl"]), ballBottom = lowestY(parts["ball"]);
    EXPECT_GT(bowlBottom, ground);
    EXPECT_LT(bowlBottom - ground, 0.01f) << "the bowl does not rest on the ground";
    // The bowl's inner bottom: the highest vertex on its axis.
    float innerBottom = -INFINITY;
    for (const glm::vec3& q : parts["bowl"]->positions)
        if (q.x == 0.0f && q.z == 0.0f) innerBottom = std::max(innerBottom, q.y);
    EXPECT_GT(ballBottom, innerBottom);
    EXPECT_LT(ballBottom - innerBottom, 0.01f) << "the ball does not touch the bowl";
    // The bowl's walls are spheres about C on the axis: the outer radius is its widest ring, the
    // inner one reaches down to the inner bottom. Below C every ball vertex lies inside the inner
    // sphere (no interpenetration); the ball stands out above the rim.
    float outer = 0.0f, rim = -INFINITY, ballTop = -INFINITY;
    for (const glm::vec3& q : parts["bowl"]->positions) {
        outer = std::max(outer, std::hypot(q.x, q.z));
        rim = std::max(rim, q.y);
    }
    const glm::vec3 centre(0.0f, bowlBottom + outer, 0.0f);
    const float inner = centre.y - innerBottom;
    EXPECT_GT(inner, 0.8f * outer);
    EXPECT_LT(inner, outer);
    for (const glm::vec3& q : parts["ball"]->positions) {
        ballTop = std::max(ballTop, q.y);
        if (q.y < centre.y) {
            EXPECT_LT(glm::length(q - centre), inner);
        }
    }
    EXPECT_GT(ballTop, rim);
}

// The hand: palm = primitive 0, fingers = primitives 1..4 of mesh "hand".
struct HandFixture : ::testing::Test {
    void SetUp() override {
        scene = dao::builtinScene("hand");
        ASSERT_EQ(scene.animations.size(), 1u);
        ASSERT_EQ(scene.skins.size(), 1u);
        anim = dao::findAnimation(scene, "curl");
        const auto instances = dao::sceneInstances(scene);
        ASSERT_EQ(instances.size(), 1u);
        instance = instances[0];
        ASSERT_EQ(instance.skin, 0);
        const dao::Mesh& mesh = scene.meshes[size_t(instance.mesh)];
        ASSERT_EQ(mesh.primitives.size(), 5u);
        // The palm's top is its highest rest vertex; its flat area is where the top vertices are.
        const dao::Primitive& palm = mesh.primitives[0];
        top = -INFINITY;
        for (const glm::vec3& q : palm.positions) top = std::max(top, q.y);
        lo = glm::vec2(INFINITY), hi = glm::vec2(-INFINITY);
        for (const glm::vec3& q : palm.positions)
            if (q.y == top) lo = glm::min(lo, glm::vec2(q.x, q.z)), hi = glm::max(hi, glm::vec2(q.x, q.z));
        glm::vec3 a(INFINITY), b(-INFINITY);
        for (const dao::Primitive& p : mesh.primitives)
            for (const glm::vec3& q : p.positions) a = glm::min(a, q), b = glm::max(b, q);
        size = std::max({b.x - a.x, b.y - a.y, b.z - a.z});
    }
    // Lowest height above the palm's top of the fingertip vertices (those that follow the DIP
    // joint, each finger's last) over the palm's flat area at time t; INFINITY when none is over it.
    float fingertipClearance(float t) const {
        const auto world = dao::poseNodes(scene, anim, t);
        const dao::Mesh& mesh = scene.meshes[size_t(instance.mesh)];
        float clearance = INFINITY;
        for (size_t f = 1; f < mesh.primitives.size(); ++f) {
            const dao::Primitive& p = mesh.primitives[f];
            const uint32_t dip = uint32_t(3 * f);
            const auto q = posed(scene, instance, p, world);
            for (size_t v = 0; v < q.size(); ++v) {
                const bool tip = p.joints[v].x == dip || (p.joints[v].y == dip && p.weights[v].y >= 0.5f);
                if (!tip || q[v].x < lo.x || q[v].x > hi.x || q[v].z < lo.y || q[v].z > hi.y) continue;
                clearance = std::min(clearance, q[v].y - top);
            }
        }
        return clearance;
    }
    dao::Scene scene;
    int anim = -1;
    dao::Instance instance;
    float top = 0.0f, size = 0.0f;
    glm::vec2 lo, hi;
};

TEST_F(HandFixture, SkeletonAndCurl) {
    const dao::Skin& skin = scene.skins[0];
    EXPECT_EQ(skin.joints.size(), 13u);  // wrist + 3 per finger
    EXPECT_EQ(scene.nodes[size_t(skin.joints[0])].parent, scene.roots.at(0));
    const dao::Animation& a = scene.animations[size_t(anim)];
    EXPECT_EQ(a.start, 0.0f);
    EXPECT_NEAR(a.end, 3.0f, 0.5f);
    for (const dao::AnimationSampler& sm : a.samplers) EXPECT_EQ(sm.interpolation, dao::Interpolation::Linear);
    for (const dao::AnimationChannel& c : a.channels) EXPECT_EQ(c.path, dao::AnimationPath::Rotation);
    // The clip loops: start and end poses agree.
    const auto first = dao::poseNodes(scene, anim, a.start), last = dao::poseNodes(scene, anim, a.end);
    for (size_t i = 0; i < first.size(); ++i)
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) EXPECT_NEAR(first[i][c][r], last[i][c][r], 1e-5f);
    EXPECT_GT(size, 1.5f);
    EXPECT_LT(size, 2.5f);
}

TEST_F(HandFixture, FingertipsRestOnThePalmAtThePeak) {
    ASSERT_GT(hi.x, lo.x);
    EXPECT_TRUE(std::isinf(fingertipClearance(0.0f))) << "fingertips over the palm while straight";
    const float peak = fingertipClearance(1.5f);
    EXPECT_LT(peak, 0.05f * size) << "fingertips do not reach the palm";
    EXPECT_GE(peak, 0.0f) << "fingertips sink into the palm";
    for (float t = 0.0f; t <= 3.0f; t += 0.05f)
        EXPECT_GT(fingertipClearance(t), -0.02f * size) << "t = " << t;
}

TEST(AddGroundPlane, AddsOneInstanceBelowTheBounds) {
    dao::Scene s = dao::builtinScene("hand");
    const size_t before = dao::sceneInstances(s).size();
    const glm::vec3 lo(-1.0f, 0.5f, -2.0f), hi(3.0f, 2.0f, 1.0f);
    dao::addGroundPlane(s, lo, hi);
    const auto after = dao::sceneInstances(s);
    ASSERT_EQ(after.size(), before + 1);
    const dao::Instance& g = after.back();
    EXPECT_EQ(g.skin, -1);
    const dao::Primitive& p = s.meshes[size_t(g.mesh)].primitives.at(0);
    expectGoodPrimitive(p, true, false);
    EXPECT_GE(p.faceVertexCounts.size(), 40u * 40u);
    EXPECT_LE(p.faceVertexCounts.size(), 60u * 60u);
    const auto world = dao::poseNodes(s, -1, 0.0f);
    glm::vec3 a(INFINITY), b(-INFINITY);
    for (const glm::vec3& q : posed(s, g, p, world)) a = glm::min(a, q), b = glm::max(b, q);
    EXPECT_LT(b.y, lo.y);
    EXPECT_NEAR(b.y, lo.y - 0.001f * 4.0f, 1e-5f);
    EXPECT_NEAR(a.x, 1.0f - 3.0f, 1e-5f);
    EXPECT_NEAR(b.x, 1.0f + 3.0f, 1e-5f);
    EXPECT_NEAR(a.z, -0.5f - 2.25f, 1e-5f);
    EXPECT_NEAR(b.z, -0.5f + 2.25f, 1e-5f);
    EXPECT_EQ(p.normals.at(0), glm::vec3(0, 1, 0));
    EXPECT_THROW(dao::addGroundPlane(s, glm::vec3(1.0f), glm::vec3(0.0f)), dao::InputError);
    EXPECT_THROW(dao::addGroundPlane(s, glm::vec3(0.0f), glm::vec3(INFINITY)), dao::InputError);
}

}  // namespace
