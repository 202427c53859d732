// dao-viewer under Xvfb: a few frames with validation on, then the screenshot must exist and show
// the scene (not the background alone). Skips when xvfb-run is not installed.
#include <cstdlib>
#include <filesystem>

#include <sys/wait.h>

#include <gtest/gtest.h>

#include "test_support.h"
#include <stb_image.h>

namespace fs = std::filesystem;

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
    int w = 0, h = 0, n = 0;
    uint8_t* px = stbi_load(shot.c_str(), &w, &h, &n, 4);
    ASSERT_NE(px, nullptr) << "no screenshot at " << shot;
    EXPECT_EQ(w, 320);
    EXPECT_EQ(h, 240);
    size_t covered = 0;
    for (int i = 0; i < w * h; ++i) {
        const uint8_t* p = px + 4 * i;
        if (std::abs(int(p[0]) - 246) + std::abs(int(p[1]) - 247) + std::abs(int(p[2]) - 250) > 12) ++covered;
    }
    stbi_image_free(px);
    EXPECT_GT(double(covered) / double(w * h), 0.05) << "the screenshot is blank";
}
