// Cage welding and OpenSubdiv refinement on the CPU: counts follow the schemes' rules.
#include <random>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "dao/error.h"
#include "dao/geometry.h"
#include "test_support.h"

using namespace dao;

namespace {

// A static scene with one primitive: the given polygons, no skin.
Scene polygonScene(std::vector<glm::vec3> positions, std::vector<uint32_t> counts, std::vector<uint32_t> indices) {
    Scene s;
    Primitive p;
    p.positions = std::move(positions);
    p.normals.assign(p.positions.size(), glm::vec3(0, 0, 1));
    p.faceVertexCounts = std::move(counts);
    p.faceVertexIndices = std::move(indices);
    s.meshes.push_back({"m", {p}});
    Node n;
    n.mesh = 0;
    s.nodes.push_back(n);
    s.roots = {0};
    return s;
}

// An octahedron given as 8 separate triangles (24 vertices, like a glTF with flat normals), so
// welding must join it back into 6 vertices.
Scene splitOctahedron() {
    const glm::vec3 v[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const uint32_t f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    std::vector<glm::vec3> pos;
    std::vector<uint32_t> counts, idx;
    for (const auto& t : f) {
        for (uint32_t k : t) {
            idx.push_back(static_cast<uint32_t>(pos.size()));
            pos.push_back(v[k]);
        }
        counts.push_back(3);
    }
    return polygonScene(pos, counts, idx);
}

size_t edgeCount(const Refinement& r, uint32_t firstFace, uint32_t faceCount) {
    std::set<std::pair<uint32_t, uint32_t>> edges;
    for (uint32_t i = firstFace; i < firstFace + faceCount; ++i) {
        const glm::uvec4 f = r.faces[i];
        const int n = f.w == DAO_NO_VERTEX ? 3 : 4;
        for (int k = 0; k < n; ++k) {
            uint32_t a = f[k], b = f[(k + 1) % n];
            edges.insert({std::min(a, b), std::max(a, b)});
        }
    }
    return edges.size();
}

}  // namespace

TEST(Cage, WeldsBitIdenticalPositions) {
    const Cage cage = buildCage(splitOctahedron());
    ASSERT_EQ(cage.parts.size(), 1u);
    EXPECT_EQ(cage.vertices.size(), 6u);
    EXPECT_EQ(cage.parts[0].faceCount, 8u);
}

TEST(Cage, DropsFacesDegenerateAfterWelding) {
    // Second triangle repeats a position (vertices 3 and 4 coincide).
    Scene s = polygonScene({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 1, 0}}, {3, 3}, {0, 1, 2, 1, 3, 4});
    const Cage cage = buildCage(s);
    EXPECT_EQ(cage.parts[0].faceCount, 1u);
    EXPECT_EQ(cage.vertices.size(), 3u);  // the unreferenced vertex is gone
}

TEST(Cage, NothingDrawableIsAnInputError) {
    Scene s = polygonScene({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, {3}, {0, 1, 2});
    EXPECT_THROW(buildCage(s), InputError);
}

TEST(Refinement, TooManyRefinedFacesAreRefusedBeforeAnyAllocation) {
    // Resource bound (docs/RELIABILITY.md): at most kMaxRefinedFaces refined faces. A cage whose
    // face list claims 2^17 faces at level 4 (2^25 refined) is refused from its counts alone.
    dao::Cage cage;
    cage.faceVertexCounts.assign(size_t(1) << 17, 4);
    try {
        dao::buildRefinement(cage, 4);
        ADD_FAILURE() << "refined";
    } catch (const dao::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("would make 33554432 faces from 131072 (the limit is 16777216)"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Refinement, LoopCountsFollowTheScheme) {
    const Cage cage = buildCage(splitOctahedron());
    Refinement prev = buildRefinement(cage, 0);
    EXPECT_EQ(prev.vertexCount(), 6u);
    EXPECT_EQ(prev.faces.size(), 8u);
    for (int level = 1; level <= 3; ++level) {
        Refinement r = buildRefinement(cage, level);
        EXPECT_EQ(r.parts[0].scheme, Scheme::Loop);
        const size_t e = edgeCount(prev, 0, static_cast<uint32_t>(prev.faces.size()));
        EXPECT_EQ(r.vertexCount(), prev.vertexCount() + e) << "Loop: V' = V + E at level " << level;
        EXPECT_EQ(r.faces.size(), 4 * prev.faces.size()) << "Loop: F' = 4F at level " << level;
        prev = std::move(r);
    }
}

TEST(Refinement, CatmullClarkCountsForQuads) {
    // A 2x1 grid of quads: V = 6, E = 7, F = 2 -> V' = V + E + F = 15, F' = 4F = 8 quads.
    Scene s = polygonScene({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}}, {4, 4},
                           {0, 1, 4, 3, 1, 2, 5, 4});
    const Cage cage = buildCage(s);
    const Refinement r = buildRefinement(cage, 1);
    EXPECT_EQ(r.parts[0].scheme, Scheme::CatmullClark);
    EXPECT_EQ(r.vertexCount(), 15u);
    EXPECT_EQ(r.faces.size(), 8u);
    for (const glm::uvec4& f : r.faces) EXPECT_NE(f.w, DAO_NO_VERTEX);
    // Boundary corners are interpolated (edge-and-corner): the refined surface keeps (0,0,0).
    std::vector<glm::vec3> cagePos;
    for (const auto& v : cage.vertices) cagePos.emplace_back(v.restPosition);
    const std::vector<glm::vec3> refined = refineOnCpu(cage, 1, cagePos);
    bool corner = false;
    for (const glm::vec3& p : refined) corner |= glm::length(p) < 1e-6f;
    EXPECT_TRUE(corner);
}

TEST(Refinement, StencilsReproducePrimvarRefiner) {
    const Cage cage = buildCage(builtinScene());
    std::vector<glm::vec3> cagePos;
    for (const auto& v : cage.vertices) cagePos.emplace_back(v.restPosition);
    for (int level = 0; level <= 2; ++level) {
        const Refinement r = buildRefinement(cage, level);
        const std::vector<glm::vec3> reference = refineOnCpu(cage, level, cagePos);
        ASSERT_EQ(reference.size(), r.vertexCount());
        float worst = 0.0f;
        for (uint32_t i = 0; i < r.vertexCount(); ++i) {
            glm::vec3 p(0.0f);
            const auto range = r.stencilRanges[i];
            for (uint32_t k = range.begin; k < range.begin + range.count; ++k)
                p += r.stencilWeights[k] * cagePos[r.stencilSources[k]];
            worst = std::max(worst, glm::length(p - reference[i]));
        }
        EXPECT_LE(worst, 1e-5f * test::diagonal(reference)) << "level " << level;
    }
}

TEST(Refinement, ReceiverCarryTakesTheMeanOfTheParentsAVertexLiesBetween) {
    // Coarse receivers: the vertex children of level L - 1 receive, and each other vertex of level
    // L is carried from them: the mean of the parents it lies between (an edge's ends, a face's
    // corners), the subdivision's other parents listed at weight 0. Checked against
    // the level L - 1 faces and Far::PrimvarRefiner's level-L positions, on Catmull-Clark (the
    // tube) and Loop (the octahedron): the parents a vertex weights are the two ends of an edge
    // or the corners of a face of level L - 1, and carrying the level L - 1 positions lands each
    // carried vertex within a quarter of its parents' spacing of its refined position (the
    // subdivision's smoothing).
    for (const Scene& scene : {builtinScene(), splitOctahedron()}) {
        const Cage cage = buildCage(scene);
        std::vector<glm::vec3> cagePos;
        for (const auto& v : cage.vertices) cagePos.emplace_back(v.restPosition);
        EXPECT_EQ(buildRefinement(cage, 0).carry.receivers.size(), cage.vertices.size());
        EXPECT_TRUE(buildRefinement(cage, 0).carry.carried.empty());
        for (int level = 1; level <= 2; ++level) {
            const Refinement coarse = buildRefinement(cage, level - 1), fine = buildRefinement(cage, level);
            const std::vector<glm::vec3> parents = refineOnCpu(cage, level - 1, cagePos);
            const std::vector<glm::vec3> reference = refineOnCpu(cage, level, cagePos);
            const ReceiverCarry& c = fine.carry;
            ASSERT_EQ(c.receivers.size(), coarse.vertexCount()) << "one receiver per vertex of the level above";
            ASSERT_EQ(c.receivers.size() + c.carried.size(), fine.vertexCount());
            // OpenSubdiv lists a part's vertex children first, in the order of their parents.
            std::vector<uint32_t> parentOf(fine.vertexCount(), DAO_NO_VERTEX);
            size_t next = 0;
            for (size_t part = 0; part < fine.parts.size(); ++part)
                for (uint32_t i = 0; i < coarse.parts[part].vertexCount; ++i) {
                    ASSERT_EQ(c.receivers[next++], fine.parts[part].firstVertex + i);
                    parentOf[fine.parts[part].firstVertex + i] = coarse.parts[part].firstVertex + i;
                }
            std::set<std::vector<uint32_t>> edgesAndFaces;  // of level L - 1, sorted corners
            for (const glm::uvec4& f : coarse.faces) {
                const uint32_t corners = f.w == DAO_NO_VERTEX ? 3u : 4u;
                std::vector<uint32_t> face;
                for (uint32_t k = 0; k < corners; ++k) {
                    face.push_back(f[k]);
                    edgesAndFaces.insert({std::min(f[k], f[(k + 1) % corners]), std::max(f[k], f[(k + 1) % corners])});
                }
                std::sort(face.begin(), face.end());
                edgesAndFaces.insert(face);
            }
            std::vector<glm::vec3> carried(fine.vertexCount(), glm::vec3(0.0f));
            for (int axis = 0; axis < 3; ++axis) {
                std::vector<shader::Occlusion> values(fine.vertexCount(), shader::Occlusion{glm::vec4(0, 0, 1, -1)});
                for (uint32_t v : c.receivers) values[v].bentAccessibility.w = parents[parentOf[v]][axis];
                carryToRefined(c, values);
                for (uint32_t v : c.carried) carried[v][axis] = values[v].bentAccessibility.w;
            }
            size_t leftOut = 0;
            for (size_t i = 0; i < c.carried.size(); ++i) {
                const uint32_t v = c.carried[i];
                float weighted = 0.0f, spacing = 0.0f;
                std::vector<uint32_t> between;
                std::vector<float> weights;
                for (uint32_t k = c.ranges[i].begin; k < c.ranges[i].begin + c.ranges[i].count; ++k) {
                    if (c.weights[k] == 0.0f) {
                        ++leftOut;
                        continue;
                    }
                    weighted += c.weights[k];
                    weights.push_back(c.weights[k]);
                    between.push_back(parentOf[c.sources[k]]);
                    spacing = std::max(spacing, glm::length(parents[between.back()] - carried[v]));
                }
                EXPECT_NEAR(weighted, 1.0f, 1e-6f) << "vertex " << v;
                for (float w : weights) EXPECT_EQ(w, 1.0f / float(weights.size())) << "vertex " << v << ": equal weights";
                std::sort(between.begin(), between.end());
                EXPECT_TRUE(edgesAndFaces.count(between)) << "level " << level << " vertex " << v << ": "
                                                          << between.size() << " parents, not an edge or a face";
                EXPECT_LE(glm::length(carried[v] - reference[v]), 0.25f * 2.0f * spacing) << "level " << level << " vertex " << v;
            }
            EXPECT_GT(leftOut, 0u) << "the subdivision's other parents are listed";
        }
    }
}

TEST(Refinement, AdjacencyListsEveryFaceOfEveryVertex) {
    const Cage cage = buildCage(builtinScene());
    const Refinement r = buildRefinement(cage, 1);
    size_t incidences = 0;
    for (const glm::uvec4& f : r.faces) incidences += f.w == DAO_NO_VERTEX ? 3 : 4;
    EXPECT_EQ(r.adjacentFaces.size(), incidences);
    for (uint32_t v = 0; v < r.vertexCount(); ++v) {
        const auto a = r.adjacencyRanges[v];
        ASSERT_GT(a.count, 0u) << "vertex " << v << " has no face";
        for (uint32_t k = a.begin; k < a.begin + a.count; ++k) {
            const glm::uvec4 f = r.faces[r.adjacentFaces[k]];
            EXPECT_TRUE(f.x == v || f.y == v || f.z == v || f.w == v);
            if (k > a.begin) {
                EXPECT_LT(r.adjacentFaces[k - 1], r.adjacentFaces[k]);
            }
        }
    }
}

TEST(Refinement, EveryNearPolygonHasOneOwnerAmongItsCorners) {
    // The near field casts each polygon once, through the one corner that owns it; every face is
    // in exactly one polygon: a quad alone, a triangle alone or with one neighbour.
    for (const Scene& scene : {builtinScene(), splitOctahedron()}) {
        for (int level : {1, 2}) {
            const Refinement r = buildRefinement(buildCage(scene), level);
            std::map<std::vector<uint32_t>, int> cornersOfFace;  // sorted corners -> faces with them
            for (const glm::uvec4& f : r.faces) {
                std::vector<uint32_t> c = {f.x, f.y, f.z};
                if (f.w != DAO_NO_VERTEX) c.push_back(f.w);
                std::sort(c.begin(), c.end());
                cornersOfFace[c]++;
            }
            size_t covered = 0, quadsOfTwo = 0;
            uint32_t most = 0, none = 0;
            for (uint32_t v = 0; v < r.vertexCount(); ++v) {
                const auto a = r.ownedRanges[v];
                most = std::max(most, a.count);
                none += a.count == 0 ? 1 : 0;
                for (uint32_t k = a.begin; k < a.begin + a.count; ++k) {
                    const glm::uvec4 flagged = r.ownedPolygons[k];
                    const glm::uvec4 p(flagged.x, flagged.y, flagged.z, shader::nearCorner(flagged, 3));
                    EXPECT_EQ(flagged.w != DAO_NO_VERTEX && (flagged.w & DAO_JOINED_QUAD_BIT) != 0,
                              p.w != DAO_NO_VERTEX && r.parts[0].scheme == Scheme::Loop);
                    EXPECT_TRUE(p.x == v || p.y == v || p.z == v || p.w == v);
                    std::vector<uint32_t> c = {p.x, p.y, p.z};
                    if (p.w != DAO_NO_VERTEX) c.push_back(p.w);
                    std::sort(c.begin(), c.end());
                    if (cornersOfFace.count(c)) {
                        covered += 1;
                        continue;
                    }
                    // Two triangles a-w-b and b-c-a of the refinement, joined along (a, b).
                    std::vector<uint32_t> t1 = {p.x, p.y, p.z}, t2 = {p.z, p.w, p.x};
                    std::sort(t1.begin(), t1.end());
                    std::sort(t2.begin(), t2.end());
                    ASSERT_TRUE(cornersOfFace.count(t1) && cornersOfFace.count(t2)) << "polygon " << k;
                    covered += 2;
                    quadsOfTwo++;
                }
            }
            EXPECT_EQ(covered, r.faces.size());
            EXPECT_EQ(r.ownedPolygons.size(), r.nearPolygons.size());
            // Quads: about one polygon per vertex, none owning many. Loop's triangles pair up where
            // flat enough (each quad kept by its first triangle's owner, so more vertices own none).
            const bool loop = r.parts[0].scheme == Scheme::Loop;
            EXPECT_LE(most, 4u) << "level " << level;
            EXPECT_LT(none, r.vertexCount() / (loop ? 3 : 10)) << "level " << level;
            if (r.parts[0].scheme == Scheme::Loop && level == 2) {  // (level 1 of the octahedron bends by more)
                EXPECT_GT(quadsOfTwo, r.faces.size() / 4) << "level " << level;
            }
        }
    }
}

TEST(Refinement, JoinedTrianglesCastWhatTheTrianglesCast) {
    // Lambert's formula integrates over the boundary: a joined quad, resolved triangle by triangle
    // for the facing rule (joinedQuadCorners), casts what its two triangles of the refinement cast
    // apart, for every facing rule, from anywhere, also where the pose folds it (the positions are
    // jittered so that the quads bend both ways).
    const Cage cage = buildCage(splitOctahedron());
    const Refinement r = buildRefinement(cage, 2);
    std::vector<glm::vec3> rest;
    for (const auto& v : cage.vertices) rest.emplace_back(v.restPosition);
    std::vector<glm::vec3> q = applyStencils(r, rest);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (glm::vec3& x : q) x += 0.04f * glm::vec3(u(rng), u(rng), u(rng));  // about a tenth of an edge
    std::map<std::vector<uint32_t>, glm::uvec4> faceOfCorners;  // the refinement's own triangles
    for (const glm::uvec4& f : r.faces) {
        std::vector<uint32_t> c = {f.x, f.y, f.z};
        std::sort(c.begin(), c.end());
        faceOfCorners[c] = f;
    }
    auto triangleShadow = [&](glm::vec3 at, glm::vec3 normal, glm::uvec4 f, uint32_t facing) {
        glm::vec3 t[4] = {q[f.x], q[f.y], q[f.z], q[f.z]};
        return shader::polygonShadow(at, normal, t, 3, facing).w;
    };
    int checked = 0, folded = 0, oppositeSides = 0;
    for (const glm::uvec4& flagged : r.nearPolygons) {
        if (!shader::isJoinedQuad(flagged)) continue;
        const glm::uvec4 p(flagged.x, flagged.y, flagged.z, shader::nearCorner(flagged, 3));
        // From a corner of one triangle only, the quad casts the other; from its shared edge, nothing.
        EXPECT_EQ(shader::castPolygon(flagged, p.y), glm::uvec4(p.x, p.z, p.w, DAO_NO_VERTEX));
        EXPECT_EQ(shader::castPolygon(flagged, p.w), glm::uvec4(p.x, p.y, p.z, DAO_NO_VERTEX));
        EXPECT_EQ(shader::castPolygon(flagged, p.x).x, DAO_NO_VERTEX);
        EXPECT_EQ(shader::castPolygon(flagged, p.z).x, DAO_NO_VERTEX);
        EXPECT_EQ(shader::castPolygon(flagged, DAO_VERTEX_MASK), p);
        std::vector<uint32_t> c1 = {p.x, p.z, p.w}, c2 = {p.x, p.y, p.z};  // (a, b, c) and (a, w, b)
        std::sort(c1.begin(), c1.end());
        std::sort(c2.begin(), c2.end());
        ASSERT_TRUE(faceOfCorners.count(c1) && faceOfCorners.count(c2));
        const glm::uvec4 f1 = faceOfCorners[c1], f2 = faceOfCorners[c2];
        const glm::vec3 n1 = glm::cross(q[f1.y] - q[f1.x], q[f1.z] - q[f1.x]);
        const glm::vec3 n2 = glm::cross(q[f2.y] - q[f2.x], q[f2.z] - q[f2.x]);
        folded += glm::dot(glm::normalize(n1), glm::normalize(n2)) < 0.99f ? 1 : 0;
        const glm::vec3 centre = 0.25f * (q[p.x] + q[p.y] + q[p.z] + q[p.w]);
        for (int trial = 0; trial < 6; ++trial) {
            const glm::vec3 at = centre + 0.3f * glm::vec3(u(rng), u(rng), u(rng));
            const float s1 = glm::dot(n1, at - q[f1.x]), s2 = glm::dot(n2, at - q[f2.x]);
            if (std::abs(s1) < 1e-4f * glm::length(n1) || std::abs(s2) < 1e-4f * glm::length(n2)) continue;
            const glm::vec3 normal = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + 1e-3f);
            for (uint32_t facing : {DAO_FACING_FRONT, DAO_FACING_BACK, DAO_FACING_BOTH}) {
                glm::vec3 quad[4] = {q[p.x], q[p.y], q[p.z], q[p.w]};
                uint32_t quadFacing = facing;
                const uint32_t corners = shader::joinedQuadCorners(at, quad[0], quad[1], quad[2], quad[3], quadFacing);
                const float joined = corners == 0 ? 0.0f : shader::polygonShadow(at, normal, quad, corners, quadFacing).w;
                float apart = triangleShadow(at, normal, f1, facing) + triangleShadow(at, normal, f2, facing);
                if (facing == DAO_FACING_BOTH && (s1 > 0.0f) != (s2 > 0.0f)) {
                    apart = triangleShadow(at, normal, f1, facing);  // (documented: only (a, b, c) casts)
                    oppositeSides++;
                }
                ASSERT_NEAR(joined, apart, 2e-5f + 1e-4f * apart) << "facing " << facing;
                checked++;
            }
        }
    }
    EXPECT_GT(checked, 300);
    EXPECT_GT(folded, 10);
    EXPECT_GT(oppositeSides, 5);
}

TEST(Refinement, RefusesSurfacesTooLargeBeforeBuildingThem) {
    // 65,536 quads at level 6 would be 268M faces: refused at once, whatever the memory.
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> counts, indices;
    const uint32_t n = 256;
    for (uint32_t y = 0; y <= n; ++y)
        for (uint32_t x = 0; x <= n; ++x) positions.emplace_back(float(x), float(y), 0.0f);
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            counts.push_back(4);
            indices.insert(indices.end(), {y * (n + 1) + x, y * (n + 1) + x + 1, (y + 1) * (n + 1) + x + 1, (y + 1) * (n + 1) + x});
        }
    const Cage cage = buildCage(polygonScene(positions, counts, indices));
    EXPECT_THROW(buildRefinement(cage, 6), InputError);
    EXPECT_NO_THROW(buildRefinement(cage, 1));
}

TEST(Refinement, RejectsOutOfRangeLevels) {
    const Cage cage = buildCage(splitOctahedron());
    EXPECT_THROW(buildRefinement(cage, -1), InputError);
    EXPECT_THROW(buildRefinement(cage, 7), InputError);
}
