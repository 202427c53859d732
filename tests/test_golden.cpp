// Golden-image regression renders on lavapipe (filament-style): each case renders offscreen and
// is compared with tests/golden/<case>.png under a per-case tolerance (largest channel difference
// allowed per pixel, and the share of pixels allowed to exceed it). On failure the actual image
// and a diff image (differences amplified 8x, failing pixels red) are written next to the test
// binary under golden-out/. Regenerate on purpose with scripts/update-goldens.sh
// (DAO_UPDATE_GOLDENS=1 writes the goldens into the source tree instead of comparing).
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "dao/io.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace dao;

namespace {

constexpr uint32_t kWidth = 160, kHeight = 120;

struct GoldenCase {
    std::string name;   // file stem in tests/golden
    std::string model;  // a built-in scene's name (BuiltinScenesInEveryMode) or a shared model's (SharedModels)
    uint32_t mode;
    float time;
    int maxChannelDiff;     // a pixel fails when a channel differs by more
    double maxFailingShare; // the case fails when more pixels than this share fail
    uint32_t indirect = 0;  // bounces of indirect light
};

std::vector<uint8_t> renderCase(gpu::Context& context, const Scene& scene, const GoldenCase& c) {
    const PreparedScene prepared(scene);
    Renderer renderer(context, prepared, kWidth, kHeight);
    FrameInputs in = prepared.frameAt(c.time, float(kWidth) / float(kHeight));
    in.mode = c.mode;
    in.occlusion.indirect = c.indirect;
    renderer.render(in);
    return renderer.pixels();
}

void compareWithGolden(const std::vector<uint8_t>& actual, const GoldenCase& c) {
    const fs::path golden = fs::path(DAO_SOURCE_DIR) / "tests" / "golden" / (c.name + ".png");
    if (std::getenv("DAO_UPDATE_GOLDENS")) {
        fs::create_directories(golden.parent_path());
        writePng(golden.string(), kWidth, kHeight, actual);
        std::printf("updated %s\n", golden.c_str());
        return;
    }
    int w = 0, h = 0, channels = 0;
    uint8_t* data = stbi_load(golden.c_str(), &w, &h, &channels, 4);
    ASSERT_NE(data, nullptr) << golden << " is missing: run scripts/update-goldens.sh";
    std::vector<uint8_t> expected(data, data + size_t(w) * h * 4);
    stbi_image_free(data);
    ASSERT_EQ(w, int(kWidth));
    ASSERT_EQ(h, int(kHeight));
    std::vector<uint8_t> diff(actual.size(), 255);
    size_t failing = 0;
    int worst = 0;
    for (size_t p = 0; p < actual.size(); p += 4) {
        int d = 0;
        for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(actual[p + k]) - int(expected[p + k])));
        worst = std::max(worst, d);
        const bool fail = d > c.maxChannelDiff;
        failing += fail;
        for (int k = 0; k < 3; ++k) diff[p + k] = uint8_t(std::min(255, 8 * std::abs(int(actual[p + k]) - int(expected[p + k]))));
        if (fail) diff[p] = 255, diff[p + 1] = 0, diff[p + 2] = 0;
    }
    const double share = double(failing) / double(actual.size() / 4);
    if (share > c.maxFailingShare) {
        const fs::path out = fs::current_path() / "golden-out";
        fs::create_directories(out);
        writePng((out / (c.name + ".actual.png")).string(), kWidth, kHeight, actual);
        writePng((out / (c.name + ".diff.png")).string(), kWidth, kHeight, diff);
        ADD_FAILURE() << c.name << ": " << failing << " pixels (" << 100.0 * share << " %) differ by more than "
                      << c.maxChannelDiff << " (worst " << worst << "); see " << (out / (c.name + ".actual.png")) << " and "
                      << (out / (c.name + ".diff.png"));
    }
}

}  // namespace

class Golden : public test::GpuTest {};

TEST_F(Golden, BuiltinScenesInEveryMode) {
    const std::vector<GoldenCase> cases = {
        {"tube_shaded", "tube", DAO_MODE_SHADED, 2.0f, 6, 0.002},
        {"tube_ao", "tube", DAO_MODE_AO, 2.0f, 6, 0.002},
        {"tube_bent", "tube", DAO_MODE_BENT, 2.0f, 6, 0.002},
        {"tube_clusters", "tube", DAO_MODE_CLUSTERS, 2.0f, 6, 0.002},
        {"tube_normals", "tube", DAO_MODE_NORMALS, 2.0f, 6, 0.002},
        {"sphere-plane_ao", "sphere-plane", DAO_MODE_AO, 0.0f, 6, 0.002},
        {"ball-bowl_shaded", "ball-bowl", DAO_MODE_SHADED, 0.0f, 6, 0.002},
        {"hand_ao", "hand", DAO_MODE_AO, 1.5f, 6, 0.002},
        // Colour bleeding: one bounce of indirect light (issue 11).
        {"bleeding_indirect", "bleeding", DAO_MODE_SHADED, 0.0f, 6, 0.002, 1},
    };
    for (const GoldenCase& c : cases) compareWithGolden(renderCase(*context, builtinScene(c.model), c), c);
}

TEST_F(Golden, SharedModels) {
    const std::vector<GoldenCase> cases = {
        {"cesiumman_shaded", "CesiumMan", DAO_MODE_SHADED, 1.0f, 6, 0.002},
        {"cesiumman_ao", "CesiumMan", DAO_MODE_AO, 1.0f, 6, 0.002},
        {"fox_ao", "Fox", DAO_MODE_AO, 1.0f, 6, 0.002},
        // The base colour textures, sampled through face-varying UVs (issue 11).
        {"cesiumman_albedo", "CesiumMan", DAO_MODE_ALBEDO, 1.0f, 6, 0.002},
        {"fox_shaded", "Fox", DAO_MODE_SHADED, 1.0f, 6, 0.002},
    };
    size_t ran = 0;
    for (const GoldenCase& c : cases) {
        const std::string path = test::sharedModel(c.model);
        if (path.empty()) continue;
        ++ran;
        compareWithGolden(renderCase(*context, loadGltf(path), c), c);
    }
    if (ran == 0) GTEST_SKIP() << "no shared models at " << test::modelsDir();
}
