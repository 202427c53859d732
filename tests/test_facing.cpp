// The `auto` facing rule's classification (openSheetVertices): per connected component, by
// whether the surface has a far side along -normal.
#include <gtest/gtest.h>

#include <cmath>

#include "dao/geometry.h"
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
