// The ray-traced reference against exact cases (sphere and disk over a point, enclosure, open
// plane), its determinism and input checks, and the error statistics of compareAccessibility.
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <utility>

#include <gtest/gtest.h>

#include "dao/error.h"
#include "dao/reference.h"

using namespace dao;

namespace {

// A triangle soup with per-vertex normals. Occluder-only vertices get a zero normal, which the
// reference skips (accessibility 1), so a test pays only for the receivers it looks at.
struct Mesh {
    std::vector<glm::vec3> positions, normals;
    std::vector<uint32_t> triangles;

    uint32_t add(const glm::vec3& p, const glm::vec3& n = glm::vec3(0.0f)) {
        positions.push_back(p);
        normals.push_back(n);
        return static_cast<uint32_t>(positions.size() - 1);
    }
    void append(const Mesh& other) {
        const auto base = static_cast<uint32_t>(positions.size());
        positions.insert(positions.end(), other.positions.begin(), other.positions.end());
        normals.insert(normals.end(), other.normals.begin(), other.normals.end());
        for (uint32_t i : other.triangles) triangles.push_back(base + i);
    }
    std::vector<float> trace(const ReferenceOptions& options = {}) const {
        return rayTracedAccessibility(positions, normals, triangles, options);
    }
};

enum class Normals { None, Outward, Inward };

// An icosphere: the icosahedron split `levels` times (each triangle into four), every vertex pushed
// onto the sphere. 10 * 4^levels + 2 vertices, 20 * 4^levels triangles, consistently oriented.
Mesh icosphere(const glm::vec3& centre, float radius, int levels, Normals normals = Normals::None) {
    const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<glm::vec3> v = {{-1, g, 0}, {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
    for (glm::vec3& p : v) p = glm::normalize(p);
    std::vector<uint32_t> f = {0, 11, 5, 0, 5,  1,  0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                               4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                               6, 8,  3, 8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            const auto key = std::minmax(a, b);
            const auto found = midpoints.find(key);
            if (found != midpoints.end()) return found->second;
            v.push_back(glm::normalize(v[a] + v[b]));
            return midpoints[key] = static_cast<uint32_t>(v.size() - 1);
        };
        std::vector<uint32_t> next;
        for (size_t t = 0; t < f.size(); t += 3) {
            const uint32_t a = f[t], b = f[t + 1], c = f[t + 2];
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        f = std::move(next);
    }
    Mesh m;
    for (const glm::vec3& p : v) {
        const glm::vec3 n = normals == Normals::Outward ? p : normals == Normals::Inward ? -p : glm::vec3(0.0f);
        m.add(centre + radius * p, n);
    }
    m.triangles = std::move(f);
    return m;
}

// A square grid of cells x cells quads (two triangles each) in the plane y = 0, centred on the
// origin, facing +y. With an even cell count, vertex planeCentre(cells) sits at the origin.
Mesh plane(float halfSize, uint32_t cells, Normals normals = Normals::None) {
    Mesh m;
    const glm::vec3 n = normals == Normals::Outward ? glm::vec3(0, 1, 0) : glm::vec3(0.0f);
    for (uint32_t j = 0; j <= cells; ++j)
        for (uint32_t i = 0; i <= cells; ++i)
            m.add(glm::vec3(-halfSize + 2 * halfSize * i / cells, 0, -halfSize + 2 * halfSize * j / cells), n);
    for (uint32_t j = 0; j < cells; ++j)
        for (uint32_t i = 0; i < cells; ++i) {
            const uint32_t a = j * (cells + 1) + i, b = a + 1, c = a + cells + 1, d = c + 1;
            m.triangles.insert(m.triangles.end(), {a, c, b, b, c, d});
        }
    return m;
}

uint32_t planeCentre(uint32_t cells) { return cells / 2 * (cells + 1) + cells / 2; }

// A flat disk of the given radius at height y, `rings` rings of `segments` segments, facing -y.
Mesh disk(float radius, float y, uint32_t rings, uint32_t segments) {
    Mesh m;
    m.add(glm::vec3(0, y, 0));
    for (uint32_t r = 1; r <= rings; ++r)
        for (uint32_t s = 0; s < segments; ++s) {
            const float phi = 2.0f * 3.14159265358979f * s / segments, rho = radius * r / rings;
            m.add(glm::vec3(rho * std::cos(phi), y, rho * std::sin(phi)));
        }
    auto ring = [&](uint32_t r, uint32_t s) { return 1 + (r - 1) * segments + s % segments; };
    for (uint32_t s = 0; s < segments; ++s) m.triangles.insert(m.triangles.end(), {0, ring(1, s), ring(1, s + 1)});
    for (uint32_t r = 1; r < rings; ++r)
        for (uint32_t s = 0; s < segments; ++s) {
            const uint32_t a = ring(r, s), b = ring(r, s + 1), c = ring(r + 1, s), d = ring(r + 1, s + 1);
            m.triangles.insert(m.triangles.end(), {a, c, b, b, c, d});
        }
    return m;
}

// Accessibility at the centre of a floor (a point facing +y) with `occluder` above it.
float floorCentre(const Mesh& occluder, uint32_t rays) {
    const uint32_t cells = 16;
    Mesh scene = plane(4.0f, cells);
    scene.normals[planeCentre(cells)] = glm::vec3(0, 1, 0);
    scene.append(occluder);
    ReferenceOptions o;
    o.rays = rays;
    return scene.trace(o)[planeCentre(cells)];
}

TEST(Reference, SphereAbovePlane) {
    // A sphere of radius R centred at height h covers a cosine-weighted fraction R^2 / h^2.
    const float R = 0.5f;
    for (float h : {2 * R, 3 * R}) {
        SCOPED_TRACE("h = " + std::to_string(h / R) + " R");
        const float expected = 1.0f - R * R / (h * h);
        EXPECT_NEAR(floorCentre(icosphere(glm::vec3(0, h, 0), R, 5), 4096), expected, 0.01f);
    }
}

TEST(Reference, DiskAbovePoint) {
    // A coaxial disk of radius a at distance d: form factor a^2 / (a^2 + d^2).
    const float a = 1.0f;
    for (float d : {0.5f, 1.0f, 2.0f}) {
        SCOPED_TRACE("d = " + std::to_string(d));
        EXPECT_NEAR(floorCentre(disk(a, d, 8, 256), 4096), 1.0f - a * a / (a * a + d * d), 0.01f);
    }
}

TEST(Reference, EnclosedPointIsFullyOccluded) {
    Mesh scene = icosphere(glm::vec3(1, 2, 3), 1.0f, 3, Normals::Inward);
    const uint32_t centre = scene.add(glm::vec3(1, 2, 3), glm::vec3(0.3f, -0.5f, 0.8f));
    const uint32_t offCentre = scene.add(glm::vec3(1.6f, 2.2f, 3.1f), glm::vec3(0, 0, -1));
    ReferenceOptions o;
    o.rays = 256;
    const std::vector<float> a = scene.trace(o);
    EXPECT_EQ(a[centre], 0.0f);
    EXPECT_EQ(a[offCentre], 0.0f);
    // The sphere's own vertices, facing in, see only the sphere.
    for (uint32_t i = 0; i < centre; ++i) EXPECT_EQ(a[i], 0.0f) << "vertex " << i;
}

TEST(Reference, OpenSurfacesAreUnoccluded) {
    // Every vertex of a plane facing up, edges included, and of a convex sphere facing out.
    ReferenceOptions o;
    o.rays = 256;
    const Mesh floor = plane(2.0f, 32, Normals::Outward);
    const std::vector<float> a = floor.trace(o);
    ASSERT_EQ(a.size(), floor.positions.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], 1.0f) << "plane vertex " << i;

    Mesh ball = icosphere(glm::vec3(0, -3, 0), 1.0f, 2, Normals::Outward);
    const uint32_t zeroNormal = ball.add(glm::vec3(0, -3, 0));  // inside the sphere, but no normal
    const std::vector<float> b = ball.trace(o);
    ASSERT_EQ(b.size(), ball.positions.size());
    for (size_t i = 0; i < b.size(); ++i) EXPECT_EQ(b[i], 1.0f) << "sphere vertex " << i;
    EXPECT_EQ(b[zeroNormal], 1.0f);

    // No triangles at all: nothing occludes.
    EXPECT_EQ(rayTracedAccessibility({glm::vec3(0)}, {glm::vec3(0, 1, 0)}, {}), std::vector<float>{1.0f});
    EXPECT_TRUE(rayTracedAccessibility({}, {}, {}).empty());
}

TEST(Reference, DeterministicAndSeeded) {
    // A ball resting on a floor: partial occlusion near the contact, where sampling noise shows.
    Mesh scene = plane(2.0f, 24, Normals::Outward);
    scene.append(icosphere(glm::vec3(0, 0.5f, 0), 0.5f, 2, Normals::Outward));
    ReferenceOptions o;
    o.rays = 128;
    const std::vector<float> first = scene.trace(o), second = scene.trace(o);
    ASSERT_EQ(first.size(), second.size());
    EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(float)), 0);

    o.seed = 2;
    const std::vector<float> other = scene.trace(o);
    EXPECT_NE(first, other);
    const AccessibilityError e = compareAccessibility(other, first);
    EXPECT_LT(std::fabs(e.bias), 0.01);  // another seed, the same estimate
    EXPECT_LT(e.mae, 0.05);
    EXPECT_GT(e.max, 0.0);
}

TEST(Reference, Progress) {
    Mesh scene = plane(1.0f, 32, Normals::Outward);
    ReferenceOptions o;
    o.rays = 16;
    std::vector<float> reports;
    o.progress = [&](float f) { reports.push_back(f); };
    scene.trace(o);
    ASSERT_GE(reports.size(), 2u);
    EXPECT_EQ(reports.front(), 0.0f);
    EXPECT_EQ(reports.back(), 1.0f);
    for (size_t i = 1; i < reports.size(); ++i) EXPECT_LE(reports[i - 1], reports[i]);

    // An exception from the callback stops the computation and reaches the caller.
    int calls = 0;
    o.progress = [&](float) {
        if (++calls == 2) throw std::runtime_error("cancelled");
    };
    EXPECT_THROW(scene.trace(o), std::runtime_error);
}

TEST(Reference, BentNormalsOfAnOpenPlaneAreItsNormal) {
    Mesh scene = plane(1.0f, 16, Normals::Outward);
    ReferenceOptions o;
    o.rays = 256;
    std::vector<glm::vec3> bent;
    o.bent = &bent;
    const std::vector<float> a = scene.trace(o);
    ASSERT_EQ(bent.size(), a.size());
    for (size_t i = 0; i < bent.size(); ++i) {
        EXPECT_NEAR(glm::length(bent[i]), 1.0f, 1e-5f) << i;
        EXPECT_GT(glm::dot(bent[i], glm::normalize(scene.normals[i])), 0.99f) << i;  // every ray escapes, evenly
    }
}

TEST(Reference, Compare) {
    // Differences 0.25, -0.25, 0, 0.5 (exact in float); sorted |d| = 0, 0.25, 0.25, 0.5.
    const std::vector<float> approx = {0.5f, 0.25f, 0.75f, 1.0f}, reference = {0.25f, 0.5f, 0.75f, 0.5f};
    AccessibilityError e = compareAccessibility(approx, reference);
    EXPECT_EQ(e.count, 4u);
    EXPECT_DOUBLE_EQ(e.mae, 0.25);
    EXPECT_DOUBLE_EQ(e.bias, 0.125);
    EXPECT_DOUBLE_EQ(e.max, 0.5);
    EXPECT_NEAR(e.p95, 0.25 + 0.85 * 0.25, 1e-12);  // rank 0.95 * 3 = 2.85

    e = compareAccessibility(approx, reference, {1, 0, 1, 1});  // |d| = 0.25, 0, 0.5
    EXPECT_EQ(e.count, 3u);
    EXPECT_DOUBLE_EQ(e.mae, 0.25);
    EXPECT_DOUBLE_EQ(e.bias, 0.25);
    EXPECT_DOUBLE_EQ(e.max, 0.5);
    EXPECT_NEAR(e.p95, 0.25 + 0.9 * 0.25, 1e-12);  // rank 0.95 * 2 = 1.9

    e = compareAccessibility({0.75f}, {1.0f});
    EXPECT_DOUBLE_EQ(e.p95, 0.25);
    EXPECT_DOUBLE_EQ(e.bias, -0.25);

    e = compareAccessibility(approx, reference, {0, 0, 0, 0});
    EXPECT_EQ(e.count, 0u);
    EXPECT_EQ(e.mae, 0.0);
    EXPECT_EQ(e.p95, 0.0);
    EXPECT_EQ(compareAccessibility({}, {}).count, 0u);

    e = compareAccessibility({0.5f, std::nanf("")}, {0.5f, 0.5f});
    EXPECT_EQ(e.count, 2u);
    EXPECT_TRUE(std::isnan(e.mae) && std::isnan(e.p95) && std::isnan(e.bias) && std::isnan(e.max));

    EXPECT_THROW(compareAccessibility({0.5f}, {0.5f, 0.5f}), InputError);
    EXPECT_THROW(compareAccessibility(approx, reference, {1, 1}), InputError);
}

TEST(Reference, BadInput) {
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}, n(3, glm::vec3(0, 1, 0));
    EXPECT_THROW(rayTracedAccessibility(p, {n[0], n[1]}, {0, 1, 2}), InputError);
    EXPECT_THROW(rayTracedAccessibility(p, n, {0, 1}), InputError);
    EXPECT_THROW(rayTracedAccessibility(p, n, {0, 1, 3}), InputError);
    ReferenceOptions o;
    o.rays = 0;
    EXPECT_THROW(rayTracedAccessibility(p, n, {0, 1, 2}, o), InputError);
    o.rays = 8;
    o.offset = -1.0f;
    EXPECT_THROW(rayTracedAccessibility(p, n, {0, 1, 2}, o), InputError);
    o.offset = std::nanf("");
    EXPECT_THROW(rayTracedAccessibility(p, n, {0, 1, 2}, o), InputError);
    o.offset = 1e-4f;
    EXPECT_EQ(rayTracedAccessibility(p, n, {0, 1, 2}, o).size(), 3u);
}

}  // namespace
