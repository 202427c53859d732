// The depth-map baseline (--method depthmaps): the direction set and view matrices on the CPU;
// on the GPU the exact sphere-over-plane value, vertices in the open, and the same estimator ray
// traced along the same directions (Embree), all with validation on (GpuTest).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dao/occlusion.h"
#include "dao/passes.h"
#include "dao/prepared_scene.h"
#include "dao/reference.h"
#include "dao/renderer.h"
#include "dao/scene.h"
#include "test_support.h"

namespace {

using namespace dao;

TEST(DepthMapDirections, AreUnitAndEvenlySpread) {
    for (uint32_t n : {1u, 32u, 512u}) {
        const std::vector<glm::vec3> d = depthMapDirections(n);
        ASSERT_EQ(d.size(), n);
        glm::dvec3 mean(0.0);
        for (const glm::vec3& v : d) {
            EXPECT_NEAR(glm::length(v), 1.0f, 1e-5f);
            mean += glm::dvec3(v) / double(n);
        }
        if (n > 1) {
            EXPECT_LT(glm::length(mean), 1.0 / n + 1e-6) << n;
        }
        if (n < 32) continue;
        // Every direction's nearest neighbour is at least half the spacing of an even set away.
        const double spacing = std::sqrt(4.0 * M_PI / n);
        for (size_t i = 0; i < d.size(); ++i) {
            double nearest = 4.0;
            for (size_t j = 0; j < d.size(); ++j)
                if (j != i) nearest = std::min(nearest, std::acos(std::clamp(double(glm::dot(d[i], d[j])), -1.0, 1.0)));
            EXPECT_GT(nearest, 0.5 * spacing) << n << " " << i;
        }
    }
}

TEST(DepthMapView, MapsTheBoundingSphereOntoTheMap) {
    const glm::vec4 sphere(1.0f, -2.0f, 3.0f, 4.0f);
    const glm::vec3 c(sphere), d = glm::normalize(glm::vec3(0.3f, 0.8f, -0.5f));
    const shader::DepthMapView v = depthMapView(d, sphere, 256);
    const auto map = [&](glm::vec3 p) { return glm::vec3(v.viewProjection * glm::vec4(p, 1.0f)); };
    EXPECT_NEAR(glm::length(map(c) - glm::vec3(0, 0, 0.5f)), 0.0f, 1e-6f);
    EXPECT_NEAR(map(c + sphere.w * d).z, 0.0f, 1e-6f) << "the side towards the viewer is nearest";
    EXPECT_NEAR(map(c - sphere.w * d).z, 1.0f, 1e-6f);
    // Perpendicular to d the sphere reaches the edge of the map, at unit distance in x or y.
    const glm::vec3 side = glm::normalize(glm::cross(d, glm::vec3(0, 0, 1)));
    const glm::vec3 edge = map(c + sphere.w * side);
    EXPECT_NEAR(glm::length(glm::vec2(edge)), 1.0f, 1e-5f);
    EXPECT_NEAR(edge.z, 0.5f, 1e-6f);
    EXPECT_NEAR(v.direction.w, 2.0f * sphere.w / 256.0f, 1e-6f) << "a texel's world size";
    EXPECT_NEAR(glm::length(glm::vec3(v.direction) - d), 0.0f, 1e-6f);
}

class DepthMaps : public test::GpuTest {
protected:
    std::vector<shader::Occlusion> run(const PreparedScene& s, uint32_t directions, uint32_t resolution = 512) {
        Renderer renderer(*context, s, 16, 16);
        FrameInputs in = s.frameAt(s.start());
        in.occlusion.method = Method::DepthMaps;
        in.occlusion.directions = directions;
        in.occlusion.depthMapResolution = resolution;
        renderer.render(in, Timing::Isolated);
        disks = renderer.disks();
        return renderer.occlusion();
    }
    // The last run's accessibility, and the same estimator ray traced on its disks: one ray along
    // each of `directions` (ReferenceOptions::directions), or 1024 cosine rays when 0.
    static std::vector<float> accessibility(const std::vector<shader::Occlusion>& a) {
        std::vector<float> out;
        for (const shader::Occlusion& o : a) out.push_back(o.bentAccessibility.w);
        return out;
    }
    std::vector<float> traced(const PreparedScene& s, uint32_t directions) const {
        std::vector<glm::vec3> positions, normals;
        for (const shader::Disk& d : disks) {
            positions.emplace_back(d.positionArea);
            normals.emplace_back(d.normal);
        }
        ReferenceOptions ro;
        ro.directions = depthMapDirections(directions);
        return rayTracedAccessibility(positions, normals, s.refinement.triangles, ro);
    }
    size_t nearest(glm::vec3 p) const {
        size_t best = 0;
        for (size_t i = 1; i < disks.size(); ++i)
            if (glm::length(glm::vec3(disks[i].positionArea) - p) < glm::length(glm::vec3(disks[best].positionArea) - p))
                best = i;
        return best;
    }
    std::vector<shader::Disk> disks;
};

TEST_F(DepthMaps, SphereOverPlaneIsExactUnderItAndOneInTheOpen) {
    const PreparedScene s(builtinScene("sphere-plane"), SceneOptions{1, "", {}, false});
    std::vector<float> truth;
    for (uint32_t n : {128u, 512u}) {
        const std::vector<shader::Occlusion> a = run(s, n);
        const std::vector<float> gpu = accessibility(a);
        if (truth.empty()) truth = traced(s, 0);
        const std::vector<float> same = traced(s, n);
        const size_t under = nearest(glm::vec3(0.0f)), top = nearest(glm::vec3(0.0f, 1.5f, 0.0f)),
                     corner = nearest(glm::vec3(12.0f, 0.0f, 12.0f));
        const AccessibilityError e = compareAccessibility(gpu, truth);
        std::printf("[          ] %u maps: under the sphere %.4f (the same %u rays %.4f); MAE %.4f against 1024 rays\n", n,
                    gpu[under], n, same[under], e.mae);
        // With few directions only a handful meet the sphere (its cap is 1/15 of the sphere of
        // directions): the estimate itself is coarse, and the maps must reproduce it, up to a
        // direction that grazes the silhouette within half a texel: one direction's weight is at
        // most 1 / sum of max(0, n.d), about 4 / n.
        EXPECT_NEAR(gpu[under], same[under], 4.0f / float(n) + 0.005f) << n << " directions";
        EXPECT_NEAR(gpu[under], 0.75f, n >= 512 ? 0.03f : 0.08f) << n << " directions";
        EXPECT_LE(e.mae, n >= 512 ? 0.01 : 0.02) << n << " directions";
        EXPECT_EQ(gpu[top], 1.0f) << n << ": the top of the sphere sees the whole sky";
        EXPECT_EQ(gpu[corner], 1.0f) << n << ": so does the far corner of the plane";
        EXPECT_GT(a[top].bentAccessibility.y, 0.99f) << "its bent normal points up";
        EXPECT_GT(a[under].bentAccessibility.y, 0.99f) << "under the sphere the visible directions lean out evenly";
    }
}

// The same estimator ray traced: one ray along each of the maps' directions, weighted by
// max(0, n.d). What remains is the maps' resolution and bias.
TEST_F(DepthMaps, MatchRayTracingAlongTheSameDirections) {
    const PreparedScene s(builtinScene(), SceneOptions{1, "", {}, false});
    const uint32_t n = 64;
    const std::vector<float> gpu = accessibility(run(s, n));
    const AccessibilityError e = compareAccessibility(gpu, traced(s, n));
    std::printf("[          ] %u depth maps against the same %u rays: MAE %.4f, p95 %.4f, bias %+.4f, max %.3f\n", n, n,
                e.mae, e.p95, e.bias, e.max);
    EXPECT_LE(e.mae, 0.01);
    EXPECT_LE(std::abs(e.bias), 0.01);
    // And against the true accessibility (1024 cosine rays) it is a fair estimate at 64 directions.
    const AccessibilityError truth = compareAccessibility(gpu, traced(s, 0));
    std::printf("[          ] against 1024 cosine rays: MAE %.4f\n", truth.mae);
    EXPECT_LE(truth.mae, 0.05);
}

TEST_F(DepthMaps, BatchesAccumulateWhateverTheirSize) {
    // 20 maps are one batch of 16 and one of 4 at 512 texels, five batches of 4 at 2048: each run
    // must match the same 20 rays, which it cannot if a batch lost the sums of those before it.
    const PreparedScene s(builtinScene(), SceneOptions{0, "", {}, false});
    EXPECT_EQ(DepthMapPass::batchFor(512), 16u);
    EXPECT_EQ(DepthMapPass::batchFor(2048), 4u);
    for (uint32_t resolution : {512u, 2048u}) {
        const std::vector<float> gpu = accessibility(run(s, 20, resolution));
        const AccessibilityError e = compareAccessibility(gpu, traced(s, 20));
        EXPECT_LE(e.mae, 0.01) << resolution << " texels";
    }
}

}  // namespace
