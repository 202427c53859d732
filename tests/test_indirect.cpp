// Indirect light (--indirect 1|2): the GPU's reflected-light refit and gather against the CPU
// reference of the same math (computeIndirect), the colour bleeding of the built-in scene, and one
// bounce against an Embree path tracer of the same lighting (rayTracedIndirect).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "dao/error.h"
#include "dao/occlusion.h"
#include "dao/prepared_scene.h"
#include "dao/reference.h"
#include "dao/renderer.h"
#include "dao/scene.h"
#include "test_support.h"

namespace {

using namespace dao;

class IndirectLight : public test::GpuTest {
protected:
    void render(const PreparedScene& s, const OcclusionSettings& settings) {
        Renderer renderer(*context, s, 16, 16);
        FrameInputs in = s.frameAt(s.start());
        in.occlusion = settings;
        renderer.render(in, Timing::Isolated);
        disks = renderer.disks();
        final = renderer.occlusion();
        pass1 = renderer.pass1();
        indirect = renderer.indirect();
    }
    std::vector<shader::Disk> disks;
    std::vector<shader::Occlusion> final, pass1;
    std::vector<glm::vec4> indirect;
};

float largest(const std::vector<glm::vec4>& v) {
    float m = 0.0f;
    for (const glm::vec4& c : v) m = std::max({m, c.r, c.g, c.b});
    return m;
}

TEST_F(IndirectLight, GpuMatchesTheCpuReference) {
    for (const char* scene : {"bleeding", "tube"}) {
        const PreparedScene s(builtinScene(scene), SceneOptions{1, "", {}, false});
        const std::vector<glm::vec4> albedo = vertexAlbedo(s.cage, s.refinement);
        for (uint32_t bounces : {1u, 2u})
            // the defaults (the cells, their footprint, the dark threshold), without bins, coarse
            // receivers, two occlusion passes, depth maps with the coarse receivers (which then
            // gather at every vertex); 5 and 6: the defaults and the coarse receivers with the
            // subgroup walk (the others run Walk::Auto, on lavapipe the receiver walk); 7: the
            // direction bins; 8: a dark threshold of 48, with coarse receivers (the occlusion walks
            // with a tau per receiver, the gather with tau everywhere on both sides). Variants 1-7
            // turn the dark threshold off (no darkness to take first for each).
            for (int variant = 0; variant < 9; ++variant) {
                if (std::string(scene) == "tube" && variant > 0) continue;  // the animated scene: defaults only
                SCOPED_TRACE(testing::Message() << scene << ", " << bounces << " bounces, variant " << variant);
                OcclusionSettings settings;
                settings.indirect = bounces;
                settings.directional = variant != 1;
                settings.coarseReceivers = variant == 2 || variant == 4 || variant == 6 || variant == 8;
                settings.darkThreshold = variant == 0 ? settings.darkThreshold : variant == 8 ? 48.0f : 0.0f;
                settings.walk = variant >= 5 ? Walk::Subgroup : Walk::Auto;
                settings.passes = variant == 3 ? 2 : 1;
                settings.method = variant == 4 ? Method::DepthMaps : Method::Disks;
                settings.directions = 32;
                settings.coverage = variant == 7 ? Coverage::Bins : settings.coverage;
                render(s, settings);
                // The CPU gathers over the GPU's disks and final results: only the indirect light's
                // own math is compared.
                Hierarchy h = s.hierarchy;
                refitGeometry(h, disks);
                const std::vector<glm::vec4> cpu = computeIndirect(h, s.refinement, disks, final, albedo, settings, &pass1);
                if (variant == 2 || variant == 6) {
                    EXPECT_FALSE(refineByTolerance(s.refinement.carry, pass1, carryTolerance(settings, s.refinement.level, s.refinement.carry.receivers.size())).empty())
                        << "the refine list is empty: its mix is not tested";
                }
                const float scale = std::max(largest(cpu), 1e-6f);
                float worst = 0.0f;
                for (size_t v = 0; v < cpu.size(); ++v) worst = std::max(worst, glm::length(glm::vec3(cpu[v] - indirect[v])));
                EXPECT_LE(worst, 1e-4f * scale) << "largest indirect irradiance " << scale;
                EXPECT_GT(scale, 0.01f) << "no light was gathered";
            }
    }
}

TEST_F(IndirectLight, RedAndGreenBleedOntoTheWhiteBall) {
    const PreparedScene s(builtinScene("bleeding"), SceneOptions{1, "", {}, false});
    OcclusionSettings settings;
    settings.indirect = 1;
    render(s, settings);
    // The ball's vertices are those of its mesh: find its lowest point and the point nearest the
    // wall by their disks' normals.
    size_t down = 0, side = 0;
    float mostDown = 1.0f, mostSide = 1.0f;
    for (size_t v = 0; v < disks.size(); ++v) {
        const glm::vec3 p(disks[v].positionArea), n(disks[v].normal);
        if (p.y < 0.02f || p.x < -0.99f) continue;  // the floor and the wall
        if (n.y < mostDown) mostDown = n.y, down = v;
        if (n.x < mostSide) mostSide = n.x, side = v;
    }
    ASSERT_LT(mostDown, -0.99f);
    ASSERT_LT(mostSide, -0.99f);
    const glm::vec3 under(indirect[down]), beside(indirect[side]);
    std::printf("[          ] indirect irradiance under the ball (%.3f, %.3f, %.3f), beside the wall (%.3f, %.3f, %.3f)\n",
                under.r, under.g, under.b, beside.r, beside.g, beside.b);
    EXPECT_GT(under.r, 2.0f * under.g) << "the red floor lights the ball from below";
    EXPECT_GT(beside.g, 2.0f * beside.r) << "the green wall lights it from the side";
    EXPECT_GT(under.r, 0.05f);
    EXPECT_GT(beside.g, 0.05f);
}

// One bounce against Embree: each ray's hit brings its albedo times the direct light with its own
// ray-traced visibility (accessibility and bent normal from 1024 rays, the key light through a
// shadow ray). dao's disks reflect with dao's own accessibility and an unshadowed key light; the
// difference is what this measures, per channel, against the largest indirect irradiance.
TEST_F(IndirectLight, OneBounceMatchesRayTracing) {
    const PreparedScene s(builtinScene("bleeding"), SceneOptions{1, "", {}, false});
    OcclusionSettings settings;
    settings.indirect = 1;
    render(s, settings);
    std::vector<glm::vec3> positions, normals, albedo, bent;
    for (const shader::Disk& d : disks) {
        positions.emplace_back(d.positionArea);
        normals.emplace_back(d.normal);
    }
    for (const glm::vec4& a : vertexAlbedo(s.cage, s.refinement)) albedo.emplace_back(a);
    ReferenceOptions ro;
    ro.bent = &bent;
    const std::vector<float> accessibility = rayTracedAccessibility(positions, normals, s.refinement.triangles, ro);
    const std::vector<glm::vec3> reference =
        rayTracedIndirect(positions, normals, s.refinement.triangles, albedo, accessibility, bent);
    const IndirectError e = compareIndirect(indirect, reference);
    std::printf("[          ] indirect irradiance against the ray-traced bounce: MAE r %.4f g %.4f b %.4f, bias r %+.4f g %+.4f "
                "b %+.4f; largest %.3f\n",
                e.mae.r, e.mae.g, e.mae.b, e.bias.r, e.bias.g, e.bias.b, e.largest);
    for (int c = 0; c < 3; ++c) EXPECT_LE(e.mae[c], 0.05f * e.largest) << "channel " << c;
    EXPECT_GT(e.largest, 0.1f);
}

TEST(IndirectReference, RefusesMismatchedInputs) {
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}, n(3, glm::vec3(0, 1, 0)), albedo(3, glm::vec3(1.0f));
    const std::vector<float> a(3, 1.0f);
    EXPECT_THROW(rayTracedIndirect(p, n, {0, 2, 1}, albedo, {1.0f}, n), InputError);
    EXPECT_THROW(rayTracedIndirect(p, n, {0, 2, 7}, albedo, a, n), InputError);
    EXPECT_THROW(rayTracedIndirect(p, n, {0, 2}, albedo, a, n), InputError);
    // A lone triangle lights nothing that it does not face: every vertex lies in its plane.
    for (const glm::vec3& e : rayTracedIndirect(p, n, {0, 2, 1}, albedo, a, n)) EXPECT_EQ(e, glm::vec3(0.0f));
}

}  // namespace
