// The GPU refit and occlusion passes against the CPU reference of the same settings, on the disks
// the GPU computed for the same frame (so only the hierarchy math is compared). Validation is on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <tuple>

#include "dao/error.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "test_support.h"

using namespace dao;

namespace {

PreparedScene makeSetup(Scene scene, int level) { return PreparedScene(std::move(scene), SceneOptions{level, "", {}, false}); }

FrameInputs inputs(const PreparedScene& s, float t, const OcclusionSettings& settings) {
    FrameInputs in = s.frameAt(t);
    in.occlusion = settings;
    in.mode = DAO_MODE_AO;
    return in;
}

}  // namespace

class GpuOcclusion : public test::GpuTest {};

TEST_F(GpuOcclusion, MatchesCpuReferenceForEverySetting) {
    const PreparedScene s = makeSetup(builtinScene(), 1);
    Renderer renderer(*context, s, 32, 32);
    // Every kernel x facing with the defaults, then each option changed on its own.
    std::vector<OcclusionSettings> cases;
    for (Kernel kernel : {Kernel::FormFactor, Kernel::Bunnell})
        for (Facing facing : {Facing::Auto, Facing::Front, Facing::Back, Facing::Both}) {
            OcclusionSettings c;
            c.kernel = kernel;
            c.facing = facing;
            cases.push_back(c);
        }
    // Variant 5: a near field so wide that the walk's near-field list fills up (DAO_NEAR_BLOCKS).
    // Variants 6 and 7: coarse receivers, carried to the other vertices after each pass.
    // Variants 8 and 9: hard switches, and a blend band so wide that blends nest past their slots.
    // Variant 10: no horizon culling (the walk visits the subtrees below each receiver's horizon).
    // Variant 11: the plain cluster limit tau * area (horizonScale and edgeScale 1; the others scale
    // it down for clusters low over the horizon or seen edge-on, clusterLimit).
    // Each variant that walks the hierarchy runs both forms of the GPU walk (Walk::Receiver and
    // Walk::Subgroup; the cases above use Walk::Auto).
    for (int variant = 0; variant < 24; ++variant) {
        const bool brute = variant % 12 == 1 || variant % 12 == 4;
        if (brute && variant >= 12) continue;
        OcclusionSettings c;
        c.walk = variant < 12 ? Walk::Receiver : Walk::Subgroup;
        const int v = variant % 12;
        c.horizonCull = v != 10;
        c.horizonScale = v == 11 ? 1.0f : c.horizonScale;
        c.edgeScale = v == 11 ? 1.0f : c.edgeScale;
        c.coarseReceivers = v == 6 || v == 7;
        c.lodBand = v == 8 ? 0.0f : v == 9 ? 0.6f : c.lodBand;
        // Hard switches with the clusters' disks: the moments' limit (the default's, Shadow) rounds
        // differently on the GPU and the CPU by an ulp, and a hard switch turns that into a cluster
        // opened on one side only (seen: 1 receiver of 3,635, 4 evaluations apart).
        c.clusterNormals = v == 8 ? ClusterNormals::Mean : c.clusterNormals;
        c.passes = v == 0 || v == 4 || v == 7 ? 2 : 1;
        c.blend = 0.6f;
        c.brute = brute;
        c.directional = v != 2;
        c.nearField = v == 3 ? 0.0f : v == 5 ? 1e4f : c.nearField;
        cases.push_back(c);
    }
    // The direction bins instead of the cells (the default): both walks, brute force, pass 2,
    // coarse receivers, a wide near field, and Auto, which takes the bins here (this scene has no
    // buried disks).
    for (int variant = 0; variant < 7; ++variant) {
        OcclusionSettings c;
        c.coverage = variant == 6 ? Coverage::Auto : Coverage::Bins;
        c.walk = variant == 1 ? Walk::Subgroup : Walk::Receiver;
        c.brute = variant == 2;
        c.passes = variant == 3 ? 2 : 1;
        c.blend = 0.6f;
        c.coarseReceivers = variant == 4;
        c.nearField = variant == 5 ? 1e4f : c.nearField;
        cases.push_back(c);
    }
    // The clusters' leaf normals in the walk (limit, shadow): both walks, pass 2 (whose refit check
    // below covers the moments), coarse receivers, the cells, and the kernels' facings.
    for (int variant = 0; variant < 7; ++variant) {
        OcclusionSettings c;
        c.clusterNormals = variant == 0 ? ClusterNormals::Limit : ClusterNormals::Shadow;
        c.walk = variant == 2 ? Walk::Subgroup : Walk::Receiver;
        c.passes = variant == 3 ? 2 : 1;
        c.blend = 0.6f;
        c.coarseReceivers = variant == 4;
        c.cellFootprint = variant == 5 ? 0.0f : c.cellFootprint;  // (the cells without a least footprint)
        c.facing = variant == 6 ? Facing::Front : c.facing;
        c.kernel = variant == 6 ? Kernel::Bunnell : c.kernel;
        cases.push_back(c);
    }
    std::set<std::tuple<int, bool, bool>> changesChecked;  // cluster normals, footprint, cells
    // The CPU reference does not depend on the GPU walk's form: one result per setting and disks,
    // which both walks' frames are held to (the slow part of this test under the sanitizers).
    struct CpuResult {
        OcclusionSettings settings;  // walk Auto
        std::vector<shader::Disk> disks;
        Hierarchy hierarchy;         // refitted
        std::vector<shader::Occlusion> pass1, final;
        std::vector<uint32_t> evaluations;  // one pass, fine receivers, the walk: per receiver
    };
    std::vector<CpuResult> cpuResults;
    for (const OcclusionSettings& settings : cases) {
        SCOPED_TRACE(testing::Message() << "kernel " << int(settings.kernel) << " facing " << int(settings.facing)
                                        << " passes " << settings.passes << " brute " << settings.brute << " bins "
                                        << settings.directional << " near " << settings.nearField << " coarse "
                                        << settings.coarseReceivers << " band " << settings.lodBand << " cull "
                                        << settings.horizonCull << " scales " << settings.horizonScale << " " << settings.edgeScale
                                        << " walk " << int(settings.walk) << " coverage " << int(settings.coverage) << " footprint " << settings.cellFootprint
                                        << " cluster normals " << int(settings.clusterNormals));
        renderer.render(inputs(s, 1.7f, settings));
        const std::vector<shader::Disk> disks = renderer.disks();
        // The clip's darkness for the dark threshold (on by default), as the first frame took it;
        // DarkThresholdTakesTheClipsDarknessAndMatchesCpu below tests how.
        const std::vector<float> darkness = renderer.darkness();
        const bool counted = !settings.brute && !settings.coarseReceivers && settings.passes == 1;
        OcclusionSettings key = settings;
        key.walk = Walk::Auto;
        auto found = std::find_if(cpuResults.begin(), cpuResults.end(), [&](const CpuResult& r) {
            return r.settings == key && r.disks.size() == disks.size() &&
                   std::memcmp(r.disks.data(), disks.data(), disks.size() * sizeof(shader::Disk)) == 0;
        });
        if (found == cpuResults.end()) {
            CpuResult r{key, disks, s.hierarchy, {}, {}, {}};
            if (counted) {  // computeOcclusion's refit and pass 1, with the evaluations
                refitGeometry(r.hierarchy, disks);
                r.pass1 = occlusionPass(r.hierarchy, s.refinement, disks, settings, 1, &r.evaluations, &darkness);
                r.final = r.pass1;
            } else {
                r.final = computeOcclusion(r.hierarchy, s.refinement, disks, settings, &r.pass1, &darkness);
            }
            cpuResults.push_back(std::move(r));
            found = cpuResults.end() - 1;
        }
        const Hierarchy& cpu = found->hierarchy;
        const std::vector<shader::Occlusion>& cpuPass1 = found->pass1;
        const std::vector<shader::Occlusion>& cpuFinal = found->final;
        const std::vector<shader::Occlusion> gpuPass1 = renderer.pass1();
        const std::vector<shader::Occlusion> gpuFinal = renderer.occlusion();
        float worstPass1 = 0.0f, worstFinal = 0.0f, worstBent = 0.0f;
        for (size_t v = 0; v < disks.size(); ++v) {
            worstPass1 =
                std::max(worstPass1, std::abs(cpuPass1[v].bentAccessibility.w - gpuPass1[v].bentAccessibility.w));
            worstFinal =
                std::max(worstFinal, std::abs(cpuFinal[v].bentAccessibility.w - gpuFinal[v].bentAccessibility.w));
            worstBent = std::max(worstBent, glm::length(glm::vec3(cpuFinal[v].bentAccessibility) -
                                                        glm::vec3(gpuFinal[v].bentAccessibility)));
        }
        EXPECT_LE(worstPass1, 1e-4f);
        EXPECT_LE(worstFinal, 1e-4f);
        EXPECT_LE(worstBent, 1e-3f);
        const bool cells = usesCoverageCells(settings, s.hierarchy.layered());
        const bool footprint = cellFootprintFor(settings, s.hierarchy.layered()) > 0.0f;
        if (!settings.brute && (settings.clusterNormals != ClusterNormals::Mean || footprint) &&
            changesChecked.insert({int(settings.clusterNormals), footprint, cells}).second) {
            // The setting changes what this scene computes, so that matching means something
            // (once for each such setting: the CPU reference is the slow part under the sanitizers).
            // One setting at a time: the cluster normals where they are not Mean, else the footprint.
            OcclusionSettings plain = settings;
            if (settings.clusterNormals != ClusterNormals::Mean)
                plain.clusterNormals = ClusterNormals::Mean;
            else
                plain.cellFootprint = 0.0f;
            Hierarchy other = s.hierarchy;
            const std::vector<shader::Occlusion> cpuPlain = computeOcclusion(other, s.refinement, disks, plain, nullptr, &darkness);
            float changed = 0.0f;
            for (size_t v = 0; v < disks.size(); ++v)
                changed = std::max(changed, std::abs(cpuPlain[v].bentAccessibility.w - cpuFinal[v].bentAccessibility.w));
            EXPECT_GT(changed, 1e-3f);
        }
        if (counted) {
            // Either walk evaluates exactly each receiver's own emitters (culled or not).
            EXPECT_EQ(found->evaluations, renderer.evaluations());
        }
        if (settings.passes == 2 && !settings.brute) {
            // The GPU refit (geometry and pass-1 accessibility) matches the CPU's.
            const std::vector<shader::DiskNode> nodes = renderer.nodes();
            float worstNode = 0.0f, worstMoment = 0.0f;
            for (size_t i = 0; i < nodes.size(); ++i) {
                worstNode = std::max(worstNode, glm::length(nodes[i].positionArea - cpu.nodes[i].positionArea) /
                                                    std::max(1.0f, cpu.nodes[i].positionArea.w));
                worstNode = std::max(worstNode, glm::length(glm::vec3(nodes[i].normalRadius - cpu.nodes[i].normalRadius)));
                worstNode = std::max(worstNode, std::abs(nodes[i].accessibility.x - cpu.nodes[i].accessibility.x));
                worstNode = std::max(worstNode, std::abs(nodes[i].normalRadius.w - cpu.nodes[i].normalRadius.w) /
                                                    std::max(1.0f, cpu.nodes[i].normalRadius.w));
                // The leaf normals' moments: the same halves but where rounding fell the other way.
                const shader::NormalMoments g = shader::normalMoments(nodes[i]), c = shader::normalMoments(cpu.nodes[i]);
                worstMoment = std::max({worstMoment, glm::length(g.mean - c.mean), glm::length(g.diagonal - c.diagonal),
                                        glm::length(g.offDiagonal - c.offDiagonal)});
            }
            EXPECT_LE(worstNode, 1e-4f);
            EXPECT_LE(worstMoment, 1e-3f);
        }
    }
}

TEST_F(GpuOcclusion, TwoRunsOfTheSameFrameAreIdentical) {
    const PreparedScene s = makeSetup(builtinScene(), 1);
    Renderer renderer(*context, s, 48, 48);
    renderer.render(inputs(s, 2.2f, {}));
    const std::vector<shader::Occlusion> a = renderer.occlusion();
    const std::vector<uint8_t> pa = renderer.pixels();
    renderer.render(inputs(s, 0.4f, {}));
    renderer.render(inputs(s, 2.2f, {}));
    const std::vector<shader::Occlusion> b = renderer.occlusion();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(shader::Occlusion)));
    EXPECT_EQ(pa, renderer.pixels());
}

TEST_F(GpuOcclusion, MatchesCpuReferenceOnTheHandAtLevelTwo) {
    // Catmull-Clark level 2 of curled fingers: skewed quads, contact, the near field everywhere.
    const PreparedScene s = makeSetup(builtinScene("hand"), 2);
    // The finger bases inside the palm are buried: the GPU refit must drop them as the CPU's does.
    size_t buriedLeaves = 0;
    for (uint32_t i = 0; i < s.hierarchy.levels[0].count; ++i)
        buriedLeaves += shader::nodeIsBuried(s.hierarchy.nodes[s.hierarchy.levels[0].first + i].links);
    EXPECT_GT(buriedLeaves, 100u);
    EXPECT_EQ(s.hierarchy.buriedLeaves, buriedLeaves);
    EXPECT_TRUE(usesCoverageCells(OcclusionSettings{}, s.hierarchy.layered())) << "a layered scene: the cells by default";
    Renderer renderer(*context, s, 32, 32);
    const OcclusionSettings settings;
    renderer.render(inputs(s, 1.5f, settings));
    const std::vector<shader::Disk> disks = renderer.disks();
    const std::vector<float> darkness = renderer.darkness();  // (the default's dark threshold)
    // One pass with fine receivers (the defaults): computeOcclusion is the refit and pass 1, here
    // with the evaluations, which are exactly the emitters of each receiver's own walk.
    ASSERT_EQ(settings.passes, 1);
    ASSERT_FALSE(settings.coarseReceivers);
    Hierarchy cpu = s.hierarchy;
    refitGeometry(cpu, disks);
    std::vector<uint32_t> cpuEvaluations;
    const std::vector<shader::Occlusion> cpuFinal = occlusionPass(cpu, s.refinement, disks, settings, 1, &cpuEvaluations, &darkness);
    const std::vector<shader::Occlusion> gpuFinal = renderer.occlusion();
    float worst = 0.0f;
    for (size_t v = 0; v < disks.size(); ++v)
        worst = std::max(worst, std::abs(cpuFinal[v].bentAccessibility.w - gpuFinal[v].bentAccessibility.w));
    EXPECT_LE(worst, 1e-4f);
    EXPECT_EQ(cpuEvaluations, renderer.evaluations());
    // The same with coarse receivers (a listed subset of the leaves) and their carry.
    OcclusionSettings coarse = settings;
    coarse.coarseReceivers = true;
    renderer.render(inputs(s, 1.5f, coarse));
    std::vector<shader::Occlusion> cpuCoarsePass1;
    const std::vector<shader::Occlusion> cpuCoarse = computeOcclusion(cpu, s.refinement, disks, coarse, &cpuCoarsePass1, &darkness);
    const std::vector<shader::Occlusion> gpuCoarse = renderer.occlusion();
    // Some carried vertices are computed directly (their parents differ by about the tolerance or
    // more), not all; the weight of their own result varies smoothly with that spread, so CPU and
    // GPU agree there too.
    // 7,178 receivers: the default tolerance is the doubled one (carryTolerance), and the GPU's
    // refine list is as long as the CPU's at that tolerance, but for vertices whose parents' spread
    // lies within rounding of where the list starts (0.75 times the tolerance).
    ASSERT_EQ(carryTolerance(coarse, 2, s.refinement.carry.receivers.size()), 0.3f);
    const std::vector<RefinedVertex> refined = refineByTolerance(s.refinement.carry, cpuCoarsePass1, 0.3f);
    EXPECT_GE(renderer.refinedEvaluations().size(), refineByTolerance(s.refinement.carry, cpuCoarsePass1, 0.3f * (1.0f + 1e-4f)).size());
    EXPECT_LE(renderer.refinedEvaluations().size(), refineByTolerance(s.refinement.carry, cpuCoarsePass1, 0.3f * (1.0f - 1e-4f)).size());
    EXPECT_GT(refined.size(), 0u);
    EXPECT_LT(refined.size(), s.refinement.carry.carried.size() / 2);
    EXPECT_TRUE(std::any_of(refined.begin(), refined.end(), [](const RefinedVertex& r) { return r.weight < 1.0f; }));
    EXPECT_TRUE(std::any_of(refined.begin(), refined.end(), [](const RefinedVertex& r) { return r.weight == 1.0f; }));
    worst = 0.0f;
    for (size_t v = 0; v < disks.size(); ++v)
        worst = std::max(worst, std::abs(cpuCoarse[v].bentAccessibility.w - gpuCoarse[v].bentAccessibility.w));
    EXPECT_LE(worst, 1e-4f);
    occlusionPass(cpu, s.refinement, disks, coarse, 1, &cpuEvaluations, &darkness);
    EXPECT_EQ(cpuEvaluations.size(), s.refinement.carry.receivers.size());
    EXPECT_EQ(cpuEvaluations, renderer.evaluations());
}

TEST_F(GpuOcclusion, DarkThresholdTakesTheClipsDarknessAndMatchesCpu) {
    // OcclusionSettings::darkThreshold: each receiver's tau from its largest darkness over the
    // clip, which the renderer takes once (calibrateDarkness) before its first frame that needs it.
    const PreparedScene s = makeSetup(builtinScene(), 1);
    const std::vector<FrameInputs> poses = s.darknessPoses();
    ASSERT_EQ(poses.size(), size_t(kDarknessPoses)) << "an animated scene: poses spread over its clip";
    Renderer renderer(*context, s, 32, 32);
    OcclusionSettings settings;
    settings.darkThreshold = 48.0f;
    settings.darkFrom = 0.05f;
    settings.darkTo = 0.25f;
    EXPECT_FALSE(renderer.darknessCalibrated());
    renderer.render(inputs(s, 1.7f, settings));
    ASSERT_TRUE(renderer.darknessCalibrated());
    const std::vector<float> darkness = renderer.darkness();
    const double darknessMs = renderer.darknessMs();

    // The darkness is the largest 1 - pass-1 accessibility over the poses, at darknessSettings:
    // each pose rendered on its own by another renderer.
    {
        Renderer single(*context, s, 32, 32);
        std::vector<float> largest(darkness.size(), 0.0f);
        for (const FrameInputs& pose : poses) {
            FrameInputs in = pose;
            in.occlusion = darknessSettings(!s.refinement.carry.receivers.empty());
            single.render(in);
            const std::vector<shader::Occlusion> p1 = single.pass1();
            for (size_t v = 0; v < largest.size(); ++v) largest[v] = std::max(largest[v], 1.0f - p1[v].bentAccessibility.w);
        }
        EXPECT_EQ(largest, darkness);
        EXPECT_FALSE(single.darknessCalibrated()) << "frames without a dark threshold take no darkness";
    }
    // The CPU takes the same darkness from the same poses (computeDarkness: dao-accuracy's).
    {
        PreparedScene copy = s;
        const std::vector<float> cpuDarkness = computeDarkness(copy);
        ASSERT_EQ(cpuDarkness.size(), darkness.size());
        float worst = 0.0f;
        for (size_t v = 0; v < darkness.size(); ++v) worst = std::max(worst, std::abs(cpuDarkness[v] - darkness[v]));
        EXPECT_LE(worst, 1e-4f);
    }
    // The ramp splits this scene: lit receivers, dark ones, and some between.
    size_t lit = 0, between = 0, dark = 0;
    for (float d : darkness) (d <= settings.darkFrom ? lit : d >= settings.darkTo ? dark : between)++;
    EXPECT_GT(lit, darkness.size() / 10);
    EXPECT_GT(between, darkness.size() / 20);
    EXPECT_GT(dark, darkness.size() / 100);

    // GPU against CPU with that darkness: both walks, coarse receivers with the refine list, and
    // pass 2 (all with the cells and their footprint, the defaults), and the bins. The darkness
    // stays as taken: later frames do not take it again.
    for (int variant = 0; variant < 4; ++variant) {
        SCOPED_TRACE(variant == 0 ? "receiver walk" : variant == 1 ? "subgroup walk" : variant == 2 ? "coarse receivers, pass 2" : "bins");
        OcclusionSettings c = settings;
        c.walk = variant == 1 ? Walk::Subgroup : Walk::Receiver;
        c.coarseReceivers = variant >= 2;
        c.passes = variant == 2 ? 2 : 1;
        c.coverage = variant == 3 ? Coverage::Bins : c.coverage;
        renderer.render(inputs(s, 1.7f, c));
        EXPECT_EQ(renderer.darkness(), darkness);
        EXPECT_EQ(renderer.darknessMs(), darknessMs) << "the darkness is taken once";
        const std::vector<shader::Disk> disks = renderer.disks();
        Hierarchy cpu = s.hierarchy;
        std::vector<shader::Occlusion> cpuPass1;
        const std::vector<shader::Occlusion> cpuFinal = computeOcclusion(cpu, s.refinement, disks, c, &cpuPass1, &darkness);
        const std::vector<shader::Occlusion> gpuPass1 = renderer.pass1(), gpuFinal = renderer.occlusion();
        float worstPass1 = 0.0f, worstFinal = 0.0f;
        for (size_t v = 0; v < disks.size(); ++v) {
            worstPass1 = std::max(worstPass1, std::abs(cpuPass1[v].bentAccessibility.w - gpuPass1[v].bentAccessibility.w));
            worstFinal = std::max(worstFinal, std::abs(cpuFinal[v].bentAccessibility.w - gpuFinal[v].bentAccessibility.w));
        }
        EXPECT_LE(worstPass1, 1e-4f);
        EXPECT_LE(worstFinal, 1e-4f);
        std::vector<uint32_t> cpuEvaluations;
        occlusionPass(cpu, s.refinement, disks, c, 1, &cpuEvaluations, &darkness);
        if (c.passes == 1) {
            EXPECT_EQ(cpuEvaluations, renderer.evaluations());
        }
        if (c.coarseReceivers) {
            // The refine list walks with its vertices' own tau too: its evaluation counts (of the
            // last pass) against the CPU's for the same vertices.
            const std::vector<RefinedVertex> list = refineByTolerance(
                s.refinement.carry, cpuPass1, carryTolerance(c, s.refinement.level, s.refinement.carry.receivers.size()));
            ASSERT_FALSE(list.empty()) << "the refine list is empty: its tau is not tested";
            Hierarchy refitted = s.hierarchy;
            refitGeometry(refitted, disks);
            if (c.passes == 2) refitAccessibility(refitted, cpuPass1);
            std::vector<uint32_t> listed, listCounts;
            for (const RefinedVertex& rv : list) listed.push_back(rv.vertex);
            occlusionPassFor(refitted, s.refinement, disks, c, c.passes, listed, &listCounts, &darkness);
            std::vector<uint32_t> gpuCounts = renderer.refinedEvaluations();
            std::sort(gpuCounts.begin(), gpuCounts.end());
            std::sort(listCounts.begin(), listCounts.end());
            ASSERT_EQ(gpuCounts.size(), listCounts.size()) << "the GPU's refine list is not the CPU's";
            EXPECT_EQ(gpuCounts, listCounts);
        }
        if (variant != 0) continue;
        // The setting changes what is computed: the dark receivers walk deeper, the lit ones as with
        // tau everywhere, so matching means something.
        OcclusionSettings uniform = c;
        uniform.darkThreshold = 0.0f;
        std::vector<uint32_t> uniformEvaluations;
        const std::vector<shader::Occlusion> cpuUniform = occlusionPass(cpu, s.refinement, disks, uniform, 1, &uniformEvaluations);
        float changed = 0.0f;
        size_t deeper = 0, same = 0, litDiffer = 0;
        for (size_t v = 0; v < disks.size(); ++v) {
            changed = std::max(changed, std::abs(cpuUniform[v].bentAccessibility.w - cpuPass1[v].bentAccessibility.w));
            deeper += cpuEvaluations[v] > uniformEvaluations[v];
            same += cpuEvaluations[v] == uniformEvaluations[v];
            litDiffer += darkness[v] <= settings.darkFrom && cpuEvaluations[v] != uniformEvaluations[v];
        }
        EXPECT_GT(changed, 1e-3f);
        EXPECT_GT(deeper, dark);
        EXPECT_GE(same, lit);
        EXPECT_EQ(litDiffer, 0u);
    }

    // Brute force ignores the threshold, and takes no darkness.
    {
        Renderer bruteRenderer(*context, s, 32, 32);
        OcclusionSettings brute = settings, plainBrute;
        brute.brute = plainBrute.brute = true;
        bruteRenderer.render(inputs(s, 1.7f, brute));
        EXPECT_FALSE(bruteRenderer.darknessCalibrated());
        const std::vector<shader::Occlusion> withThreshold = bruteRenderer.occlusion();
        bruteRenderer.render(inputs(s, 1.7f, plainBrute));
        const std::vector<shader::Occlusion> without = bruteRenderer.occlusion();
        ASSERT_EQ(withThreshold.size(), without.size());
        EXPECT_EQ(0, std::memcmp(withThreshold.data(), without.data(), without.size() * sizeof(shader::Occlusion)));
        // Out of range: refused before any work.
        for (const auto& [threshold, from, to] : std::vector<std::tuple<float, float, float>>{
                 {-1.0f, 0.1f, 0.3f}, {NAN, 0.1f, 0.3f}, {32.0f, 0.4f, 0.3f}, {32.0f, -0.1f, 0.3f}, {32.0f, 0.1f, 1.5f}, {32.0f, NAN, 0.3f}}) {
            OcclusionSettings bad = settings;
            bad.darkThreshold = threshold;
            bad.darkFrom = from;
            bad.darkTo = to;
            EXPECT_THROW(bruteRenderer.render(inputs(s, 1.7f, bad)), InputError) << threshold << " " << from << " " << to;
        }
        EXPECT_FALSE(bruteRenderer.darknessCalibrated());
    }

    // Without the darkness: the CPU reference refuses, and a renderer made from parts, which has no
    // clip to take it over, refuses until it is given poses.
    Hierarchy cpu = s.hierarchy;
    const std::vector<shader::Disk> disks = renderer.disks();
    refitGeometry(cpu, disks);
    EXPECT_THROW(occlusionPass(cpu, s.refinement, disks, settings, 1), std::invalid_argument);
    const std::vector<float> short_(disks.size() - 1, 0.0f);
    EXPECT_THROW(occlusionPass(cpu, s.refinement, disks, settings, 1, nullptr, &short_), std::invalid_argument);
    Renderer parts(*context, s.cage, s.refinement, s.hierarchy, 32, 32);
    EXPECT_THROW(parts.render(inputs(s, 1.7f, settings)), std::logic_error);
    EXPECT_THROW(parts.calibrateDarkness({}), std::invalid_argument);
    parts.calibrateDarkness(poses);
    EXPECT_EQ(parts.darkness(), darkness);
    EXPECT_GT(parts.darknessMs(), 0.0);
    parts.render(inputs(s, 1.7f, settings));
    EXPECT_EQ(parts.occlusion().size(), disks.size());
}

TEST_F(GpuOcclusion, AWalkCutShortIsFlaggedAndRefused) {
    // The walk counts its loop iterations against a limit; a walk that reaches it stops and is
    // flagged, and the renderer refuses the frame. Here the limit is set low on purpose: lavapipe
    // imposes 65,535 of its own, which is flagged the same way.
    const PreparedScene s = makeSetup(builtinScene(), 1);
    Renderer renderer(*context, s, 32, 32);
    for (const int variant : {0, 1, 2}) {
        const bool brute = variant == 2;
        SCOPED_TRACE(brute ? "brute force" : variant == 0 ? "receiver walk" : "subgroup walk");
        OcclusionSettings settings;
        settings.brute = brute;
        settings.walk = variant == 0 ? Walk::Receiver : Walk::Subgroup;
        renderer.render(inputs(s, 1.0f, settings));
        EXPECT_NO_THROW(renderer.checkWalksComplete());
        const std::vector<uint32_t> full = renderer.evaluations();
        settings.iterationLimit = 40;
        renderer.render(inputs(s, 1.0f, settings));
        EXPECT_THROW(renderer.checkWalksComplete(), WalkCutShortError);
        const std::vector<uint32_t> cut = renderer.evaluations();
        ASSERT_EQ(cut.size(), full.size());
        size_t fewer = 0;
        for (size_t v = 0; v < cut.size(); ++v) fewer += cut[v] < full[v];
        EXPECT_GT(fewer, cut.size() / 2) << "the cut walks evaluated fewer emitters";
    }
}

TEST_F(GpuOcclusion, ChunkedBruteForceMatchesCpu) {
    // 14k disks: brute force runs as two chunks of DAO_BRUTE_CHUNK emitters on the GPU, which
    // carry their bins, or their coverage cells, from one chunk to the next (BruteState). Every
    // receiver goes through both chunks, so the CPU side checks every 7th of them and the last, against all
    // 14k emitters (the whole CPU brute force took 4 minutes under AddressSanitizer).
    const PreparedScene s = makeSetup(builtinScene(), 2);
    ASSERT_GT(s.refinement.vertexCount(), DAO_BRUTE_CHUNK);
    Renderer renderer(*context, s, 32, 32);
    for (const Coverage coverage : {Coverage::Bins, Coverage::Cells}) {
        SCOPED_TRACE(coverage == Coverage::Cells ? "cells" : "bins");
        OcclusionSettings settings;
        settings.brute = true;
        settings.coverage = coverage;
        settings.nearField = 0.0f;  // keeps the CPU side quick
        renderer.render(inputs(s, 2.0f, settings));
        renderer.checkWalksComplete();
        const std::vector<shader::Disk> disks = renderer.disks();
        Hierarchy cpu = s.hierarchy;
        refitGeometry(cpu, disks);
        std::vector<uint32_t> sample;
        for (uint32_t v = 0; v < disks.size(); v += 7) sample.push_back(v);
        sample.push_back(uint32_t(disks.size() - 1));
        const std::vector<shader::Occlusion> cpuPass = occlusionPassFor(cpu, s.refinement, disks, settings, 1, sample);
        const std::vector<shader::Occlusion> gpuFinal = renderer.occlusion();
        const std::vector<uint32_t> evaluations = renderer.evaluations();
        for (size_t v = 0; v < disks.size(); ++v) ASSERT_EQ(evaluations[v], s.hierarchy.leafCount());
        float worst = 0.0f;
        for (uint32_t v : sample) {
            ASSERT_GT(glm::length(glm::vec3(cpuPass[v].bentAccessibility)), 0.5f) << "vertex " << v << " was not computed on the CPU";
            worst = std::max(worst, std::abs(cpuPass[v].bentAccessibility.w - gpuFinal[v].bentAccessibility.w));
        }
        EXPECT_LE(worst, 1e-4f);
    }
}

TEST_F(GpuOcclusion, BothWalksGiveTheSameBitsAndTheSubgroupWalkStepsThroughTheUnion) {
    // Each form runs what it says: at the lowest iteration limit under which every receiver walk
    // completes, the subgroup walk, which steps through the union of its lanes' walks, is cut short.
    const PreparedScene s = makeSetup(builtinScene(), 1);
    Renderer renderer(*context, s, 32, 32);
    OcclusionSettings settings;
    const auto completes = [&](Walk walk, uint32_t limit) {
        settings.walk = walk;
        settings.iterationLimit = limit;
        renderer.render(inputs(s, 1.0f, settings));
        try {
            renderer.checkWalksComplete();
            return true;
        } catch (const WalkCutShortError&) {
            return false;
        }
    };
    uint32_t lo = 1, hi = 1u << 16;  // the receiver walk: cut short at lo, complete at hi
    ASSERT_FALSE(completes(Walk::Receiver, lo));
    ASSERT_TRUE(completes(Walk::Receiver, hi));
    while (hi - lo > 1) {
        const uint32_t mid = lo + (hi - lo) / 2;
        (completes(Walk::Receiver, mid) ? hi : lo) = mid;
    }
    EXPECT_FALSE(completes(Walk::Subgroup, hi)) << "limit " << hi;
    EXPECT_TRUE(completes(Walk::Subgroup, 2 * hi)) << "limit " << 2 * hi;
    // Without a limit both forms evaluate the same emitters in the same order: the same bits.
    settings.iterationLimit = OcclusionSettings{}.iterationLimit;
    for (const bool coarse : {false, true}) {
        settings.coarseReceivers = coarse;
        settings.walk = Walk::Receiver;
        renderer.render(inputs(s, 1.0f, settings));
        const std::vector<shader::Occlusion> a = renderer.occlusion();
        settings.walk = Walk::Subgroup;
        renderer.render(inputs(s, 1.0f, settings));
        const std::vector<shader::Occlusion> b = renderer.occlusion();
        ASSERT_EQ(a.size(), b.size());
        EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(shader::Occlusion))) << "coarse " << coarse;
    }
}

TEST_F(GpuOcclusion, AutoWalkIsTheReceiverWalkOnCpuDevices) {
    const bool cpuDevice = context->properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    EXPECT_EQ(resolvedWalk(*context, Walk::Auto), cpuDevice ? Walk::Receiver : Walk::Subgroup);
    EXPECT_EQ(resolvedWalk(*context, Walk::Receiver), Walk::Receiver);
    EXPECT_EQ(resolvedWalk(*context, Walk::Subgroup), Walk::Subgroup);
    EXPECT_STREQ(walkName(*context, Walk::Subgroup), "subgroup");
}
