// dao-viewer under Xvfb: a few frames with validation on, then the screenshot must exist and show
// the scene (not the background alone). Skips when xvfb-run is not installed.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <sys/wait.h>

#include <gtest/gtest.h>

#include "test_support.h"
#include <stb_image.h>

namespace fs = std::filesystem;

namespace {

// The share of the screenshot's pixels that are not the background (the scene is drawn); -1 when
// there is no screenshot. Its size in *w, *h.
double coveredShare(const fs::path& shot, int* w, int* h) {
    int n = 0;
    uint8_t* px = stbi_load(shot.c_str(), w, h, &n, 4);
    if (!px) return -1.0;
    size_t covered = 0;
    for (int i = 0; i < *w * *h; ++i) {
        const uint8_t* p = px + 4 * i;
        if (std::abs(int(p[0]) - 246) + std::abs(int(p[1]) - 247) + std::abs(int(p[2]) - 250) > 12) ++covered;
    }
    stbi_image_free(px);
    return double(covered) / double(*w * *h);
}

}  // namespace

TEST(Viewer, RunsUnderXvfbAndWritesAScreenshot) {
    DAO_REQUIRE_DEVICE();
    if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
    const fs::path shot = fs::path(testing::TempDir()) / "viewer_screenshot.png";
    fs::remove(shot);
    const std::string cmd = "timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(DAO_VIEWER_EXE) +
                            " --validate --exercise-window --frames 8 --size 320x240 --screenshot " + shot.string();
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0);
    int w = 0, h = 0;
    const double covered = coveredShare(shot, &w, &h);
    ASSERT_GE(covered, 0.0) << "no screenshot at " << shot;
    EXPECT_EQ(w, 320);
    EXPECT_EQ(h, 240);
    EXPECT_GT(covered, 0.05) << "the screenshot is blank";
}

TEST(Viewer, ShowsTheDepthMapBaselineWithIndirectLight) {
    DAO_REQUIRE_DEVICE();
    if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
    const fs::path shot = fs::path(testing::TempDir()) / "viewer_depth_maps.png";
    fs::remove(shot);
    const std::string cmd = "timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(DAO_VIEWER_EXE) +
                            " --validate --method depthmaps --directions 16 --indirect 1 --scene bleeding --frames 3 --size 160x120 --screenshot " +
                            shot.string();
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0);
    int w = 0, h = 0;
    const double covered = coveredShare(shot, &w, &h);
    ASSERT_GE(covered, 0.0) << "no screenshot at " << shot;
    EXPECT_GT(covered, 0.05) << "the screenshot is blank";
}

TEST(Viewer, SurvivesEverySettingThatFailsAndShowsItsMessage) {
    // Through the scripted path (--exercise-failures), one per frame: a subdivision level beyond
    // what refinement allows, walks cut short, a value the renderer refuses, a dropped file that
    // does not exist. Each becomes the panel's message; the scene keeps running and the run ends
    // normally with the scene on screen.
    DAO_REQUIRE_DEVICE();
    if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
    const fs::path shot = fs::path(testing::TempDir()) / "viewer_failures.png";
    const fs::path out = fs::path(testing::TempDir()) / "viewer_failures.txt";
    fs::remove(shot);
    const std::string cmd = "timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(DAO_VIEWER_EXE) +
                            " --validate --exercise-failures --frames 10 --size 160x120 --screenshot " + shot.string() +
                            " >" + out.string();
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    std::ifstream f(out);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    for (const char* message : {"viewer message: subdivision level 7 is outside 0..6",
                                "ended the occlusion walk", "viewer message: occlusion passes must be 1 or 2",
                                "viewer message: /no/such/model.glb: cannot read the file"})
        EXPECT_NE(text.find(message), std::string::npos) << message << " missing from:\n" << text;
    int w = 0, h = 0;
    const double covered = coveredShare(shot, &w, &h);
    ASSERT_GE(covered, 0.0) << "no screenshot: the viewer did not get to the end";
    EXPECT_GT(covered, 0.05) << "the scene is no longer drawn";
}
