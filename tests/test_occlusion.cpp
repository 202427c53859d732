// Occlusion math and the disk hierarchy on the CPU: exact cases, hierarchy structure, hierarchy
// against brute force, and pass 2 using each emitter's own pass-1 accessibility.
#include <array>
#include <cmath>
#include <cstdio>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "dao/occlusion.h"
#include "test_support.h"

using namespace dao;

namespace {

shader::Disk disk(glm::vec3 p, glm::vec3 n, float area) {
    shader::Disk d;
    d.positionArea = glm::vec4(p, area);
    d.normal = glm::vec4(glm::normalize(n), 0.0f);
    return d;
}

// Sum of emitterShadow over `emitters` for one receiver (direct, no hierarchy).
float shadowSum(const shader::Disk& r, const std::vector<shader::Disk>& emitters, Kernel kernel, Facing facing) {
    float sum = 0.0f;
    for (const shader::Disk& e : emitters)
        sum += shader::emitterShadow(glm::vec3(r.positionArea), glm::vec3(r.normal), glm::vec3(e.positionArea),
                                     glm::vec3(e.normal), e.positionArea.w, uint32_t(kernel), uint32_t(facing)).w;
    return sum;
}

// Tiny disks covering a sphere of radius `radius` around `center` (equal-area latitude bands),
// normals outward (or inward).
std::vector<shader::Disk> sphereOfDisks(glm::vec3 center, float radius, int bands, bool inward) {
    std::vector<shader::Disk> out;
    const float pi = 3.14159265358979f;
    for (int b = 0; b < bands; ++b) {
        const float z0 = 1.0f - 2.0f * b / bands, z1 = 1.0f - 2.0f * (b + 1) / bands;
        const float z = 0.5f * (z0 + z1), ring = std::sqrt(std::max(0.0f, 1.0f - z * z));
        const int count = std::max(3, int(std::round(2.0f * pi * ring * bands / 2.0f)));
        const float area = 4.0f * pi * radius * radius / bands / count;
        for (int i = 0; i < count; ++i) {
            const float phi = 2.0f * pi * (i + 0.5f * (b % 2)) / count;
            const glm::vec3 n(ring * std::cos(phi), z, ring * std::sin(phi));
            out.push_back(disk(center + radius * n, inward ? -n : n, area));
        }
    }
    return out;
}

std::vector<shader::Disk> builtinDisks(int level, Refinement* refinementOut = nullptr, float time = 1.5f) {
    const Scene scene = builtinScene();
    const Cage cage = buildCage(scene);
    Refinement r = buildRefinement(cage, level);
    const std::vector<glm::vec3> posed = skinCage(cage, scenePalette(scene, cage, poseNodes(scene, 0, time)));
    std::vector<shader::Disk> disks = computeDisks(r, applyStencils(r, posed));
    if (refinementOut) *refinementOut = std::move(r);
    return disks;
}

/// The darkness that OcclusionSettings::darkThreshold (on by default) reads, for builtinDisks's
/// tube: computeDarkness at its one pose at `time` (the clip's darkness, fixed over the frames a
/// test compares). Refits `h` to that pose.
std::vector<float> builtinDarkness(Hierarchy& h, const Refinement& r, float time = 1.5f) {
    const Scene scene = builtinScene();
    const Cage cage = buildCage(scene);
    return computeDarkness(h, r, {skinCage(cage, scenePalette(scene, cage, poseNodes(scene, 0, time)))});
}

}  // namespace

TEST(Kernels, FormFactorIsExactOnTheAxisOfACoaxialDisk) {
    // A disk of radius a at distance d facing the receiver: a^2 / (a^2 + d^2), exactly.
    for (float a : {0.3f, 1.0f, 2.5f})
        for (float d : {0.5f, 1.0f, 4.0f}) {
            const shader::Disk r = disk({0, 0, 0}, {0, 1, 0}, 1e-6f);
            const shader::Disk e = disk({0, d, 0}, {0, -1, 0}, 3.14159265f * a * a);
            EXPECT_NEAR(shadowSum(r, {e}, Kernel::FormFactor, Facing::Front), a * a / (a * a + d * d), 1e-6f);
            EXPECT_EQ(shadowSum(r, {e}, Kernel::FormFactor, Facing::Back), 0.0f) << "the receiver sees the disk's front";
        }
}

TEST(Kernels, EnclosedReceiverSumsToOneOrSevenEighths) {
    const shader::Disk r = disk({0, 0, 0}, {0, 1, 0}, 1e-6f);
    const std::vector<shader::Disk> inward = sphereOfDisks({0, 0, 0}, 10.0f, 400, true);
    const std::vector<shader::Disk> outward = sphereOfDisks({0, 0, 0}, 10.0f, 400, false);
    EXPECT_NEAR(shadowSum(r, inward, Kernel::FormFactor, Facing::Front), 1.0f, 0.01f);
    EXPECT_NEAR(shadowSum(r, outward, Kernel::FormFactor, Facing::Back), 1.0f, 0.01f);
    EXPECT_NEAR(shadowSum(r, inward, Kernel::Bunnell, Facing::Front), 0.875f, 0.01f);
    EXPECT_NEAR(shadowSum(r, outward, Kernel::Bunnell, Facing::Back), 0.875f, 0.01f);
}

TEST(Kernels, PointOnPlaneUnderSphere) {
    // Sphere of radius R at height h over the receiver: accessibility 1 - R^2 / h^2. Only the
    // faces turned towards the receiver (front) or away (back) count, so each sees the sphere once.
    for (float h : {2.0f, 3.0f}) {
        const shader::Disk r = disk({0, 0, 0}, {0, 1, 0}, 1e-6f);
        const std::vector<shader::Disk> sphere = sphereOfDisks({0, h, 0}, 1.0f, 200, false);
        const float expected = 1.0f / (h * h);
        EXPECT_NEAR(shadowSum(r, sphere, Kernel::FormFactor, Facing::Front), expected, 0.01f) << "h " << h;
        EXPECT_NEAR(shadowSum(r, sphere, Kernel::FormFactor, Facing::Back), expected, 0.01f) << "h " << h;
    }
}

namespace {

// Independent reference for polygonShadow: Sutherland-Hodgman into a list, then Lambert's formula
// in double precision over the clipped polygon's edges; returns F (0 when the receiver sits on it).
double clippedFormFactor(glm::dvec3 p, glm::dvec3 n, const std::vector<glm::dvec3>& polygon) {
    std::vector<glm::dvec3> clipped;
    for (size_t i = 0; i < polygon.size(); ++i) {
        const glm::dvec3 a = polygon[i] - p, b = polygon[(i + 1) % polygon.size()] - p;
        const double da = glm::dot(n, a), db = glm::dot(n, b);
        if (da >= 0.0) clipped.push_back(a);
        if ((da >= 0.0) != (db >= 0.0)) clipped.push_back(a + (da / (da - db)) * (b - a));
    }
    if (clipped.size() < 3) return 0.0;
    double sum = 0.0;
    for (size_t i = 0; i < clipped.size(); ++i) {
        const glm::dvec3 a = glm::normalize(clipped[i]), b = glm::normalize(clipped[(i + 1) % clipped.size()]);
        const glm::dvec3 g = glm::cross(a, b);
        const double s = glm::length(g);
        if (s > 1e-15) sum += std::atan2(s, glm::dot(a, b)) * glm::dot(n, g) / s;
    }
    return std::min(std::abs(sum) / (2.0 * 3.14159265358979323846), 1.0);
}

float polygonFormFactor(glm::vec3 p, glm::vec3 n, const std::vector<glm::vec3>& polygon) {
    glm::vec3 q[4] = {polygon[0], polygon[1], polygon[2], polygon.size() == 4 ? polygon[3] : polygon[2]};
    return shader::polygonShadow(p, n, q, uint32_t(polygon.size()), uint32_t(Facing::Both)).w;
}

}  // namespace

TEST(Kernels, AClusterCastsWhatItsSurfaceCastsWhereTheLimitLetsItStandIn) {
    // A flat square of area A as one cluster, against its exact form factor (clippedFormFactor).
    // Clusters stand in from close by only seen edge-on or low over the horizon (clusterLimit's
    // scales), at tau * A otherwise. Edge-on at d^2 = 2 A a lone disk's softening (pi d^2 + A) casts
    // a quarter too little (measured 0.75-0.77 of the exact value), the cluster kernel (pi d^2)
    // 0.87-0.89; at d^2 = A 0.58 against 0.76. Face-on at tau * A both are within 3 %.
    const float pi = 3.14159265f;
    struct Case {
        float tilt, elevation, d2OverA, tolerance;
    };
    for (const Case& c : {Case{80.0f, 90.0f, 2.0f, 0.15f}, Case{80.0f, 45.0f, 2.0f, 0.15f}, Case{85.0f, 60.0f, 1.0f, 0.25f},
                          Case{0.0f, 90.0f, 16.0f, 0.03f}, Case{30.0f, 60.0f, 16.0f, 0.03f}}) {
        const float e = c.elevation * pi / 180.0f, t = c.tilt * pi / 180.0f;
        const glm::vec3 nr(0, 1, 0), v(std::cos(e), std::sin(e), 0), side(0, 0, 1);
        const glm::vec3 centre = std::sqrt(c.d2OverA) * v;  // A = 1
        const glm::vec3 ne = -std::cos(t) * v + std::sin(t) * glm::cross(side, v);  // tilt 0: facing the receiver
        const glm::vec3 a1 = 0.5f * glm::normalize(glm::cross(ne, side)), a2 = 0.5f * side;
        const std::vector<glm::dvec3> square = {centre - a1 - a2, centre + a1 - a2, centre + a1 + a2, centre - a1 + a2};
        const double exact = clippedFormFactor(glm::dvec3(0.0), glm::dvec3(nr), square);
        shader::DiskNode cluster{};
        cluster.positionArea = glm::vec4(centre, 1.0f);
        cluster.normalRadius = glm::vec4(ne, std::sqrt(0.5f));
        cluster.links = glm::uvec4(1u, DAO_NO_NODE, 4u, 0u);  // not a leaf
        const float cast = shader::nodeShadow(glm::vec3(0.0f), nr, cluster, uint32_t(Kernel::FormFactor), uint32_t(Facing::Front), DAO_CLUSTER_NORMALS_MEAN, shader::NormalMoments{}).w;
        EXPECT_NEAR(cast / exact, 1.0, c.tolerance) << "tilt " << c.tilt << " elevation " << c.elevation << " d2/A " << c.d2OverA;
        shader::DiskNode leaf = cluster;
        leaf.links.x = DAO_NO_NODE;
        const float lone = shader::nodeShadow(glm::vec3(0.0f), nr, leaf, uint32_t(Kernel::FormFactor), uint32_t(Facing::Front), DAO_CLUSTER_NORMALS_MEAN, shader::NormalMoments{}).w;
        EXPECT_NEAR(lone, cast * pi * c.d2OverA / (pi * c.d2OverA + 1.0f), 1e-6f) << "a leaf keeps its softening";
        if (c.tilt >= 80.0f) {
            EXPECT_LT(std::abs(cast / exact - 1.0), std::abs(lone / exact - 1.0));
        }
    }
}

TEST(Polygons, SquareAboveTheReceiverIsTheAnalyticFormFactor) {
    // A square of half-side a at height c, centred over the receiver and parallel to it: four times
    // the corner form factor of an a x a rectangle, (1 / 2pi) (X / sqrt(1 + X^2) atan(Y / sqrt(1 +
    // X^2)) + Y / sqrt(1 + Y^2) atan(X / sqrt(1 + Y^2))) with X = Y = a / c.
    for (float a : {0.2f, 1.0f, 3.0f})
        for (float c : {0.5f, 2.0f}) {
            const double x = double(a) / c, r = std::sqrt(1.0 + x * x);
            const double expected = 4.0 * (2.0 * x / r * std::atan(x / r)) / (2.0 * 3.14159265358979323846);
            const float f = polygonFormFactor({0, 0, 0}, {0, 1, 0}, {{-a, c, -a}, {a, c, -a}, {a, c, a}, {-a, c, a}});
            EXPECT_NEAR(f, expected, 1e-5) << "a " << a << " c " << c;
        }
}

namespace {
// A reproducible sequence of floats uniform in [-1, 1) (a linear congruential generator).
struct UniformSequence {
    uint32_t state;
    float operator()() {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / float(1u << 24) * 2.0f - 1.0f;
    }
};
}  // namespace

TEST(Polygons, ClippedToTheHemisphereLikeAnIndependentClipper) {
    // Random triangles and (non-planar) quads around a receiver, many of them crossing its tangent
    // plane once or twice, against Sutherland-Hodgman and Lambert in double precision.
    UniformSequence uniform{12345u};
    int crossing = 0, fourExitFirst = 0, fourEntryFirst = 0;
    for (int i = 0; i < 4000; ++i) {
        const glm::vec3 n = glm::normalize(glm::vec3(uniform(), uniform(), uniform()) + glm::vec3(0, 0.01f, 0));
        const glm::vec3 p(uniform(), uniform(), uniform());
        const glm::vec3 center = p + 1.5f * glm::vec3(uniform(), uniform(), uniform());
        std::vector<glm::vec3> polygon(i % 2 == 0 ? 3 : 4);
        for (glm::vec3& q : polygon) q = center + glm::vec3(uniform(), uniform(), uniform());
        std::vector<glm::dvec3> reference(polygon.begin(), polygon.end());
        bool above = false, below = false;
        for (const glm::vec3& q : polygon) (glm::dot(n, q - p) >= 0.0f ? above : below) = true;
        crossing += above && below;
        // Quads whose boundary crosses the plane four times, by the first crossing after corner 0:
        // the clipper pairs each exit with the next entry, around the end when an entry comes first.
        int crossings = 0, first = 0;
        for (size_t k = 0; k < polygon.size(); ++k) {
            const bool a = glm::dot(n, polygon[k] - p) >= 0.0f, b = glm::dot(n, polygon[(k + 1) % polygon.size()] - p) >= 0.0f;
            if (a != b && crossings++ == 0) first = a ? 1 : 2;
        }
        fourExitFirst += crossings == 4 && first == 1;
        fourEntryFirst += crossings == 4 && first == 2;
        const double expected = clippedFormFactor(p, n, reference);
        EXPECT_NEAR(polygonFormFactor(p, n, polygon), expected, 2e-4 + 1e-3 * expected) << "polygon " << i;
    }
    EXPECT_GT(crossing, 1000) << "the cases must exercise the clipping";
    EXPECT_GT(fourExitFirst, 10) << "quads crossing four times, starting above";
    EXPECT_GT(fourEntryFirst, 10) << "quads crossing four times, starting below";
}

TEST(Polygons, APolygonThatMayNotCastCastsNothing) {
    // polygonMayCast is the shader's cheap first test of a near polygon (nearFaces): where it says
    // no, polygonShadow must return exactly 0, for every facing; where it says yes, the polygon
    // often casts. Random triangles and quads around a receiver, many just below its plane.
    UniformSequence uniform{987u};
    int refused = 0, passed = 0, passedAndCast = 0;
    for (int i = 0; i < 6000; ++i) {
        const glm::vec3 n = glm::normalize(glm::vec3(uniform(), uniform(), uniform()) + glm::vec3(0, 0.01f, 0));
        const glm::vec3 p(uniform(), uniform(), uniform());
        // Centres spread around the tangent plane, a third of them hugging it from below.
        const glm::vec3 center = p + 1.5f * glm::vec3(uniform(), uniform(), uniform()) -
                                 (i % 3 == 0 ? (0.3f + 0.3f * uniform()) * n : glm::vec3(0.0f));
        const uint32_t count = i % 2 == 0 ? 3u : 4u;
        glm::vec3 q[4];
        for (uint32_t k = 0; k < 4; ++k) q[k] = center + (i % 3 == 0 ? 0.25f : 1.0f) * glm::vec3(uniform(), uniform(), uniform());
        if (count == 3) q[3] = q[2];
        for (uint32_t facing : {DAO_FACING_FRONT, DAO_FACING_BACK, DAO_FACING_BOTH}) {
            const float cast = shader::polygonShadow(p, n, q, count, facing).w;
            if (!shader::polygonMayCast(p, n, q, count, facing)) {
                ++refused;
                EXPECT_EQ(cast, 0.0f) << "polygon " << i << " facing " << facing;
            } else {
                ++passed;
                passedAndCast += cast > 0.0f;
            }
        }
    }
    EXPECT_GT(refused, 4000) << "the cases must exercise the test";
    EXPECT_GT(passedAndCast, passed / 2) << "most polygons the test lets through do cast";
}

TEST(Hierarchy, StructureIsAForestWithContiguousChildren) {
    const std::vector<shader::Disk> disks = builtinDisks(1);
    const Hierarchy h = buildHierarchy(disks);
    ASSERT_GE(h.levels.size(), 3u);
    EXPECT_EQ(h.leafCount(), disks.size());
    EXPECT_LE(h.levels.back().count, 8u);
    std::set<uint32_t> vertices;
    for (uint32_t i = 0; i < h.leafCount(); ++i) {
        EXPECT_EQ(shader::nodeFirstChild(h.nodes[i].links), DAO_NO_NODE);
        vertices.insert(shader::nodeVertex(h.nodes[i].links));
        EXPECT_EQ(h.leafOfVertex[shader::nodeVertex(h.nodes[i].links)], i);
    }
    EXPECT_EQ(vertices.size(), disks.size());
    std::vector<int> parents(h.nodes.size(), 0);
    for (size_t l = 1; l < h.levels.size(); ++l)
        for (uint32_t i = h.levels[l].first; i < h.levels[l].first + h.levels[l].count; ++i) {
            const glm::uvec4 links = h.nodes[i].links;
            ASSERT_GE(shader::nodeChildCount(links), 1u);
            EXPECT_GE(shader::nodeFirstChild(links), h.levels[l - 1].first);
            EXPECT_LE(shader::nodeFirstChild(links) + shader::nodeChildCount(links), h.levels[l - 1].first + h.levels[l - 1].count);
            float area = 0.0f;
            for (uint32_t c = shader::nodeFirstChild(links); c < shader::nodeFirstChild(links) + shader::nodeChildCount(links); ++c) {
                parents[c]++;
                area += h.nodes[c].positionArea.w;
            }
            EXPECT_NEAR(h.nodes[i].positionArea.w, area, 1e-5f * area);
        }
    for (uint32_t i = 0; i < h.levels.back().first; ++i) EXPECT_EQ(parents[i], 1) << "node " << i;
}

namespace {

// The exact mean of |n_i . v| over unit normals, and the moments estimate of it, through the
// refit's own sums (addNormalMoments, finishNormalMoments) and the halves it stores.
struct CosineEstimate {
    float exact, estimated;
};

CosineEstimate meanCosines(const std::vector<glm::vec3>& normals, glm::vec3 v) {
    shader::NormalMoments sum = shader::leafNormalMoments(glm::vec3(0.0f));
    float exact = 0.0f;
    for (const glm::vec3& n : normals) {
        shader::addNormalMoments(sum, shader::leafNormalMoments(n), 1.0f);
        exact += std::abs(glm::dot(n, v));
    }
    const shader::NormalMoments m = shader::finishNormalMoments(sum, float(normals.size()));
    const float len = glm::length(m.mean);
    const glm::vec3 unit = len > 0.0f ? m.mean / len : glm::vec3(0, 0, 1);
    const shader::NormalMoments stored = shader::unpackNormalMoments(shader::packNormalMoments(m), unit);
    return {exact / float(normals.size()), shader::meanAbsoluteCosine(stored, v, DAO_SPREAD_EXACT)};
}

}  // namespace

TEST(ClusterNormals, TheMomentsSayHowMuchOfACurvedClusterFacesAReceiver) {
    // A cylinder's normals (uniform round the z axis) seen from its side: the mean |cos| is 2/pi,
    // where the cluster's mean normal (zero) says nothing; 0.8 makes the estimate good to 1 %.
    std::vector<glm::vec3> cylinder, halfCylinder, sphere, flat;
    for (int k = 0; k < 360; ++k) {
        const float a = 2.0f * 3.14159265f * (float(k) + 0.5f) / 360.0f;
        cylinder.emplace_back(std::cos(a), std::sin(a), 0.0f);
        if (std::sin(a) > 0.0f) halfCylinder.emplace_back(std::cos(a), std::sin(a), 0.0f);
    }
    for (int k = 0; k < 4000; ++k) {  // a Fibonacci sphere
        const float z = 1.0f - 2.0f * (float(k) + 0.5f) / 4000.0f, r = std::sqrt(1.0f - z * z);
        const float a = 2.39996323f * float(k);
        sphere.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
    for (int k = 0; k < 10; ++k) flat.emplace_back(0.0f, 0.0f, 1.0f);
    const CosineEstimate side = meanCosines(cylinder, glm::vec3(1, 0, 0));
    EXPECT_NEAR(side.exact, 2.0f / 3.14159265f, 1e-3f);
    EXPECT_NEAR(side.estimated, side.exact, 0.01f * side.exact);
    EXPECT_NEAR(meanCosines(cylinder, glm::vec3(0, 0, 1)).estimated, 0.0f, 1e-3f);  // along the axis
    const CosineEstimate ball = meanCosines(sphere, glm::normalize(glm::vec3(1, 2, 3)));
    EXPECT_NEAR(ball.exact, 0.5f, 2e-3f);
    EXPECT_NEAR(ball.estimated, ball.exact, 0.04f * ball.exact);
    // Half a cylinder seen edge-on to its mean normal (+y): its disk casts nothing, its leaves
    // cast as much as the whole cylinder's.
    const CosineEstimate edgeOn = meanCosines(halfCylinder, glm::vec3(1, 0, 0));
    EXPECT_NEAR(edgeOn.exact, 2.0f / 3.14159265f, 1e-3f);
    EXPECT_NEAR(edgeOn.estimated, edgeOn.exact, 0.15f * edgeOn.exact);
    for (glm::vec3 v : {glm::vec3(0, 1, 0), glm::normalize(glm::vec3(1, 1, 0))}) {
        const CosineEstimate e = meanCosines(halfCylinder, v);
        EXPECT_NEAR(e.estimated, e.exact, 0.1f * e.exact);
        EXPECT_GE(e.estimated, 0.0f);
    }
    // A flat cluster is its disk, through the halves too.
    for (glm::vec3 v : {glm::vec3(0, 0, 1), glm::normalize(glm::vec3(3, 1, 1)), glm::vec3(1, 0, 0)})
        EXPECT_NEAR(meanCosines(flat, v).estimated, std::abs(v.z), 2e-3f);
    // The facing cosines: a flat cluster facing away casts nothing under BACK, fully under FRONT.
    const shader::NormalMoments plate = shader::leafNormalMoments(glm::vec3(0, 0, 1));
    EXPECT_NEAR(shader::meanFacingCosine(plate, glm::vec3(0, 0, 1), DAO_FACING_BACK, DAO_SPREAD_WALK), 1.0f, 1e-6f);
    EXPECT_NEAR(shader::meanFacingCosine(plate, glm::vec3(0, 0, 1), DAO_FACING_FRONT, DAO_SPREAD_WALK), 0.0f, 1e-6f);
    EXPECT_NEAR(shader::meanFacingCosine(plate, glm::vec3(0, 0, -1), DAO_FACING_FRONT, DAO_SPREAD_WALK), 1.0f, 1e-6f);
}

TEST(ClusterNormals, TheRefitKeepsEachClustersLeafNormalMoments) {
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(1, &r);
    Hierarchy h = buildHierarchy(disks);
    refitGeometry(h, disks);
    // Each cluster against the area-weighted mean and covariance of its subtree's leaves, summed
    // directly (not level by level as the refit does).
    float worstMean = 0.0f, worstCovariance = 0.0f, worstNormal = 0.0f;
    size_t curved = 0;
    for (size_t l = 1; l < h.levels.size(); ++l)
        for (uint32_t i = h.levels[l].first; i < h.levels[l].first + h.levels[l].count; ++i) {
            std::vector<uint32_t> stack{i};
            double area = 0.0;
            glm::dvec3 mean(0.0);
            glm::dmat3 second(0.0);
            while (!stack.empty()) {
                const uint32_t k = stack.back();
                stack.pop_back();
                const shader::DiskNode& e = h.nodes[k];
                if (shader::nodeIsLeaf(e.links)) {
                    const glm::dvec3 n(glm::vec3(e.normalRadius));
                    area += e.positionArea.w;
                    mean += double(e.positionArea.w) * n;
                    second += double(e.positionArea.w) * glm::outerProduct(n, n);
                    continue;
                }
                for (uint32_t c = 0; c < shader::nodeChildCount(e.links); ++c) stack.push_back(shader::nodeFirstChild(e.links) + c);
            }
            mean /= area;
            const glm::dmat3 covariance = second / area - glm::outerProduct(mean, mean);
            const shader::NormalMoments m = shader::normalMoments(h.nodes[i]);
            worstMean = std::max(worstMean, float(glm::length(glm::dvec3(m.mean) - mean)));
            worstNormal = std::max(worstNormal, float(glm::length(glm::dvec3(glm::vec3(h.nodes[i].normalRadius)) -
                                                                  glm::normalize(mean))));
            const double stored[6] = {m.diagonal.x, m.diagonal.y, m.diagonal.z, m.offDiagonal.x, m.offDiagonal.y, m.offDiagonal.z};
            const double direct[6] = {covariance[0][0], covariance[1][1], covariance[2][2],
                                      covariance[0][1], covariance[0][2], covariance[1][2]};
            for (int c = 0; c < 6; ++c)
                worstCovariance = std::max(worstCovariance, float(std::abs(stored[c] - direct[c]) / std::max(1e-2, std::abs(direct[c]))));
            curved += glm::length(mean) < 0.9 ? 1 : 0;
        }
    EXPECT_GT(curved, 0u);                 // the scene has curved clusters, so the test means something
    EXPECT_LE(worstMean, 2e-3f);           // |N| is kept as a half of 1 - |N|
    EXPECT_LE(worstNormal, 1e-4f);         // the disk's normal is the leaves' mean, normalised
    EXPECT_LE(worstCovariance, 1e-2f);     // halves, rounded once per level: two to three digits, relative (or of 0.01)
}

TEST(Hierarchy, WalkThatAlwaysDescendsVisitsEveryLeafOnce) {
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(1, &r);
    Hierarchy h = buildHierarchy(disks);
    refitGeometry(h, disks);
    OcclusionSettings walk;
    walk.threshold = 1e30f;
    walk.darkThreshold = 0.0f;  // (that tau everywhere)
    walk.horizonCull = false;
    walk.nearField = 0.0f;  // the walk's near-field list is capped (next test)
    OcclusionSettings brute = walk;
    brute.brute = true;
    std::vector<uint32_t> evaluations;
    const auto a = occlusionPass(h, r, disks, walk, 1, &evaluations);
    const auto b = occlusionPass(h, r, disks, brute, 1);
    for (size_t v = 0; v < disks.size(); ++v) {
        ASSERT_EQ(evaluations[v], h.leafCount());
        EXPECT_NEAR(a[v].bentAccessibility.w, b[v].bentAccessibility.w, 1e-4f);
    }
}

TEST(Hierarchy, BoundsHoldEveryDiskAndNearPolygonOfTheSubtree) {
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(2, &r, 0.8f);
    Hierarchy h = buildHierarchy(disks);
    refitGeometry(h, disks);
    std::vector<uint32_t> parent(h.nodes.size(), DAO_NO_NODE);
    for (uint32_t i = 0; i < h.nodes.size(); ++i)
        for (uint32_t c = 0; !shader::nodeIsLeaf(h.nodes[i].links) && c < shader::nodeChildCount(h.nodes[i].links); ++c)
            parent[shader::nodeFirstChild(h.nodes[i].links) + c] = i;
    // Every corner of every polygon a leaf owns lies inside the leaf's sphere and every ancestor's.
    size_t checked = 0;
    for (uint32_t i = 0; i < h.leafCount(); ++i) {
        const uint32_t v = shader::nodeVertex(h.nodes[i].links);
        const shader::AdjacencyRange range = r.ownedRanges[v];
        for (uint32_t k = range.begin; k < range.begin + range.count; ++k)
            for (int c = 0; c < 4; ++c) {
                const uint32_t q = shader::nearCorner(r.ownedPolygons[k], uint32_t(c));
                if (q == DAO_NO_VERTEX) continue;
                const glm::vec3 corner(disks[q].positionArea);
                for (uint32_t node = i; node != DAO_NO_NODE; node = parent[node]) {
                    ASSERT_LE(glm::length(corner - glm::vec3(h.nodes[node].positionArea)), h.nodes[node].normalRadius.w)
                        << "node " << node << ", corner " << q << " of leaf " << i;
                    ++checked;
                }
            }
    }
    EXPECT_GT(checked, 10 * h.leafCount());
}

TEST(Hierarchy, HorizonCullingSkipsOnlyWhatCastsNothing) {
    // Subtrees wholly below the receiver's tangent plane cast exactly nothing: skipping them
    // changes the result by rounding only (a block of the near-field list casts its leaves in
    // index order, and leaves that the culled walk no longer lists can split or join blocks, so
    // the near faces may add up in another order), and saves evaluations. With the horizon scale (the
    // default) the unculled walk takes most such subtrees whole already (clusterLimit), so the
    // saving is measured with the plain limit tau * area (both scales 1).
    for (int level : {1, 2})
    for (float horizonScale : {1.0f, OcclusionSettings{}.horizonScale}) {  // (with edgeScale 1 and the default)
        Refinement r;
        const std::vector<shader::Disk> disks = builtinDisks(level, &r, 2.1f);
        Hierarchy h = buildHierarchy(disks);
        const std::vector<float> darkness = builtinDarkness(h, r, 2.1f);  // (the default's dark threshold)
        refitGeometry(h, disks);
        OcclusionSettings culled;
        culled.horizonScale = horizonScale;
        culled.edgeScale = horizonScale == 1.0f ? 1.0f : culled.edgeScale;
        OcclusionSettings plain = culled;
        plain.horizonCull = false;
        std::vector<uint32_t> culledCounts, plainCounts;
        const auto a = occlusionPass(h, r, disks, culled, 1, &culledCounts, &darkness);
        const auto b = occlusionPass(h, r, disks, plain, 1, &plainCounts, &darkness);
        float worst = 0.0f, worstBent = 0.0f;
        for (size_t v = 0; v < disks.size(); ++v) {
            worst = std::max(worst, std::abs(a[v].bentAccessibility.w - b[v].bentAccessibility.w));
            worstBent = std::max(worstBent, glm::length(glm::vec3(a[v].bentAccessibility - b[v].bentAccessibility)));
        }
        EXPECT_LE(worst, 3e-5f) << "level " << level << " horizon scale " << horizonScale;  // (measured: 1.6e-5)
        EXPECT_LE(worstBent, 1e-4f) << "level " << level << " horizon scale " << horizonScale;
        double culledSum = 0, plainSum = 0;
        for (size_t i = 0; i < culledCounts.size(); ++i) {
            culledSum += culledCounts[i];
            plainSum += plainCounts[i];
        }
        if (horizonScale == 1.0f) {
            EXPECT_LT(culledSum, 0.8 * plainSum) << "level " << level;
        }
        EXPECT_LT(culledSum, plainSum) << "level " << level << " horizon scale " << horizonScale;
    }
}

TEST(Hierarchy, NearFieldListHoldsEveryNearLeafUntilItIsFull) {
    // Every leaf visited, near field on. Brute force casts every near leaf through its faces; the
    // walk those its list holds (DAO_NEAR_BLOCKS blocks of 32 nodes) and the rest through disks.
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(1, &r);
    Hierarchy h = buildHierarchy(disks);
    refitGeometry(h, disks);
    OcclusionSettings walk;
    walk.threshold = 1e30f;
    walk.darkThreshold = 0.0f;  // (that tau everywhere)
    walk.horizonCull = false;
    OcclusionSettings brute = walk;
    brute.brute = true;
    std::vector<uint32_t> evaluations;
    auto a = occlusionPass(h, r, disks, walk, 1, &evaluations);
    auto b = occlusionPass(h, r, disks, brute, 1);
    for (size_t v = 0; v < disks.size(); ++v) {  // the list holds every near leaf of this scene
        ASSERT_EQ(evaluations[v], h.leafCount());
        ASSERT_NEAR(a[v].bentAccessibility.w, b[v].bentAccessibility.w, 1e-4f) << "vertex " << v;
    }
    // Leaves so large that every leaf is near to every receiver: far more blocks than the list holds.
    ASSERT_GT(h.leafCount(), 40 * DAO_NEAR_BLOCKS);
    for (uint32_t i = 0; i < h.leafCount(); ++i) h.nodes[h.levels[0].first + i].positionArea.w *= 1e4f;
    walk.nearField = brute.nearField = 1e5f;
    a = occlusionPass(h, r, disks, walk, 1, &evaluations);
    b = occlusionPass(h, r, disks, brute, 1);
    size_t differ = 0;
    for (size_t v = 0; v < disks.size(); ++v) {
        ASSERT_EQ(evaluations[v], h.leafCount());
        if (std::abs(a[v].bentAccessibility.w - b[v].bentAccessibility.w) > 1e-3f ||
            glm::length(glm::vec3(a[v].bentAccessibility - b[v].bentAccessibility)) > 1e-3f)
            ++differ;
    }
    EXPECT_GT(differ, disks.size() / 2);
}

TEST(Hierarchy, ClusterLimitScalesWithTheClustersElevationAndItsSide) {
    // clusterLimit: tau * area times the elevation of the bounding sphere's top over the
    // receiver's tangent plane, (n . d + r) / |d|, clamped to [horizonScale, 1], times
    // |m . d| / |d| + edgeScale, at most 1.
    shader::DiskNode e{};
    e.positionArea = glm::vec4(0.0f, 0.0f, 0.0f, 2.0f);  // area 2
    e.normalRadius = glm::vec4(1.0f, 0.0f, 0.0f, 1.0f);  // mean normal +x, bounding radius 1
    const glm::vec3 n(0.0f, 0.0f, 1.0f);
    auto limit = [&](glm::vec3 d, float horizon, float edge) {
        return shader::clusterLimit(e, n, d, glm::dot(d, d), 8.0f, horizon, edge, DAO_CLUSTER_NORMALS_MEAN, shader::NormalMoments{});
    };
    EXPECT_EQ(limit({0.0f, 0.0f, 5.0f}, 0.25f, 1.0f), 16.0f);          // overhead: top elevation clamped to 1
    EXPECT_EQ(limit({3.0f, 0.0f, 4.0f}, 0.25f, 1.0f), 16.0f);          // (4 + 1) / 5 = 1
    EXPECT_NEAR(limit({4.0f, 0.0f, 2.0f}, 0.25f, 1.0f), 16.0f * 3.0f / std::sqrt(20.0f), 1e-5f);
    EXPECT_NEAR(limit({5.0f, 0.0f, 0.0f}, 0.1f, 1.0f), 16.0f * 0.2f, 1e-5f);  // on the horizon: r / |d|
    EXPECT_EQ(limit({5.0f, 0.0f, 0.0f}, 0.25f, 1.0f), 16.0f * 0.25f);  // ... not below the scale
    EXPECT_EQ(limit({4.0f, 0.0f, -1.0f}, 0.25f, 1.0f), 16.0f * 0.25f); // top on the plane: the scale
    EXPECT_EQ(limit({0.0f, 0.0f, 0.0f}, 0.25f, 1.0f), 16.0f);          // the receiver inside the sphere
    EXPECT_NEAR(limit({0.0f, 0.0f, 5.0f}, 0.25f, 0.6f), 16.0f * 0.6f, 1e-5f);  // edge-on, overhead
    EXPECT_NEAR(limit({0.0f, 3.0f, 4.0f}, 0.25f, 0.3f), 16.0f * 0.3f, 1e-5f);
    EXPECT_NEAR(limit({1.0f, 0.0f, 4.0f}, 0.25f, 0.6f), 16.0f * (1.0f / std::sqrt(17.0f) + 0.6f), 1e-5f);
    EXPECT_EQ(limit({3.0f, 0.0f, 4.0f}, 0.25f, 0.6f), 16.0f);          // 3 / 5 + 0.6 > 1
    EXPECT_NEAR(limit({5.0f, 0.0f, 0.0f}, 0.25f, 0.6f), 16.0f * 0.25f, 1e-5f);  // face-on, on the horizon
    // The scales never take a cluster from inside its bounding sphere (r^2 = 1) where tau * area would not.
    EXPECT_EQ(limit({0.0f, 0.5f, 0.0f}, 0.25f, 0.0f), 1.0f);          // edge-on at scale 0: r^2
    EXPECT_EQ(limit({0.0f, 3.0f, 4.0f}, 0.25f, 0.0f), 1.0f);
    for (glm::vec3 d : {glm::vec3(5, 0, 0), glm::vec3(4, 0, -1), glm::vec3(0, 2, 3)})
        EXPECT_EQ(limit(d, 1.0f, 1.0f), 16.0f);  // both scales 1: tau * area, exactly
}

TEST(Hierarchy, TheClusterLimitScalesSaveStepsAndStayCloseToThePlainLimit) {
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(1, &r);
    Hierarchy h = buildHierarchy(disks);
    const std::vector<float> darkness = builtinDarkness(h, r);  // (the default's dark threshold)
    refitGeometry(h, disks);
    OcclusionSettings scaled, plain;
    plain.horizonScale = 1.0f;
    plain.edgeScale = 1.0f;
    ASSERT_LT(scaled.horizonScale, 1.0f);
    ASSERT_LT(scaled.edgeScale, 1.0f);
    std::vector<uint32_t> scaledCounts, plainCounts;
    const auto a = occlusionPass(h, r, disks, scaled, 1, &scaledCounts, &darkness);
    const auto b = occlusionPass(h, r, disks, plain, 1, &plainCounts, &darkness);
    double diff = 0.0, worst = 0.0, scaledSum = 0.0, plainSum = 0.0;
    for (size_t v = 0; v < disks.size(); ++v) {
        diff += std::abs(a[v].bentAccessibility.w - b[v].bentAccessibility.w);
        worst = std::max(worst, double(std::abs(a[v].bentAccessibility.w - b[v].bentAccessibility.w)));
    }
    for (size_t i = 0; i < scaledCounts.size(); ++i) {
        scaledSum += scaledCounts[i];
        plainSum += plainCounts[i];
    }
    EXPECT_LE(diff / disks.size(), 0.003);  // (measured: 0.0011)
    EXPECT_LE(worst, 0.04);                 // the worst receiver too (measured: 0.016)
    EXPECT_GT(diff, 0.0) << "the scales should change which clusters stand in";
    EXPECT_LT(scaledSum, 0.9 * plainSum);
}

TEST(DarkThreshold, EachReceiversTauFollowsItsDarknessAlongTheRamp) {
    // receiverThreshold (shared.h): tau up to darkFrom, a straight ramp to darkThreshold at darkTo,
    // a step where the two meet, and tau everywhere when off.
    EXPECT_EQ(shader::receiverThreshold(16.0f, 32.0f, 0.0f, 0.1f, 0.3f), 16.0f);
    EXPECT_EQ(shader::receiverThreshold(16.0f, 32.0f, 0.1f, 0.1f, 0.3f), 16.0f);
    EXPECT_NEAR(shader::receiverThreshold(16.0f, 32.0f, 0.2f, 0.1f, 0.3f), 24.0f, 1e-4f);
    EXPECT_EQ(shader::receiverThreshold(16.0f, 32.0f, 0.3f, 0.1f, 0.3f), 32.0f);
    EXPECT_EQ(shader::receiverThreshold(16.0f, 32.0f, 0.9f, 0.1f, 0.3f), 32.0f);
    EXPECT_NEAR(shader::receiverThreshold(16.0f, 8.0f, 0.2f, 0.1f, 0.3f), 12.0f, 1e-4f) << "a lower dark tau mixes too";
    EXPECT_EQ(shader::receiverThreshold(16.0f, 32.0f, 0.2f, 0.2f, 0.2f), 16.0f) << "a step: tau at it";
    EXPECT_EQ(shader::receiverThreshold(16.0f, 32.0f, 0.21f, 0.2f, 0.2f), 32.0f) << "and the dark tau above it";
    EXPECT_EQ(shader::receiverThreshold(16.0f, 0.0f, 0.9f, 0.1f, 0.3f), 16.0f) << "off";

    // The CPU reference: a receiver at no darkness walks exactly as with tau everywhere, one fully
    // dark as with the dark tau everywhere; brute force reads no darkness.
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(1, &r);
    const Hierarchy h = [&] {
        Hierarchy built = buildHierarchy(disks);
        refitGeometry(built, disks);
        return built;
    }();
    OcclusionSettings s;
    s.darkThreshold = 48.0f;
    std::vector<float> darkness(disks.size(), 0.0f);
    for (size_t v = 0; v < disks.size(); v += 2) darkness[v] = 1.0f;  // every other vertex dark
    std::vector<uint32_t> mixed, lit, dark;
    const std::vector<shader::Occlusion> a = occlusionPass(h, r, disks, s, 1, &mixed, &darkness);
    OcclusionSettings litSettings = s, darkSettings = s;
    litSettings.darkThreshold = 0.0f;
    darkSettings.darkThreshold = 0.0f;
    darkSettings.threshold = 48.0f;
    const std::vector<shader::Occlusion> b = occlusionPass(h, r, disks, litSettings, 1, &lit);
    const std::vector<shader::Occlusion> c = occlusionPass(h, r, disks, darkSettings, 1, &dark);
    size_t deeper = 0;
    for (size_t v = 0; v < disks.size(); ++v) {
        const shader::Occlusion& expected = darkness[v] > 0.0f ? c[v] : b[v];
        ASSERT_EQ(a[v].bentAccessibility, expected.bentAccessibility) << "vertex " << v;
        ASSERT_EQ(mixed[v], darkness[v] > 0.0f ? dark[v] : lit[v]) << "vertex " << v;
        deeper += dark[v] > lit[v];
    }
    EXPECT_GT(deeper, disks.size() / 4) << "the dark tau walks deeper";
    EXPECT_THROW(occlusionPass(h, r, disks, s, 1), std::invalid_argument);
    OcclusionSettings brute = s;
    brute.brute = true;
    brute.nearField = 0.0f;
    EXPECT_NO_THROW(occlusionPassFor(h, r, disks, brute, 1, {0u, 7u}));
}

TEST(Hierarchy, StaysCloseToBruteForce) {
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(2, &r);
    Hierarchy h = buildHierarchy(disks);
    // One two-pass run each gives both results: its pass 1 is the one-pass result (the slowest
    // test under the sanitizers, so brute force runs each pass once, for the coarse receivers and
    // the vertices their carry refines: the walk and brute force receive at the same vertices).
    OcclusionSettings s;
    s.passes = 2;
    s.coarseReceivers = true;
    OcclusionSettings brute = s;
    brute.brute = true;
    const std::vector<float> darkness = builtinDarkness(h, r);  // (the default's dark threshold)
    refitGeometry(h, disks);
    std::vector<shader::Occlusion> fastPass1, slowPass1;
    const auto fast = computeOcclusion(h, r, disks, s, &fastPass1, &darkness);
    const auto slow = computeOcclusion(h, r, disks, brute, &slowPass1);
    for (int passes : {1, 2}) {
        const auto& a = passes == 1 ? fastPass1 : fast;
        const auto& b = passes == 1 ? slowPass1 : slow;
        double diff = 0.0;
        for (size_t v = 0; v < disks.size(); ++v) diff += std::abs(a[v].bentAccessibility.w - b[v].bentAccessibility.w);
        EXPECT_LE(diff / disks.size(), 0.01) << passes << " pass(es)";
    }
    std::vector<uint32_t> evaluations;
    s.passes = 1;
    refitGeometry(h, disks);
    occlusionPass(h, r, disks, s, 1, &evaluations, &darkness);
    double mean = 0.0;
    for (uint32_t e : evaluations) mean += e;
    ASSERT_FALSE(evaluations.empty());
    EXPECT_LT(mean / evaluations.size(), 0.25 * disks.size()) << "the walk should skip most disks";
}

TEST(Hierarchy, BuildScalesToManyDisks) {
    // 250k disks on a wavy sheet build in well under a few seconds and give a small top level.
    std::vector<shader::Disk> disks;
    const int n = 500;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const float x = i * 0.01f, z = j * 0.01f;
            disks.push_back(disk({x, 0.05f * std::sin(7 * x) * std::cos(5 * z), z}, {0, 1, 0}, 1e-4f));
        }
    const Hierarchy h = buildHierarchy(disks);
    EXPECT_EQ(h.leafCount(), disks.size());
    EXPECT_LE(h.levels.back().count, 8u);
    // Each level has about 1 / k of the nodes of the level below: n (1 + 1 / (k - 1)) nodes in all.
    const double k = HierarchySettings{}.childrenPerCluster;
    EXPECT_LT(double(h.nodes.size()), double(disks.size()) * (1.0 + 1.1 / (k - 1.0)));
}

TEST(Passes, PassTwoUsesEachEmittersOwnPassOneValue) {
    // Receiver R on the floor; emitter A right above R is itself covered by a lid (low pass-1
    // accessibility); emitter B off to the side is open sky (pass 1 = 1). Pass 2 must weight A's
    // shadow with A's value and B's with B's, not with R's or a neighbour's.
    // Bunnell's convention (back faces cast shadow): every emitter faces away from what it shadows.
    std::vector<shader::Disk> disks = {
        disk({0, 0, 0}, {0, 1, 0}, 0.01f),       // 0: receiver R
        disk({0, 1, 0}, {0, 1, 0}, 0.3f),        // 1: A, shadowing R; itself under the lid
        disk({0, 1.2f, 0}, {0, 1, 0}, 2.0f),     // 2: the lid over A (open sky above it)
        disk({1.5f, 0.8f, 0}, {1, 0, 0}, 0.3f),  // 3: B, shadowing R from the side (open sky)
    };
    // Bystanders far below everyone's horizon: they cast nothing here, but they make the hierarchy
    // cluster and permute its leaves, so a leaf index is not the receiver's vertex index.
    for (int i = 0; i < 40; ++i) disks.push_back(disk({-5.0f + 0.25f * i, -50.0f, 3.0f * (i % 3)}, {0, -1, 0}, 0.01f));
    Hierarchy h = buildHierarchy(disks);
    ASSERT_GE(h.levels.size(), 2u);
    bool permuted = false;
    for (size_t v = 0; v < disks.size(); ++v) permuted |= h.leafOfVertex[v] != v;
    ASSERT_TRUE(permuted) << "the test needs leaves in another order than the vertices";
    OcclusionSettings s;
    s.brute = true;
    s.facing = Facing::Back;
    s.nearField = 0.0f;     // bare disks: no faces behind them
    s.directional = false;  // a plain sum, so the expected value is exact
    const Refinement noFaces;
    refitGeometry(h, disks);
    const std::vector<shader::Occlusion> p1 = occlusionPass(h, noFaces, disks, s, 1);
    refitAccessibility(h, p1);
    const std::vector<shader::Occlusion> p2 = occlusionPass(h, noFaces, disks, s, 2);
    float expected = 0.0f;
    for (size_t e = 1; e < 4; ++e) {
        const float S = shadowSum(disks[0], {disks[e]}, s.kernel, s.facing);
        expected += p1[e].bentAccessibility.w * S;
    }
    const float wrong = p1[0].bentAccessibility.w * shadowSum(disks[0], {disks[1], disks[2], disks[3]}, s.kernel, s.facing);
    ASSERT_GT(std::abs(expected - wrong), 0.01f) << "the configuration must tell the two apart";
    EXPECT_NEAR(1.0f - p2[0].bentAccessibility.w, expected, 1e-6f);
}

TEST(Hierarchy, SmoothLevelOfDetailRemovesTheJumps) {
    // The bending tube, two poses 1 ms apart: per vertex, how much (hierarchy - brute force)
    // changes. Hard switches (lodBand 0) jump where a cluster or a disk crosses a limit; with the
    // blends (and the cells' footprint, the defaults) everything moves a little.
    Refinement r;
    const std::vector<shader::Disk> a = builtinDisks(1, &r, 1.5f), b = builtinDisks(1, nullptr, 1.501f);
    Hierarchy h = buildHierarchy(a);
    const std::vector<float> darkness = builtinDarkness(h, r);  // (the clip's: the same for both poses)
    auto worstChange = [&](float band) {
        OcclusionSettings s;
        s.lodBand = band;
        OcclusionSettings brute = s;
        brute.brute = true;
        const auto ha = computeOcclusion(h, r, a, s, nullptr, &darkness), ba = computeOcclusion(h, r, a, brute);
        const auto hb = computeOcclusion(h, r, b, s, nullptr, &darkness), bb = computeOcclusion(h, r, b, brute);
        float worst = 0.0f;
        for (size_t v = 0; v < a.size(); ++v)
            worst = std::max(worst, std::abs((hb[v].bentAccessibility.w - bb[v].bentAccessibility.w) -
                                             (ha[v].bentAccessibility.w - ba[v].bentAccessibility.w)));
        return worst;
    };
    const float hard = worstChange(0.0f), smooth = worstChange(0.1f);
    std::printf("worst change over 1 ms: hard switches %.5f, blended %.5f\n", hard, smooth);
    EXPECT_GT(hard, 2.5f * smooth);
}

TEST(Bins, TheFrameTurnsWithTheSurface) {
    // The same bent tube turned as a whole (a rigid rotation of every disk): each receiver sees the
    // same emitters in the same directions of its own surface, so with the bins' frame fixed to the
    // surface (frameTangent in shared.h) its accessibility stays the same, clamp included. A frame
    // that depends on the world's axes (tangentOf alone) turns its bins under the shadows, and
    // the bins that clamp change.
    Refinement r;
    const std::vector<shader::Disk> disks = builtinDisks(1, &r, 1.5f);
    const glm::mat3 turn = glm::mat3(glm::rotate(glm::mat4(1.0f), 1.1f, glm::normalize(glm::vec3(0.3f, 1.0f, -0.5f))));
    std::vector<shader::Disk> turned = disks;
    for (shader::Disk& d : turned) {
        d.positionArea = glm::vec4(turn * glm::vec3(d.positionArea), d.positionArea.w);
        d.normal = glm::vec4(turn * glm::vec3(d.normal), d.normal.w);
    }
    Hierarchy h = buildHierarchy(disks);
    for (const auto& [brute, coverage] : {std::pair{true, Coverage::Bins}, std::pair{false, Coverage::Bins},
                                          std::pair{true, Coverage::Cells}, std::pair{false, Coverage::Cells}}) {
        OcclusionSettings s;
        s.brute = brute;
        s.coverage = coverage;
        s.darkThreshold = 0.0f;  // (tau everywhere: the two poses see the same walk)
        s.passes = 1;
        s.coarseReceivers = false;
        const auto a = computeOcclusion(h, r, disks, s), b = computeOcclusion(h, r, turned, s);
        float worst = 0.0f, clamped = 0.0f;
        OcclusionSettings plain = s;
        plain.directional = false;
        const auto sum = computeOcclusion(h, r, disks, plain);
        for (size_t v = 0; v < disks.size(); ++v) {
            worst = std::max(worst, std::abs(a[v].bentAccessibility.w - b[v].bentAccessibility.w));
            clamped = std::max(clamped, a[v].bentAccessibility.w - sum[v].bentAccessibility.w);
        }
        std::printf("%s, %s: the clamp lifts accessibility by up to %.4f; turning the tube changes it by %.6f\n",
                    brute ? "brute force" : "walk", coverage == Coverage::Cells ? "cells" : "bins", clamped, worst);
        EXPECT_GT(clamped, 0.01f);  // the scene has bins (cells) that clamp
        EXPECT_LT(worst, 2e-4f);
    }
}

TEST(Bins, WeightsAreAPartitionOfUnityThatMovesContinuously) {
    // Around the hemisphere of a tilted normal, at several heights: the 16 bin shares sum to 1 and
    // change little between directions 0.1 degree apart (no bin boundary makes a shadow jump).
    const glm::vec3 n = glm::normalize(glm::vec3(0.3f, -0.8f, 0.5f));
    const glm::vec3 t = shader::tangentOf(n), b = shader::bitangentOf(n);
    EXPECT_NEAR(glm::dot(t, n), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::dot(b, n), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(t), 1.0f, 1e-6f);
    auto shares = [&](glm::vec3 v) {
        glm::vec4 lo, hi;
        float outer;
        shader::binWeights(t, b, n, v, lo, hi, outer);
        std::vector<float> w;
        for (int k = 0; k < 4; ++k) w.push_back((1.0f - outer) * lo[k]);
        for (int k = 0; k < 4; ++k) w.push_back((1.0f - outer) * hi[k]);
        for (int k = 0; k < 4; ++k) w.push_back(outer * lo[k]);
        for (int k = 0; k < 4; ++k) w.push_back(outer * hi[k]);
        return w;
    };
    for (float elevation : {0.05f, 0.2f, 0.5f, 0.7f, 0.9f, 0.999f}) {
        std::vector<float> previous;
        float worstStep = 0.0f;
        for (int i = 0; i <= 3600; ++i) {
            const float phi = 6.2831853f * float(i) / 3600.0f, r = std::sqrt(1.0f - elevation * elevation);
            const glm::vec3 v = elevation * n + r * (std::cos(phi) * t + std::sin(phi) * b);
            const std::vector<float> w = shares(v);
            float sum = 0.0f;
            for (float x : w) {
                EXPECT_GE(x, 0.0f);
                sum += x;
            }
            ASSERT_NEAR(sum, 1.0f, 1e-5f) << "elevation " << elevation << " step " << i;
            if (!previous.empty())
                for (size_t k = 0; k < w.size(); ++k) worstStep = std::max(worstStep, std::abs(w[k] - previous[k]));
            previous = w;
        }
        EXPECT_LT(worstStep, 0.02f) << "elevation " << elevation;
    }
}

TEST(Cells, MeasuresAreTheDiskInsideEachCell) {
    // cellMeasures against the unit disk sampled on a fine grid: each cell's area inside the disk
    // over pi, and all 60 cells together the whole hemisphere.
    const int samples = 2048;
    std::vector<double> counted(64, 0.0);
    for (int y = 0; y < samples; ++y)
        for (int x = 0; x < samples; ++x) {
            const double px = -1.0 + 2.0 * (x + 0.5) / samples, py = -1.0 + 2.0 * (y + 0.5) / samples;
            if (px * px + py * py > 1.0) continue;
            counted[size_t(std::min(7, int((py + 1.0) * 4.0))) * 8 + size_t(std::min(7, int((px + 1.0) * 4.0)))] +=
                4.0 / (double(samples) * samples) / 3.14159265358979;
        }
    double total = 0.0;
    for (uint32_t k = 0; k < DAO_CELL_VECTORS; ++k) {
        const glm::vec4 m = shader::cellMeasures(k);
        for (int c = 0; c < 4; ++c) {
            const uint32_t row = k / 2, column = 4 * (k % 2) + uint32_t(c);  // cell (column, row) in vector 2 row + column / 4
            EXPECT_NEAR(m[c], counted[row * 8 + column], 2e-5) << "row " << row << " column " << column;
            total += m[c];
        }
    }
    EXPECT_NEAR(total, 1.0, 1e-6);
}

TEST(Cells, SharesAreABoxFilterThatSumsToOneAndMovesContinuously) {
    auto shares = [](float x, float w) {
        glm::vec4 lo, hi;
        shader::cellShares(x, w, lo, hi);
        return std::array<float, 8>{lo.x, lo.y, lo.z, lo.w, hi.x, hi.y, hi.z, hi.w};
    };
    // A box inside one column, across two, wider than a column, and past the grid's edge.
    EXPECT_FLOAT_EQ(shares(0.1f, 0.2f)[4], 1.0f);
    const std::array<float, 8> across = shares(0.25f, 0.1f);
    EXPECT_FLOAT_EQ(across[4], 0.5f);
    EXPECT_FLOAT_EQ(across[5], 0.5f);
    const std::array<float, 8> wide = shares(0.0f, 0.75f);
    EXPECT_NEAR(wide[2], 1.0f / 6.0f, 1e-6f);
    EXPECT_NEAR(wide[3], 1.0f / 3.0f, 1e-6f);
    EXPECT_NEAR(wide[4], 1.0f / 3.0f, 1e-6f);
    EXPECT_NEAR(wide[5], 1.0f / 6.0f, 1e-6f);
    EXPECT_FLOAT_EQ(shares(0.98f, 0.2f)[7], 1.0f) << "what lies past the edge stays in the edge column";
    EXPECT_FLOAT_EQ(shares(-0.99f, 0.1f)[0], 1.0f);
    float worstJump = 0.0f;
    for (float w : {1e-4f, 0.05f, 0.25f, 0.6f, 1.5f})
        for (int i = 0; i <= 4000; ++i) {
            const float x = -1.0f + 2.0f * float(i) / 4000.0f;
            const std::array<float, 8> a = shares(x, w), b = shares(x + 1e-4f, w);
            float sum = 0.0f;
            for (int c = 0; c < 8; ++c) {
                EXPECT_GE(a[c], 0.0f);
                sum += a[c];
                if (w >= 0.05f) worstJump = std::max(worstJump, std::abs(a[c] - b[c]));
            }
            EXPECT_NEAR(sum, 1.0f, 1e-5f) << "x " << x << " w " << w;
        }
    EXPECT_LT(worstJump, 5e-3f) << "a box of width w moves its shares by at most dx / w";
    // A least footprint of a cell's width: a small shadow covers a cell where it would cover a
    // point, so it crosses into the next cell over a cell's width instead of at once.
    EXPECT_FLOAT_EQ(shader::cellFootprint(1e-6f, 0.0f), std::sqrt(3.14159265f * 1e-6f));
    EXPECT_FLOAT_EQ(shader::cellFootprint(1e-6f, 0.25f), 0.25f);
    EXPECT_FLOAT_EQ(shader::cellFootprint(0.1f, 0.25f), std::sqrt(3.14159265f * 0.1f)) << "a large shadow keeps its own";
    const std::array<float, 8> point = shares(0.249f, shader::cellFootprint(1e-6f, 0.0f));
    const std::array<float, 8> spread = shares(0.249f, shader::cellFootprint(1e-6f, 0.25f));
    EXPECT_FLOAT_EQ(point[4], 1.0f);
    EXPECT_NEAR(spread[4], 0.504f, 1e-4f);
    EXPECT_NEAR(spread[5], 0.496f, 1e-4f);
}

TEST(Cells, LayersClampAndTilesAdd) {
    // Deposits as the passes make them (the footprint's row shares times its column shares), then
    // the resolve: two equal shadows from one direction (layers) fill their cells once; side by
    // side (tiles) both count; a near face in front of a far shadow keeps its own share.
    struct Cells {
        glm::vec4 far[DAO_CELL_VECTORS] = {}, near[DAO_CELL_VECTORS] = {};
        void add(float x, float y, float amount, bool isNear) {
            glm::vec4 cx[2], cy[2];
            const float w = shader::cellFootprint(amount, 0.0f);
            shader::cellShares(x, w, cx[0], cx[1]);
            shader::cellShares(y, w, cy[0], cy[1]);
            for (uint32_t j = 0; j < DAO_CELL_ROWS; ++j)
                for (uint32_t half = 0; half < 2; ++half) (isNear ? near : far)[2 * j + half] += amount * cy[j / 4][j % 4] * cx[half];
        }
        float resolve() const {
            float shadow = 0.0f;
            for (uint32_t k = 0; k < DAO_CELL_VECTORS; ++k) shader::addResolvedCells(shadow, near[k], far[k], shader::cellMeasures(k));
            return shadow;
        }
    };
    const float full = 0.0625f / 3.14159265f;  // one whole cell, footprint a quarter wide
    Cells layers, tiles, nearFirst;
    layers.add(0.125f, 0.125f, full, false);
    layers.add(0.125f, 0.125f, full, false);
    tiles.add(0.125f, 0.125f, full, false);
    tiles.add(0.375f, 0.125f, full, false);
    nearFirst.add(0.125f, 0.125f, 0.6f * full, true);
    nearFirst.add(0.125f, 0.125f, full, false);
    EXPECT_NEAR(layers.resolve(), full, 1e-6f);
    EXPECT_NEAR(tiles.resolve(), 2.0f * full, 1e-6f);
    EXPECT_NEAR(nearFirst.resolve(), full, 1e-6f);
}

// The refine list's blocks over its dispatch (spreadBlock, shaders/occlusion.comp): every block
// once, in order, and each half (or third) of the groups, which llvmpipe gives to one thread,
// holds its share of the blocks. Dispatching the blocks in the first groups fails it.
TEST(RefineList, BlocksSpreadEvenlyOverTheDispatch) {
    for (uint32_t groups : {1u, 2u, 3u, 7u, 64u, 438u, 1000u, 65536u}) {
        for (uint32_t blocks : {0u, 1u, 2u, 5u, 54u, 243u, 438u, 999u, 65536u}) {
            if (blocks > groups) continue;
            std::vector<uint32_t> taken;
            std::vector<uint32_t> perShare[2] = {std::vector<uint32_t>(2, 0), std::vector<uint32_t>(3, 0)};
            for (uint32_t g = 0; g < groups; ++g) {
                const uint32_t b = shader::spreadBlock(g, groups, blocks);
                if (b == DAO_NO_VERTEX) continue;
                taken.push_back(b);
                for (uint32_t s = 0; s < 2; ++s) {  // llvmpipe's shares for 2 and 3 threads
                    const uint32_t threads = s + 2, per = groups / threads;
                    perShare[s][std::min(threads - 1, per ? g / per : threads - 1)]++;
                }
            }
            ASSERT_EQ(taken.size(), blocks) << groups << " groups, " << blocks << " blocks";
            for (uint32_t b = 0; b < blocks; ++b) ASSERT_EQ(taken[b], b);
            if (groups >= 65536u) continue;  // (the fallback below)
            for (uint32_t s = 0; s < 2; ++s) {
                const uint32_t threads = s + 2;
                if (groups < 2 * threads) continue;
                for (uint32_t count : perShare[s])
                    EXPECT_NEAR(double(count), double(blocks) / threads, 1.0 + double(groups % threads) * blocks / groups)
                        << groups << " groups, " << blocks << " blocks, " << threads << " threads";
            }
        }
    }
    // From 65,536 groups on the blocks are the first groups (the product could overflow 32 bits).
    EXPECT_EQ(shader::spreadBlock(5u, 70000u, 10u), 5u);
    EXPECT_EQ(shader::spreadBlock(10u, 70000u, 10u), DAO_NO_VERTEX);
    EXPECT_EQ(shader::spreadBlock(65535u, 65536u, 65536u), 65535u);
    EXPECT_EQ(shader::spreadBlock(1u, 65535u, 2u), DAO_NO_VERTEX);  // (below: spread)
}

TEST(CoarseReceivers, TheRefineListReadsHowFastAndHowMuchAccessibilityBends) {
    // One carried vertex (4) between receivers 0 and 1, with 2 and 3 the subdivision's other
    // parents at weight 0 (ReceiverCarry): its spread is the range of 0 and 1 plus half of how far
    // 2 or 3 lies from the carried mean (carrySpread in shared.h). refineWeight ramps from 0 at
    // 0.75 * tolerance to 1 at 1.25 * tolerance.
    ReceiverCarry c;
    c.receivers = {0, 1, 2, 3};
    c.carried = {4};
    c.ranges = {{0, 4}};
    c.sources = {0, 1, 2, 3};
    c.weights = {0.5f, 0.5f, 0.0f, 0.0f};
    auto weightOf = [&](std::array<float, 4> a) {
        std::vector<shader::Occlusion> o(5, shader::Occlusion{glm::vec4(0, 0, 1, 1)});
        for (int i = 0; i < 4; ++i) o[i].bentAccessibility.w = a[i];
        const std::vector<RefinedVertex> r = refineByTolerance(c, o, 0.2f);
        return r.empty() ? 0.0f : r[0].weight;
    };
    EXPECT_EQ(weightOf({0.8f, 0.8f, 0.8f, 0.8f}), 0.0f);           // flat
    EXPECT_EQ(weightOf({0.8f, 0.8f, 0.84f, 0.8f}), 0.0f);          // spread 0.02
    EXPECT_NEAR(weightOf({0.8f, 0.8f, 0.6f, 0.8f}), 0.0f, 1e-6f);  // spread 0.1: below 0.15
    EXPECT_NEAR(weightOf({0.8f, 0.8f, 0.4f, 0.8f}), 0.5f, 1e-5f);  // bends: 0 + 0.4 / 2
    EXPECT_NEAR(weightOf({0.7f, 0.9f, 0.8f, 0.8f}), 0.5f, 1e-5f);  // changes fast: 0.2 + 0
    EXPECT_NEAR(weightOf({0.7f, 0.9f, 0.9f, 1.0f}), 1.0f, 1e-6f);  // both: 0.2 + 0.2 / 2
    EXPECT_NEAR(weightOf({0.9f, 0.8f, 0.85f, 0.45f}), 1.0f, 1e-6f);  // the farther of the two counts
    // With the subdivision's own weights (none at 0), the spread is the range of every parent.
    c.weights = {0.375f, 0.375f, 0.125f, 0.125f};
    EXPECT_NEAR(weightOf({0.8f, 0.8f, 0.6f, 0.8f}), 0.5f, 1e-5f);
}

TEST(CoarseReceivers, CarryToleranceDoublesWhereTheReceiversAreDense) {
    // By default the carry refines at a spread of 0.15, and 0.3 where the receivers are a
    // subdivided level of kDenseReceiversFrom vertices or more, whose carry is twice as accurate;
    // a tolerance that is set holds everywhere.
    OcclusionSettings s;
    EXPECT_EQ(carryTolerance(s, 2, 1154), 0.15f);                    // Fox at subdiv 2
    EXPECT_EQ(carryTolerance(s, 2, kDenseReceiversFrom - 1), 0.15f);
    EXPECT_EQ(carryTolerance(s, 2, kDenseReceiversFrom), 0.3f);
    EXPECT_EQ(carryTolerance(s, 3, 37378), 0.3f);                    // CesiumMan at subdiv 3
    EXPECT_EQ(carryTolerance(s, 1, 34088), 0.15f);                   // BrainStem's cage at subdiv 1
    OcclusionSettings set = s;
    set.coarseTolerance = 0.2f;
    for (float tolerance : {0.0f, 0.2f})
        for (int level : {1, 2, 3})
            for (size_t receivers : {size_t(10), kDenseReceiversFrom, size_t(100000)}) {
                set.coarseTolerance = tolerance;
                EXPECT_EQ(carryTolerance(set, level, receivers), tolerance);
            }
    // GpuOcclusion.MatchesCpuReferenceOnTheHandAtLevelTwo checks that both pipelines apply it.
}
