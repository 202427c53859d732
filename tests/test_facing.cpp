// The `auto` facing rule's classification (openSheetVertices): per connected component, by
// whether the surface has a far side along -normal.
#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>

#include "dao/geometry.h"
#include "dao/occlusion.h"
#include "dao/scene.h"

using namespace dao;

namespace {

// One static primitive as a scene.
Scene sceneOf(Primitive p) {
    Scene s;
    s.name = "facing";
    s.nodes.resize(1);
    s.nodes[0].mesh = 0;
    s.meshes.push_back(Mesh{"m", {std::move(p)}});
    s.roots = {0};
    return s;
}

// Part of a cylinder around the z axis, radius 1, from angle 0 to `turn` (radians), facing away
// from the axis; with turn = 2 pi and shared seam vertices it is an open tube.
Primitive cylinderPiece(float turn, int segments, bool closedAround) {
    Primitive p;
    const int columns = closedAround ? segments : segments + 1;
    for (int r = 0; r <= 4; ++r)
        for (int j = 0; j < columns; ++j) {
            const float a = turn * float(j) / float(segments);
            p.positions.emplace_back(std::cos(a), std::sin(a), float(r));
            p.normals.emplace_back(std::cos(a), std::sin(a), 0.0f);
        }
    for (uint32_t r = 0; r < 4; ++r)
        for (uint32_t j = 0; j < uint32_t(segments); ++j) {
            const uint32_t c = uint32_t(columns);
            const uint32_t j1 = closedAround ? (j + 1) % c : j + 1;
            p.faceVertexCounts.push_back(4);
            p.faceVertexIndices.insert(p.faceVertexIndices.end(), {r * c + j, r * c + j1, (r + 1) * c + j1, (r + 1) * c + j});
        }
    return p;
}

// The share of the cage vertices that openSheetVertices marks, among those `select` picks.
template <class Select>
double sheetShare(const Scene& scene, Select select) {
    const Cage cage = buildCage(scene);
    const std::vector<uint8_t> sheet = openSheetVertices(cage);
    EXPECT_EQ(sheet.size(), cage.vertices.size());
    size_t picked = 0, marked = 0;
    for (size_t v = 0; v < cage.vertices.size(); ++v) {
        if (!select(glm::vec3(cage.vertices[v].restPosition))) continue;
        picked++;
        marked += sheet[v];
    }
    EXPECT_GT(picked, 0u);
    return picked ? double(marked) / double(picked) : -1.0;
}

}  // namespace

TEST(Facing, AClosedBodyAndAnOpenSheetInOnePrimitiveAreToldApart) {
    const Scene s = builtinScene("merged-sphere-plane");
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].primitives.size(), 1u);
    EXPECT_EQ(sheetShare(s, [](glm::vec3 p) { return p.y == 0.0f; }), 1.0) << "the plane casts from both faces";
    EXPECT_EQ(sheetShare(s, [](glm::vec3 p) { return p.y > 0.25f; }), 0.0) << "the sphere from its back faces";
}

TEST(Facing, AnOpenTubeHasAFarSide) {
    EXPECT_EQ(sheetShare(builtinScene("open-tube"), [](glm::vec3 p) { return p.y > 0.25f; }), 0.0);
    EXPECT_EQ(sheetShare(sceneOf(cylinderPiece(2.0f * 3.14159265f, 16, true)), [](glm::vec3) { return true; }), 0.0);
}

TEST(Facing, CurvedSheetsAndFloorsHaveNone) {
    // A half cylinder (a cape, a trough seen from outside): -normal leaves through the open side.
    EXPECT_EQ(sheetShare(sceneOf(cylinderPiece(3.14159265f, 12, false)), [](glm::vec3) { return true; }), 1.0);
    EXPECT_EQ(sheetShare(builtinScene("sphere-plane"), [](glm::vec3 p) { return p.y == 0.0f; }), 1.0);
}

TEST(Facing, AClosedBodyWithAHoleStaysABody) {
    Scene s = builtinScene("sphere-plane");
    Primitive sphere = s.meshes[1].primitives[0];
    // Take out the first 10 quads: an eye socket, a neck opening.
    sphere.faceVertexCounts.erase(sphere.faceVertexCounts.begin(), sphere.faceVertexCounts.begin() + 10);
    sphere.faceVertexIndices.erase(sphere.faceVertexIndices.begin(), sphere.faceVertexIndices.begin() + 40);
    EXPECT_EQ(sheetShare(sceneOf(std::move(sphere)), [](glm::vec3) { return true; }), 0.0);
}

TEST(Facing, EachComponentOfAPrimitiveIsDecidedOnItsOwn) {
    // Two tubes and a half tube in one primitive: only the half tube's vertices are a sheet.
    Primitive a = cylinderPiece(2.0f * 3.14159265f, 16, true);
    Primitive b = cylinderPiece(3.14159265f, 12, false);
    const uint32_t base = uint32_t(a.positions.size());
    for (size_t i = 0; i < b.positions.size(); ++i) {
        a.positions.push_back(b.positions[i] + glm::vec3(5.0f, 0.0f, 0.0f));
        a.normals.push_back(b.normals[i]);
    }
    a.faceVertexCounts.insert(a.faceVertexCounts.end(), b.faceVertexCounts.begin(), b.faceVertexCounts.end());
    for (uint32_t i : b.faceVertexIndices) a.faceVertexIndices.push_back(base + i);
    const Scene s = sceneOf(std::move(a));
    EXPECT_EQ(sheetShare(s, [](glm::vec3 p) { return p.x < 2.0f; }), 0.0);
    EXPECT_EQ(sheetShare(s, [](glm::vec3 p) { return p.x > 3.0f; }), 1.0);
}

namespace {

// The sphere-plane scene's sphere (radius 0.5 at (0, 1, 0)) and a copy scaled by `scale` about
// `centre`, as two meshes of one static scene.
Scene sphereAndCopy(float scale, glm::vec3 centre) {
    const Scene base = builtinScene("sphere-plane");
    Primitive outer = base.meshes[1].primitives.at(0), inner = outer;
    for (glm::vec3& p : inner.positions) p = centre + scale * (p - glm::vec3(0.0f, 1.0f, 0.0f));
    Scene s;
    s.name = "spheres";
    s.nodes.resize(2);
    s.nodes[0].mesh = 0;
    s.nodes[1].mesh = 1;
    s.meshes.push_back(Mesh{"outer", {std::move(outer)}});
    s.meshes.push_back(Mesh{"inner", {std::move(inner)}});
    s.roots = {0, 1};
    return s;
}

std::vector<glm::vec3> restOf(const Cage& cage) {
    std::vector<glm::vec3> p;
    for (const shader::CageVertex& v : cage.vertices) p.emplace_back(v.restPosition);
    return p;
}

}  // namespace

TEST(Buried, ABodyInsideAnotherIsBuriedAndTheOuterOneIsNot) {
    const Cage cage = buildCage(sphereAndCopy(0.5f, glm::vec3(0.0f, 1.0f, 0.0f)));
    for (int level : {0, 1}) {
        const Refinement r = buildRefinement(cage, level);
        const std::vector<glm::vec3> refined = applyStencils(r, restOf(cage));
        const std::vector<uint8_t> buried = buriedVertices(cage, r, restOf(cage));
        ASSERT_EQ(buried.size(), refined.size());
        size_t inner = 0;
        for (size_t v = 0; v < refined.size(); ++v) {
            const float d = glm::length(refined[v] - glm::vec3(0.0f, 1.0f, 0.0f));
            if (d < 0.3f) {
                inner++;
                EXPECT_EQ(buried[v], 1) << "level " << level << " vertex " << v;
            } else {
                EXPECT_EQ(buried[v], 0) << "level " << level << " vertex " << v;
            }
        }
        EXPECT_GT(inner, 100u);
        // Only the asked vertices are tested.
        std::vector<uint8_t> none(refined.size(), 0);
        none[0] = 1;
        const std::vector<uint8_t> some = buriedVertices(cage, r, restOf(cage), none);
        EXPECT_EQ(std::count(some.begin() + 1, some.end(), uint8_t(1)), 0);
    }
}

TEST(Buried, APartPushedHalfwayInIsBuriedOnlyInside) {
    // The copy, radius 0.4, centred on the outer sphere's surface: about half of it inside.
    const Cage cage = buildCage(sphereAndCopy(0.8f, glm::vec3(0.5f, 1.0f, 0.0f)));
    const Refinement r = buildRefinement(cage, 1);
    const std::vector<glm::vec3> refined = applyStencils(r, restOf(cage));
    const std::vector<uint8_t> buried = buriedVertices(cage, r, restOf(cage));
    size_t inside = 0, outside = 0;
    for (size_t v = 0; v < refined.size(); ++v) {
        if (glm::length(refined[v] - glm::vec3(0.5f, 1.0f, 0.0f)) > 0.45f) continue;  // the outer sphere
        const float fromOuterCentre = glm::length(refined[v] - glm::vec3(0.0f, 1.0f, 0.0f));
        // Clearly inside or outside the outer sphere (a refined vertex is buried only when every
        // cage vertex of its stencil is, so the band along the outer surface may go either way).
        if (fromOuterCentre < 0.4f) {
            inside++;
            EXPECT_EQ(buried[v], 1) << v;
        } else if (fromOuterCentre > 0.6f) {
            outside++;
            EXPECT_EQ(buried[v], 0) << v;
        }
    }
    EXPECT_GT(inside, 50u);
    EXPECT_GT(outside, 50u);
}

TEST(Buried, TheHierarchyMarksBuriedLeavesAndTheRefitGivesThemNoArea) {
    const Scene scene = sphereAndCopy(0.5f, glm::vec3(0.0f, 1.0f, 0.0f));
    const Cage cage = buildCage(scene);
    const Refinement r = buildRefinement(cage, 1);
    const std::vector<glm::vec3> positions = applyStencils(r, restOf(cage));
    const std::vector<uint8_t> buried = buriedVertices(cage, r, restOf(cage));
    for (bool drop : {true, false}) {
        HierarchySettings settings;
        settings.dropBuriedEmitters = drop;
        const std::vector<shader::Disk> disks = computeDisks(r, positions);
        Hierarchy h = buildHierarchy(disks, settings, r.openSheet, buried);
        refitGeometry(h, disks);
        float buriedArea = 0.0f, total = 0.0f;
        size_t marked = 0;
        for (uint32_t i = 0; i < h.levels[0].count; ++i) {
            const shader::DiskNode& leaf = h.nodes[h.levels[0].first + i];
            const uint32_t v = shader::nodeVertex(leaf.links);
            marked += shader::nodeIsBuried(leaf.links);
            EXPECT_EQ(shader::nodeIsBuried(leaf.links), drop && buried[v]);
            if (buried[v]) buriedArea += leaf.positionArea.w;
            total += disks[v].positionArea.w;
        }
        float topArea = 0.0f;
        for (uint32_t i = 0; i < h.levels.back().count; ++i) topArea += h.nodes[h.levels.back().first + i].positionArea.w;
        if (drop) {
            EXPECT_GT(marked, 0u);
            EXPECT_EQ(buriedArea, 0.0f);
            EXPECT_LT(topArea, 0.9f * total) << "the clusters' area leaves the buried disks out";
        } else {
            EXPECT_EQ(marked, 0u);
            EXPECT_NEAR(topArea, total, 1e-3f * total);
        }
    }
}
