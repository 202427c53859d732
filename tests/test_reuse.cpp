// FrameInputs::reuseOcclusion: a frame whose pose and settings equal the last frame's runs only the
// shade pass and keeps the last results exactly; any change in what the occlusion depends on
// computes it again, to the same result as a renderer that never reused anything.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "dao/prepared_scene.h"
#include "dao/renderer.h"
#include "test_support.h"

using namespace dao;

namespace {

class ReuseOcclusion : public test::GpuTest {
protected:
    static constexpr uint32_t kWidth = 96, kHeight = 72;

    static std::vector<std::string> passNames(const Renderer& r) {
        std::vector<std::string> names;
        for (const auto& s : r.passTimes()) names.push_back(s.name);
        return names;
    }
    static bool ran(const Renderer& r, const std::string& pass) {
        const std::vector<std::string> names = passNames(r);
        return std::find(names.begin(), names.end(), pass) != names.end();
    }
    static void expectSame(const std::vector<shader::Occlusion>& a, const std::vector<shader::Occlusion>& b) {
        ASSERT_EQ(a.size(), b.size());
        size_t differ = 0;
        for (size_t i = 0; i < a.size(); ++i) differ += a[i].bentAccessibility == b[i].bentAccessibility ? 0 : 1;
        EXPECT_EQ(differ, 0u) << "of " << a.size() << " vertices";
    }
};

}  // namespace

TEST_F(ReuseOcclusion, OnlyAnUnchangedFrameKeepsTheLastResults) {
    SceneOptions options;
    options.subdiv = 1;
    const PreparedScene prepared(builtinScene("tube"), options);
    Renderer reusing(*context, prepared, kWidth, kHeight);
    Renderer fresh(*context, prepared, kWidth, kHeight);  // never reuses
    const float aspect = float(kWidth) / float(kHeight);
    FrameInputs in = prepared.frameAt(0.5f, aspect);
    in.reuseOcclusion = true;

    reusing.render(in, Timing::Isolated);  // nothing to reuse yet
    EXPECT_TRUE(ran(reusing, "occlusion1"));
    const std::vector<shader::Occlusion> first = reusing.occlusion();

    // The camera and the display mode move: only the shade pass runs, the results stay, and the
    // picture is the one a full frame draws.
    FrameInputs moved = in;
    moved.camera = prepared.frameAt(0.5f, aspect * 1.3f).camera;
    moved.mode = DAO_MODE_AO;
    reusing.render(moved, Timing::Isolated);
    EXPECT_EQ(passNames(reusing), std::vector<std::string>{"shade"});
    expectSame(reusing.occlusion(), first);
    FrameInputs full = moved;
    full.reuseOcclusion = false;
    fresh.render(full, Timing::Isolated);
    EXPECT_TRUE(ran(fresh, "occlusion1"));
    EXPECT_EQ(reusing.pixels(), fresh.pixels());

    // A new pose: computed again, as the renderer that never reuses computes it.
    FrameInputs later = prepared.frameAt(1.5f, aspect);
    later.reuseOcclusion = true;
    later.boundingSphere = in.boundingSphere;  // (only the depth maps use it: the palette must tell)
    ASSERT_NE(later.palette, in.palette);
    reusing.render(later, Timing::Isolated);
    EXPECT_TRUE(ran(reusing, "occlusion1"));
    later.reuseOcclusion = false;
    fresh.render(later, Timing::Isolated);
    expectSame(reusing.occlusion(), fresh.occlusion());
    bool moves = false;
    const std::vector<shader::Occlusion> second = fresh.occlusion();
    for (size_t i = 0; i < second.size(); ++i) moves = moves || second[i].bentAccessibility.w != first[i].bentAccessibility.w;
    EXPECT_TRUE(moves) << "the pose change moved no accessibility: the test would prove nothing";

    // A new setting at the same pose: computed again.
    later.reuseOcclusion = true;
    later.occlusion.threshold = 4.0f;
    reusing.render(later, Timing::Isolated);
    EXPECT_TRUE(ran(reusing, "occlusion1"));
    later.reuseOcclusion = false;
    fresh.render(later, Timing::Isolated);
    expectSame(reusing.occlusion(), fresh.occlusion());

    // Off (the timing tools): every frame does the whole work, even when nothing changed.
    fresh.render(later, Timing::Isolated);
    EXPECT_TRUE(ran(fresh, "occlusion1"));
}

// The same with GPU timestamps (the viewer's timing on a GPU), and with the depth maps, which also
// read the bounding sphere: a new sphere at the same pose computes them again.
TEST_F(ReuseOcclusion, TimestampsAndDepthMapsReuseOnlyWhatDidNotChange) {
    const PreparedScene prepared(builtinScene("sphere-plane"), SceneOptions{});
    Renderer reusing(*context, prepared, kWidth, kHeight);
    FrameInputs in = prepared.frameAt(0.0f, float(kWidth) / float(kHeight));
    in.reuseOcclusion = true;
    reusing.render(in);
    EXPECT_TRUE(ran(reusing, "occlusion1"));
    reusing.render(in);
    EXPECT_EQ(passNames(reusing), std::vector<std::string>{"shade"});

    in.occlusion.method = Method::DepthMaps;
    in.occlusion.directions = 32;
    in.occlusion.depthMapResolution = 64;
    reusing.render(in, Timing::Isolated);
    EXPECT_TRUE(ran(reusing, "depthmaps"));
    const std::vector<shader::Occlusion> maps = reusing.occlusion();
    reusing.render(in, Timing::Isolated);
    EXPECT_EQ(passNames(reusing), std::vector<std::string>{"shade"});
    expectSame(reusing.occlusion(), maps);
    in.boundingSphere.w *= 1.5f;
    reusing.render(in, Timing::Isolated);
    EXPECT_TRUE(ran(reusing, "depthmaps"));
}
