// dao-render on broken input: every glTF of Debian's assimp-testmodels corpus (valid ones, schema
// failures, out-of-range indices, missing buffers, infinities, recursive nodes, ...) either
// renders (exit 0, a PNG) or is refused with exit 1, one line on stderr starting with "error: ",
// and no output file left behind. Never a crash, a hang or another exit code.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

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

// The outcome of every file of Debian 12's assimp-testmodels glTF2 corpus, pinned: these are
// refused with this message (after "error: <file>: "), every other file renders. A change of
// outcome, either way, fails the test.
const std::map<std::string, std::string> kRefused = {
        {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb",
         "accessor 2 (POSITION of mesh 0 primitive 0) holds a non-finite value in element 0"},
        {"IncorrectVertexArrays/Cube.gltf",
         "mesh 1 primitive 0 has 35 triangle indices, not a multiple of 3"},
        {"IndexOutOfRange/AllIndicesOutOfRange.gltf",
         "mesh 0 primitive 0: index 65535 (at 0) is not below the vertex count 24"},
        {"IndexOutOfRange/IndexOutOfRange.gltf",
         "mesh 0 primitive 0: index 255 (at 0) is not below the vertex count 24"},
        {"MissingBin/BoxTextured.gltf",
         "File not found : BoxTextured0.bin"},
        {"RecursiveNodes/RecursiveNodes.gltf",
         "node 0 is part of a cycle"},
        {"SchemaFailures/sceneWrongType.gltf",
         "File not found : BoxTextured0.bin"},
        {"TestNoRootNode/NoScene.gltf",
         "the default scene refers to scene 0, but there are 0"},
        {"TestNoRootNode/SceneWithoutNodes.gltf",
         "the scene contains no triangles: none of its nodes has a mesh"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws points (mode 0), which dao skips"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_01.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws lines (mode 1), which dao skips"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws lines (mode 2), which dao skips"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_03.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws lines (mode 3), which dao skips"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_07.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws points (mode 0), which dao skips"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_08.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws lines (mode 1), which dao skips"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws lines (mode 2), which dao skips"},
        {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_10.gltf",
         "the scene contains no triangles: mesh 0 primitive 0 draws lines (mode 3), which dao skips"},
        {"wrongTypes/badArray.gltf",
         "the scene contains no triangles: mesh 0 has no primitives"}};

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
    std::set<std::string> seen;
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
        const std::string relative = fs::relative(f, corpusDir()).string();
        const auto expected = kRefused.find(relative);
        seen.insert(relative);
        if (code == 0) {
            ++rendered;
            EXPECT_TRUE(fs::exists(png));
            EXPECT_TRUE(fs::exists(ply));
            EXPECT_EQ(expected, kRefused.end()) << relative << " rendered; it was refused with: " << expected->second;
        } else {
            ++refused;
            EXPECT_EQ(code, 1) << text;
            EXPECT_EQ(text.rfind("error: ", 0), 0u) << text;
            if (expected == kRefused.end())
                ADD_FAILURE() << relative << " was refused; it rendered before: " << text;
            else
                EXPECT_EQ(text, "error: " + f.string() + ": " + expected->second + "\n") << relative;
            EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
            EXPECT_FALSE(fs::exists(png));
            EXPECT_FALSE(fs::exists(ply));
        }
    }
    std::printf("assimp corpus: %zu files, %zu rendered, %zu refused\n", files.size(), rendered, refused);
    for (const auto& [file, message] : kRefused) EXPECT_TRUE(seen.count(file)) << file << " is not in the corpus";
    fs::remove_all(dir);
}
