// dao-render on broken input: every glTF of Debian's assimp-testmodels corpus (valid ones, schema
// failures, out-of-range indices, missing buffers, infinities, recursive nodes, ...) either
// renders (exit 0, a PNG) or is refused with exit 1, one line on stderr starting with "error: ",
// and no output file left behind. Never a crash, a hang or another exit code.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "test_support.h"

namespace fs = std::filesystem;

namespace {

std::string corpusDir() {
    if (const char* env = std::getenv("DAO_ASSIMP_GLTF_DIR")) return env;
    return "/usr/share/assimp/models/glTF2";
}

}  // namespace

TEST(BadInput, AssimpCorpusRendersOrIsRefusedCleanly) {
    DAO_REQUIRE_DEVICE();
    std::error_code ec;
    if (!fs::is_directory(corpusDir(), ec)) GTEST_SKIP() << "no assimp glTF corpus at " << corpusDir();
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(corpusDir(), ec)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".gltf" || ext == ".glb") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    ASSERT_FALSE(files.empty());
    const fs::path dir = fs::path(testing::TempDir()) / ("dao_bad_input_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const fs::path png = dir / "out.png", ply = dir / "out.ply", err = dir / "stderr.txt";
    size_t rendered = 0, refused = 0;
    for (const fs::path& f : files) {
        SCOPED_TRACE(f.string());
        fs::remove(png);
        fs::remove(ply);
        // timeout guards against hangs; --subdiv 1 exercises OpenSubdiv on whatever loads; the
        // cheapest occlusion settings keep the large valid models (230k disks) quick on lavapipe.
        const std::string cmd = "timeout 300 " + std::string(DAO_RENDER_EXE) + " \"" + f.string() +
                                "\" --validate --size 48x48 --subdiv 1 --threshold 1 --near-field 0 --bins 0 --out " +
                                png.string() + " --export-ply " + ply.string() + " >/dev/null 2>" + err.string();
        const int status = std::system(cmd.c_str());
        ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal";
        const int code = WEXITSTATUS(status);
        ASSERT_NE(code, 124) << "timed out (a hang?)";
        ASSERT_LT(code, 128) << "killed by signal " << code - 128;
        std::ifstream in(err);
        const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (code == 0) {
            ++rendered;
            EXPECT_TRUE(fs::exists(png));
            EXPECT_TRUE(fs::exists(ply));
        } else {
            ++refused;
            EXPECT_EQ(code, 1) << text;
            EXPECT_EQ(text.rfind("error: ", 0), 0u) << text;
            EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
            EXPECT_FALSE(fs::exists(png));
            EXPECT_FALSE(fs::exists(ply));
        }
    }
    std::printf("assimp corpus: %zu files, %zu rendered, %zu refused\n", files.size(), rendered, refused);
    fs::remove_all(dir);
}
