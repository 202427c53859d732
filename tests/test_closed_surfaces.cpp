// Closed surfaces in the raster pass: which triangles may have their back faces culled
// (closedOutwardTriangles), the draws split by it (splitClosedDraws), and pictures that do not
// change when the culling is on.
#include <algorithm>
#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "dao/geometry.h"
#include "dao/prepared_scene.h"
#include "dao/renderer.h"
#include "test_support.h"

using namespace dao;

namespace {

// A regular octahedron around `centre`, faces wound outwards (counter-clockwise seen from outside).
void addOctahedron(std::vector<uint32_t>& triangles, std::vector<glm::vec3>& positions, glm::vec3 centre) {
    const uint32_t b = static_cast<uint32_t>(positions.size());
    for (glm::vec3 d : {glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, -1, 0),
                        glm::vec3(0, 0, 1), glm::vec3(0, 0, -1)})
        positions.push_back(centre + d);
    // +x 0, -x 1, +y 2, -y 3, +z 4, -z 5
    const uint32_t faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (const auto& f : faces) triangles.insert(triangles.end(), {b + f[0], b + f[1], b + f[2]});
}

std::vector<uint8_t> flags(const std::vector<uint32_t>& triangles, const std::vector<glm::vec3>& positions) {
    return closedOutwardTriangles(triangles, positions);
}

}  // namespace

TEST(ClosedSurfaces, AnOutwardClosedBodyIsCulledAndNothingElse) {
    std::vector<uint32_t> t;
    std::vector<glm::vec3> p;
    addOctahedron(t, p, glm::vec3(0.0f));
    // The windings really point outwards (a planted inward face would make this test meaningless).
    for (size_t i = 0; i < t.size(); i += 3) {
        const glm::vec3 n = glm::cross(p[t[i + 1]] - p[t[i]], p[t[i + 2]] - p[t[i]]);
        ASSERT_GT(glm::dot(n, p[t[i]] + p[t[i + 1]] + p[t[i + 2]]), 0.0f);
    }
    EXPECT_EQ(flags(t, p), std::vector<uint8_t>(8, 1));

    // Wound inwards (or mirrored, which winds it inwards in world space): its front faces are the inside.
    std::vector<uint32_t> inward = t;
    for (size_t i = 0; i < inward.size(); i += 3) std::swap(inward[i + 1], inward[i + 2]);
    EXPECT_EQ(flags(inward, p), std::vector<uint8_t>(8, 0));
    std::vector<glm::vec3> mirrored = p;
    for (glm::vec3& q : mirrored) q.x = -q.x;
    EXPECT_EQ(flags(t, mirrored), std::vector<uint8_t>(8, 0));

    // A hole: one face missing opens the whole component.
    std::vector<uint32_t> holed(t.begin() + 3, t.end());
    EXPECT_EQ(flags(holed, p), std::vector<uint8_t>(7, 0));

    // One face wound the wrong way: closed, but not consistently wound.
    std::vector<uint32_t> flipped = t;
    std::swap(flipped[1], flipped[2]);
    EXPECT_EQ(flags(flipped, p), std::vector<uint8_t>(8, 0));

    // A fin on an edge (three faces share it): not a closed surface.
    std::vector<glm::vec3> fin = p;
    fin.push_back(glm::vec3(2.0f, 2.0f, 0.0f));
    std::vector<uint32_t> finned = t;
    finned.insert(finned.end(), {0u, 2u, 6u});
    EXPECT_EQ(flags(finned, fin), std::vector<uint8_t>(9, 0));

    // A non-finite position: not judged closed; one elsewhere, in no triangle, changes nothing.
    std::vector<glm::vec3> broken = p;
    broken[4].z = NAN;
    EXPECT_EQ(flags(t, broken), std::vector<uint8_t>(8, 0));
    broken[4].z = INFINITY;
    EXPECT_EQ(flags(t, broken), std::vector<uint8_t>(8, 0));
    std::vector<glm::vec3> unused = p;
    unused.push_back(glm::vec3(NAN));
    EXPECT_EQ(flags(t, unused), std::vector<uint8_t>(8, 1));
}

TEST(ClosedSurfaces, ComponentsAreJudgedApart) {
    std::vector<uint32_t> t;
    std::vector<glm::vec3> p;
    addOctahedron(t, p, glm::vec3(0.0f, 3.0f, 0.0f));
    // An open square sheet under it, in the same triangle list (one primitive, as exporters merge).
    const uint32_t b = static_cast<uint32_t>(p.size());
    p.insert(p.end(), {{-4, 0, -4}, {4, 0, -4}, {4, 0, 4}, {-4, 0, 4}});
    t.insert(t.end(), {b, b + 2, b + 1, b, b + 3, b + 2});
    // A second body, wound inwards.
    std::vector<uint32_t> second;
    addOctahedron(second, p, glm::vec3(5.0f, 3.0f, 0.0f));
    for (size_t i = 0; i < second.size(); i += 3) std::swap(second[i + 1], second[i + 2]);
    t.insert(t.end(), second.begin(), second.end());
    std::vector<uint8_t> expected(8, 1);
    expected.insert(expected.end(), 2, 0);
    expected.insert(expected.end(), 8, 0);
    EXPECT_EQ(flags(t, p), expected);
}

// The merged sphere over a plane (one primitive): the sphere's triangles come first in draws that
// cull, the plane's after them in draws that do not, and every triangle is still drawn once.
TEST(ClosedSurfaces, DrawsAreSplitAndKeepEveryTriangle) {
    const PreparedScene plain(builtinScene("merged-sphere-plane"), SceneOptions{});
    Refinement unsplit = buildRefinement(plain.cage, 1);
    std::vector<std::array<uint32_t, 3>> before, after;
    for (size_t i = 0; i < unsplit.surfaceTriangles.size(); i += 3)
        before.push_back({unsplit.surfaceTriangles[i], unsplit.surfaceTriangles[i + 1], unsplit.surfaceTriangles[i + 2]});
    const Refinement& split = plain.refinement;
    const std::vector<glm::vec3> pos = applyStencils(split, plain.cageAt(plain.start()));
    uint32_t culled = 0, covered = 0;
    for (const SurfaceDraw& d : split.draws) {
        EXPECT_EQ(d.firstIndex, covered);
        covered += d.indexCount;
        for (uint32_t i = d.firstIndex; i < d.firstIndex + d.indexCount; i += 3) {
            after.push_back({split.surfaceTriangles[i], split.surfaceTriangles[i + 1], split.surfaceTriangles[i + 2]});
            // The sphere (y from 0.5 to 1.5) culls, the plane (y = 0) does not.
            float lowest = INFINITY, highest = -INFINITY;
            for (int k = 0; k < 3; ++k) {
                const float y = pos[split.surfacePoints[split.surfaceTriangles[i + k]].vertex].y;
                lowest = std::min(lowest, y);
                highest = std::max(highest, y);
            }
            if (d.cullBackFaces) {
                ++culled;
                EXPECT_GT(lowest, 0.4f);
            } else {
                EXPECT_LT(highest, 0.1f);
            }
        }
    }
    EXPECT_EQ(covered, split.surfaceTriangles.size());
    std::sort(before.begin(), before.end());
    std::sort(after.begin(), after.end());
    EXPECT_EQ(before, after);
    EXPECT_GT(culled, 0u);
    EXPECT_LT(culled * 3, covered);
}

// What the culling may not change: the picture. CesiumMan (closed, when the shared models are
// there) and the merged sphere over a plane, shaded, with the back faces of closed bodies culled
// and with every face drawn. A face culled that a camera sees (a wrong winding rule, a body judged
// closed that is open) shows as a hole of many pixels.
class ClosedSurfacesOnScreen : public test::GpuTest {
protected:
    static constexpr uint32_t kWidth = 160, kHeight = 120;

    std::vector<uint8_t> shaded(const PreparedScene& prepared, float t) {
        Renderer renderer(*context, prepared, kWidth, kHeight);
        FrameInputs in = prepared.frameAt(t, float(kWidth) / float(kHeight));
        renderer.render(in);
        return renderer.pixels();
    }

    void expectSamePicture(Scene scene, int subdiv, float t) {
        SceneOptions options;
        options.subdiv = subdiv;
        const PreparedScene culled(std::move(scene), options);
        PreparedScene unculled = culled;
        size_t culledDraws = 0;
        for (SurfaceDraw& d : unculled.refinement.draws) {
            culledDraws += d.cullBackFaces ? 1 : 0;
            d.cullBackFaces = false;
        }
        ASSERT_GT(culledDraws, 0u) << "nothing is culled: the test would prove nothing";
        const std::vector<uint8_t> a = shaded(culled, t), b = shaded(unculled, t);
        ASSERT_EQ(a.size(), b.size());
        size_t differing = 0, covered = 0;  // covered: not the background (the corner pixel's colour)
        for (size_t i = 0; i < a.size(); i += 4) {
            int d = 0;
            for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a[i + c]) - int(b[i + c])));
            differing += d > 2 ? 1 : 0;
            covered += a[i] != a[0] || a[i + 1] != a[1] || a[i + 2] != a[2] ? 1 : 0;
        }
        // (The corner shows the background or the floor: the bodies must cover a few per cent.)
        EXPECT_GT(covered, a.size() / 4 / 50) << "the picture is nearly empty";
        // Only silhouette pixels, where a back face and a front face meet at equal depth, may differ.
        EXPECT_LE(differing, a.size() / 4 / 500) << differing << " pixels differ";
    }
};

TEST_F(ClosedSurfacesOnScreen, CullingBackFacesOfClosedBodiesChangesNoPixel) {
    expectSamePicture(builtinScene("merged-sphere-plane"), 1, 0.0f);
    const std::string cesium = test::sharedModel("CesiumMan");
    if (!cesium.empty()) expectSamePicture(loadGltf(cesium), 1, 1.0f);
}

// glTF: a node whose world matrix has a negative determinant mirrors its mesh, and its triangles
// wind clockwise. The cage winds them back, so a mirrored body's disk normals point out of it and
// it counts as a closed body wound outwards, like its unmirrored twin.
TEST(ClosedSurfaces, AMirroredInstanceWindsOutwards) {
    Primitive octahedron;
    std::vector<uint32_t> t;
    addOctahedron(t, octahedron.positions, glm::vec3(0.0f));
    octahedron.normals = octahedron.positions;
    octahedron.faceVertexCounts.assign(8, 3u);
    octahedron.faceVertexIndices = t;
    Scene scene;
    scene.name = "mirrored twins";
    scene.meshes.push_back(Mesh{"octahedron", {octahedron}});
    scene.nodes.resize(3);
    scene.nodes[0].children = {1, 2};
    for (int k = 1; k <= 2; ++k) {
        scene.nodes[k].parent = 0;
        scene.nodes[k].mesh = 0;
    }
    scene.nodes[1].translation = glm::vec3(-3.0f, 0.0f, 0.0f);
    scene.nodes[2].translation = glm::vec3(3.0f, 0.0f, 0.0f);
    scene.nodes[2].scale = glm::vec3(-1.0f, 1.0f, 2.0f);  // mirrored in x, stretched in z
    scene.roots = {0};
    const PreparedScene prepared(scene, SceneOptions{});  // subdiv 1
    const Refinement& r = prepared.refinement;
    const std::vector<glm::vec3> pos = applyStencils(r, prepared.cageAt(prepared.start()));
    const std::vector<shader::Disk> disks = computeDisks(r, pos);
    ASSERT_EQ(r.parts.size(), 2u);
    for (const RefinedPart& part : r.parts) {
        glm::vec3 centre(0.0f);
        for (uint32_t v = part.firstVertex; v < part.firstVertex + part.vertexCount; ++v) centre += pos[v];
        centre /= float(part.vertexCount);
        for (uint32_t v = part.firstVertex; v < part.firstVertex + part.vertexCount; ++v)
            EXPECT_GT(glm::dot(glm::vec3(disks[v].normal), pos[v] - centre), 0.0f) << "vertex " << v << " of the instance at x = " << centre.x;
    }
    size_t culled = 0;
    for (const SurfaceDraw& d : r.draws) culled += d.cullBackFaces ? d.indexCount : 0;
    EXPECT_EQ(culled, r.surfaceTriangles.size()) << "both bodies are closed and wound outwards";
    // Both are bodies for the facing rule too (judged in mesh space, where the mirror is undone).
    EXPECT_EQ(r.openSheet, std::vector<uint8_t>(r.vertexCount(), 0));
}
