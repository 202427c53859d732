// dao-render end to end: exit codes of the contract, no partial output on failure, PLY export of
// the posed cage (subdiv 0) against CPU skinning of the file's own unwelded vertices, and of the
// refined mesh (subdiv 1, 2) against Far::PrimvarRefiner on that posed cage.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dao/geometry.h"
#include "dao/io.h"
#include "dao/prepared_scene.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace dao;

namespace {

// Runs dao-render with `args`; returns its exit code, stderr in *err.
int runRender(const std::string& args, std::string* err = nullptr) {
    // ctest runs tests in parallel processes: one stderr file per process and call.
    static int calls = 0;
    const std::string errFile = (fs::path(testing::TempDir()) / ("dao_render_stderr_" + std::to_string(getpid()) + "_" +
                                                                 std::to_string(calls++) + ".txt")).string();
    const std::string cmd = std::string(DAO_RENDER_EXE) + " " + args + " >/dev/null 2>" + errFile;
    const int status = std::system(cmd.c_str());
    if (err) {
        std::ifstream f(errFile);
        err->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
    fs::remove(errFile);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// Per process: ctest runs tests (and developers run whole suites) side by side.
std::string temp(const std::string& name) {
    return (fs::path(testing::TempDir()) / ("dao_cli_" + std::to_string(getpid()) + "_" + name)).string();
}

std::vector<glm::vec3> plyPositions(const PlyData& ply) {
    std::vector<glm::vec3> out;
    for (const auto& row : ply.vertices) out.emplace_back(row[0], row[1], row[2]);
    return out;
}

// Posed positions of every vertex of every primitive as the file stores them (no welding): the
// morph targets at the node's weights, then every influence set.
std::vector<glm::vec3> posedFileVertices(const Scene& scene, int animation, float t) {
    const std::vector<glm::mat4> world = poseNodes(scene, animation, t);
    const std::vector<std::vector<float>> morph = poseMorphWeights(scene, animation, t);
    std::vector<glm::vec3> out;
    for (const Instance& inst : sceneInstances(scene)) {
        const std::vector<glm::mat4> palette = instancePalette(scene, inst, world);
        for (const Primitive& p : scene.meshes[inst.mesh].primitives)
            for (size_t i = 0; i < p.positions.size(); ++i) {
                glm::vec3 rest = p.positions[i];
                for (size_t k = 0; k < p.morphTargets.size(); ++k) rest += morph[size_t(inst.node)][k] * p.morphTargets[k][i];
                const bool skinned = inst.skin >= 0 && !p.joints.empty();
                glm::vec3 q = skinPoint(palette, skinned ? p.joints[i] : glm::uvec4(0),
                                        skinned ? p.weights[i] : glm::vec4(1, 0, 0, 0), rest);
                for (size_t set = 0; skinned && set < p.moreJoints.size(); ++set)
                    for (int c = 0; c < 4; ++c)
                        q += p.moreWeights[set][i][c] * glm::vec3(palette[p.moreJoints[set][i][c]] * glm::vec4(rest, 1.0f));
                out.push_back(q);
            }
    }
    return out;
}

// Largest distance from a point of `query` to its nearest point in `set` (grid hashing).
float worstNearest(const std::vector<glm::vec3>& query, const std::vector<glm::vec3>& set, float cell) {
    std::map<std::tuple<int, int, int>, std::vector<glm::vec3>> grid;
    auto key = [&](glm::vec3 p) {
        return std::make_tuple(int(std::floor(p.x / cell)), int(std::floor(p.y / cell)), int(std::floor(p.z / cell)));
    };
    for (const glm::vec3& p : set) grid[key(p)].push_back(p);
    float worst = 0.0f;
    for (const glm::vec3& q : query) {
        float best = INFINITY;
        auto [x, y, z] = key(q);
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    auto it = grid.find({x + dx, y + dy, z + dz});
                    if (it == grid.end()) continue;
                    for (const glm::vec3& p : it->second) best = std::min(best, glm::length(p - q));
                }
        worst = std::max(worst, best);
    }
    return worst;
}

}  // namespace

TEST(RenderTool, HelpAndUsageErrors) {
    DAO_REQUIRE_DEVICE();
    EXPECT_EQ(runRender("--help"), 0);
    std::string err;
    EXPECT_EQ(runRender("--no-such-flag", &err), 2);
    EXPECT_EQ(err.rfind("error:", 0), 0u) << err;
    EXPECT_EQ(runRender("--subdiv banana", &err), 2);
}

TEST(RenderTool, BadInputExitsOneWithoutOutput) {
    DAO_REQUIRE_DEVICE();
    const std::string png = temp("bad_input.png");
    const std::string ply = temp("bad_input.ply");
    fs::remove(png);
    fs::remove(ply);
    const std::string notGltf = temp("not_a_model.gltf");
    std::ofstream(notGltf) << "this is not json";
    for (const std::string& args : {std::string("/no/such/file.glb"), notGltf, std::string("--size 0x0"),
                                    std::string("--subdiv 9"), std::string("--mode banana"),
                                    std::string("--anim no-such-clip"), std::string("--threshold nan"),
                                    std::string("--blend inf"), std::string("--time 1e30"), std::string("--near-field -1"),
                                    std::string("--cluster-size 0"), std::string("--normal-threshold nan"),
                                    std::string("--frames 2 --fps 0"), std::string("--coarse-tolerance -1"),
                                    std::string("--coarse-tolerance 0.2x"), std::string("--coarse-tolerance nan"),
                                    std::string("--coarse-tolerance inf"), std::string("--coarse-tolerance ' 0.2'"),
                                    std::string("--walk lockstep"), std::string("--horizon-scale 1.5"),
                                    std::string("--horizon-scale nan"), std::string("--edge-scale -0.5"),
                                    std::string("--coverage grid"), std::string("--cluster-normals covariance"),
                                    std::string("--cell-footprint -0.1"), std::string("--cell-footprint nan"),
                                    std::string("--cell-footprint 2.5"), std::string("--cell-footprint autox"),
                                    std::string("--dark-threshold -1"), std::string("--dark-threshold nan"),
                                    std::string("--dark-threshold 32 --dark-from 0.5 --dark-to 0.2"),
                                    std::string("--dark-to 1.5")}) {
        std::string err;
        EXPECT_EQ(runRender(args + " --out " + png + " --export-ply " + ply, &err), 1) << args;
        EXPECT_EQ(err.rfind("error: ", 0), 0u) << args << ": " << err;
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << ": " << err;
        EXPECT_FALSE(fs::exists(png)) << args;
        EXPECT_FALSE(fs::exists(ply)) << args;
    }
}

TEST(RenderTool, AModelCannotPullAFileFromOutsideItsFolderIntoItsOutputs) {
    DAO_REQUIRE_DEVICE();
    // Issue 14's case: 3 vertices read as normalized UNSIGNED_BYTE positions (KHR_mesh_quantization)
    // from a file two folders up, which the PLY's coordinates would spell out.
    const fs::path base = temp("containment"), model = fs::path(base) / "a" / "b";
    fs::remove_all(base);
    fs::create_directories(model);
    std::ofstream(fs::path(base) / "secret.txt") << "secret!!!";  // 9 bytes: 3 VEC3 of UNSIGNED_BYTE
    std::ofstream(model / "steal.gltf")
        << R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_mesh_quantization"],)"
           R"("extensionsRequired":["KHR_mesh_quantization"],"buffers":[{"byteLength":9,"uri":"../../secret.txt"}],)"
           R"("bufferViews":[{"buffer":0,"byteLength":9}],"accessors":[{"bufferView":0,"componentType":5121,)"
           R"("normalized":true,"count":3,"type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
           R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})";
    const std::string png = (fs::path(base) / "out.png").string(), ply = (fs::path(base) / "out.ply").string();
    const std::string args = (model / "steal.gltf").string() + " --subdiv 0 --out " + png + " --export-ply " + ply;
    std::string err;
    EXPECT_EQ(runRender(args, &err), 1);
    EXPECT_EQ(err, "error: " + (model / "steal.gltf").string() +
                       ": buffer 0 uri \"../../secret.txt\" leaves the model's folder (--allow-external-files reads it)\n");
    EXPECT_FALSE(fs::exists(png));
    EXPECT_FALSE(fs::exists(ply));
    // Trusted local use: the flag reads it, as before containment.
    EXPECT_EQ(runRender(args + " --allow-external-files", &err), 0) << err;
    EXPECT_TRUE(fs::exists(ply));
    fs::remove_all(base);
}

TEST(RenderTool, UnknownDeviceExitsThree) {
    DAO_REQUIRE_DEVICE();
    std::string err;
    EXPECT_EQ(runRender("--device no-such-gpu --out " + temp("nodev.png"), &err), 3);
    EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
}

TEST(RenderTool, FailureMidRunLeavesNoFilesOrFolders) {
    DAO_REQUIRE_DEVICE();
    // The JSON's folder cannot be created (a file is in the way): nothing of the run may remain.
    const fs::path root = temp("midrun");
    fs::remove_all(root);
    fs::create_directories(root);
    std::ofstream(root / "blocker") << "a file, not a folder";
    std::string err;
    EXPECT_EQ(runRender("--size 32x32 --subdiv 0 --out " + (root / "new/sub/frame.png").string() + " --json " +
                            (root / "blocker/report.json").string(),
                        &err),
              1);
    EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
    EXPECT_FALSE(fs::exists(root / "new")) << "created folders are removed again";
    // A sequence whose second frame cannot be written (a folder in the way): the error starts its
    // own line after the progress line, and the first frame is removed again.
    const fs::path seq = root / "seq";
    fs::create_directories(seq / "frame_0001.png");
    EXPECT_EQ(runRender("--frames 3 --size 32x32 --subdiv 0 --out " + seq.string(), &err), 1);
    const std::string lastLine = err.substr(err.rfind('\n', err.size() - 2) + 1);
    EXPECT_EQ(lastLine.rfind("error: ", 0), 0u) << err;
    EXPECT_FALSE(fs::exists(seq / "frame_0000.png"));
    EXPECT_FALSE(fs::exists(seq / "contact_sheet.png"));
    fs::remove_all(root);
}

TEST(RenderTool, SequenceWritesFramesAndContactSheet) {
    DAO_REQUIRE_DEVICE();
    const std::string dir = temp("sequence");
    fs::remove_all(dir);
    ASSERT_EQ(runRender("--validate --frames 3 --fps 4 --size 64x48 --subdiv 0 --out " + dir), 0);
    for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png", "contact_sheet.png"})
        EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
}

TEST(RenderTool, TheLayeredHandGetsCoverageCellsAndTheReportSaysSo) {
    // The cells by default; --coverage auto: the cells where the scene has buried disks (the
    // hand's finger bases in its palm), the 16 bins elsewhere (the tube); --coverage bins overrides
    // both. --cell-footprint auto: 0.25 on one layer, 0 on the layered hand (and 0 without cells).
    DAO_REQUIRE_DEVICE();
    const std::string json = temp("coverage.json"), png = temp("coverage.png");
    for (const auto& [args, expected, footprint] : std::vector<std::tuple<std::string, std::string, float>>{
             {"--scene hand", "cells", 0.0f}, {"--scene tube", "cells", 0.25f}, {"--scene hand --coverage auto", "cells", 0.0f},
             {"--scene tube --coverage auto", "bins", 0.0f}, {"--scene hand --coverage bins", "bins", 0.0f},
             {"--scene hand --cell-footprint 0.125", "cells", 0.125f}, {"--scene hand --bins 0", "sum", 0.0f}}) {
        ASSERT_EQ(runRender(args + " --subdiv 0 --size 32x32 --out " + png + " --json " + json), 0) << args;
        std::ifstream in(json);
        const nlohmann::json r = nlohmann::json::parse(in);
        EXPECT_EQ(r["occlusion"]["coverage"], expected) << args;
        EXPECT_EQ(r["occlusion"]["cell_footprint"].get<float>(), footprint) << args;
        EXPECT_EQ(r["hierarchy"]["buried_disks"].get<uint32_t>() > 0, args.find("hand") != std::string::npos) << args;
    }
}

TEST(RenderTool, TheReportSaysWhatTheClustersLeafNormalsDo) {
    DAO_REQUIRE_DEVICE();
    const std::string json = temp("cluster_normals.json"), png = temp("cluster_normals.png");
    for (const char* mode : {"", "mean", "limit", "shadow"}) {
        const std::string args = *mode ? std::string("--cluster-normals ") + mode : std::string();
        ASSERT_EQ(runRender(args + " --subdiv 0 --size 32x32 --out " + png + " --json " + json), 0) << args;
        std::ifstream in(json);
        const nlohmann::json r = nlohmann::json::parse(in);
        EXPECT_EQ(r["occlusion"]["cluster_normals"], *mode ? mode : "shadow") << args;  // (the default)
    }
}

TEST(RenderTool, ADarkThresholdTakesTheClipsDarknessOnceAndTheReportSaysSo) {
    DAO_REQUIRE_DEVICE();
    const std::string json = temp("dark_threshold.json"), png = temp("dark_threshold.png");
    for (const char* tau : {"0", "32"}) {
        const std::string args = std::string("--validate --dark-threshold ") + tau + " --dark-from 0.1 --dark-to 0.3";
        ASSERT_EQ(runRender(args + " --subdiv 0 --size 32x32 --out " + png + " --json " + json), 0) << args;
        std::ifstream in(json);
        const nlohmann::json r = nlohmann::json::parse(in);
        EXPECT_EQ(r["occlusion"]["dark_threshold"].get<float>(), std::stof(tau));
        EXPECT_EQ(r["occlusion"]["dark_ramp"], nlohmann::json({0.1f, 0.3f}));
        // The darkness is taken only when a frame needs it, before that frame.
        EXPECT_EQ(r.contains("darkness_ms"), std::string(tau) != "0") << args;
        if (r.contains("darkness_ms")) {
            EXPECT_GT(r["darkness_ms"].get<double>(), 0.0);
        }
    }
}

TEST(RenderTool, ExportedPlyIsTheSkinnedAndRefinedFrame) {
    DAO_REQUIRE_DEVICE();
    std::vector<std::pair<std::string, Scene>> scenes;
    scenes.emplace_back("", builtinScene());
    for (const char* name : {"RiggedSimple", "RiggedFigure", "CesiumMan", "Fox", "SimpleSkin", "RecursiveSkeletons",
                             "BrainStem"}) {
        const std::string path = test::sharedModel(name);
        if (path.empty()) {
            std::printf("skipping %s: not in %s\n", name, test::modelsDir().c_str());
            continue;
        }
        scenes.emplace_back(path, loadGltf(path));
    }
    // Morph targets: the assimp corpus's AnimatedMorphCube (Debian's assimp-testmodels).
    const std::string morphCube = "/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
    if (fs::exists(morphCube)) scenes.emplace_back(morphCube, loadGltf(morphCube));
    for (const auto& [path, scene] : scenes) {
        const int animation = findAnimation(scene, "");
        const float start = animation >= 0 ? scene.animations[animation].start : 0.0f;
        const float end = animation >= 0 ? scene.animations[animation].end : 0.0f;
        const Cage cage = buildCage(scene);
        // Only the exported positions are checked: every model renders with the cheapest occlusion
        // settings, once, in mid-clip (a pose away from the bind pose), and BrainStem (34k cage
        // vertices) at levels 0 and 1 only. (Each level is a process start with validation: under
        // the sanitizers this test was the slowest of the suite.)
        const bool big = cage.vertices.size() > 20000;
        const std::string cheap = " --threshold 1 --dark-threshold 0 --near-field 0 --bins 0";
        for (float f : {big ? 0.3f : 0.5f}) {
            const float t = start + f * (end - start);
            SCOPED_TRACE((path.empty() ? "builtin" : path) + " t=" + std::to_string(t));
            const std::vector<glm::vec3> file = posedFileVertices(scene, animation, t);
            const float diag = test::diagonal(file);
            const std::vector<glm::vec3> cagePosed = posedCage(scene, cage, animation, t);
            for (int level : big ? std::vector<int>{0, 1} : std::vector<int>{0, 1, 2}) {
                const std::string ply = temp("export.ply");
                ASSERT_EQ(runRender("\"" + path + "\" --validate --size 32x32 --time " + std::to_string(t) +
                                    " --subdiv " + std::to_string(level) + cheap + " --out " + temp("export.png") +
                                    " --export-ply " + ply),
                          0);
                const std::vector<glm::vec3> exported = plyPositions(readPly(ply));
                if (level == 0) {
                    // Every vertex of the file lands on an exported cage vertex, and vice versa.
                    EXPECT_LE(worstNearest(file, exported, 0.01f * diag), 1e-4f * diag);
                    EXPECT_LE(worstNearest(exported, file, 0.01f * diag), 1e-4f * diag);
                } else {
                    const std::vector<glm::vec3> reference = refineOnCpu(cage, level, cagePosed);
                    ASSERT_EQ(reference.size(), exported.size());
                    float worst = 0.0f;
                    for (size_t i = 0; i < reference.size(); ++i)
                        worst = std::max(worst, glm::length(reference[i] - exported[i]));
                    EXPECT_LE(worst, 1e-4f * diag) << "level " << level;
                }
            }
        }
    }
}

TEST(BenchTool, ReportsEveryPassAndTheBruteForceBaseline) {
    DAO_REQUIRE_DEVICE();
    const std::string json = temp("bench.json");
    const std::string cmd = std::string(DAO_BENCH_EXE) + " --validate --subdiv 0 --frames 2 --warmup 1 --brute --json " +
                            json + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream in(json);
    const nlohmann::json r = nlohmann::json::parse(in);
    for (const char* key : {"device", "model", "disks", "nodes", "frames", "frame_ms", "evaluations_per_receiver"})
        EXPECT_TRUE(r.contains(key)) << key;
    for (const char* pass : {"skin", "refine", "disks", "refit", "occlusion1", "shade"})
        for (const char* stat : {"median", "min", "max"}) EXPECT_TRUE(r["passes_ms"][pass].contains(stat)) << pass;
    EXPECT_LT(r["evaluations_per_receiver"].get<double>(), r["disks"].get<double>());
    // --walk auto on a CPU device (lavapipe) is the receiver walk; on a GPU the subgroup walk.
    const bool cpuDevice = r["device"].get<std::string>().find("llvmpipe") != std::string::npos;
    if (cpuDevice) {
        EXPECT_EQ(r["walk"], "receiver");
    }
    ASSERT_TRUE(r.contains("brute_force"));
    EXPECT_EQ(r["brute_force"]["evaluations_per_receiver"].get<double>(), r["disks"].get<double>());
}

TEST(BenchTool, VersusRaysAndPoppingFollowTheirContract) {
    DAO_REQUIRE_DEVICE();
    const auto bench = [](const std::string& args) {
        const std::string json = temp("bench_versus.json");
        const std::string cmd = std::string(DAO_BENCH_EXE) + " --validate --subdiv 0 --frames 1 --warmup 0 " + args +
                                " --json " + json + " >/dev/null 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
        std::ifstream in(json);
        return nlohmann::json::parse(in);
    };
    const nlohmann::json r = bench("--versus-rays --rounds 2 --popping 3 --dt 0.05 --time 0.5");
    ASSERT_TRUE(r.contains("versus_rays"));
    const nlohmann::json& v = r["versus_rays"];
    const double daoMs = v["dao_ms"].get<double>(), daoMae = v["dao_mae"].get<double>();
    EXPECT_GT(daoMs, 0.0);
    EXPECT_LE(daoMs, v["dao_ms_median"].get<double>()) << "dao_ms is the fastest frame, as Embree's is its fastest call";
    EXPECT_GT(daoMae, 0.0);
    EXPECT_LT(daoMae, 0.1);
    ASSERT_EQ(v["rays"].size(), 9u);  // 4, 8, ..., 1024
    EXPECT_EQ(v["rays"][0]["rays"].get<int>(), 4);
    EXPECT_EQ(v["rays"][8]["rays"].get<int>(), 1024);
    // More rays, less error: 1024 rays are within the noise of the 1024-ray reference, 4 rays are not.
    EXPECT_LT(v["rays"][8]["mae"].get<double>(), 0.5 * v["rays"][0]["mae"].get<double>());
    if (!v["equal_error_ms"].is_null()) {
        EXPECT_NEAR(v["ratio"].get<double>(), v["equal_error_ms"].get<double>() / daoMs, 1e-6);
        // Two rounds: the first is the sweep's; the reported one has the lower ratio (the lower
        // middle of an even count), whole.
        const nlohmann::json& rounds = v["rounds"];
        ASSERT_EQ(rounds.size(), 2u);
        EXPECT_GE(rounds[0]["equal_error_ms"].get<double>(), v["rays"][0]["ms"].get<double>() * 0.999);
        const size_t lower = rounds[0]["ratio"].get<double>() <= rounds[1]["ratio"].get<double>() ? 0 : 1;
        EXPECT_EQ(v["ratio"].get<double>(), rounds[lower]["ratio"].get<double>());
        EXPECT_EQ(v["dao_ms"].get<double>(), rounds[lower]["dao_ms"].get<double>());
        EXPECT_EQ(v["equal_error_ms"].get<double>(), rounds[lower]["equal_error_ms"].get<double>());
        for (const nlohmann::json& round : rounds) {
            EXPECT_GT(round["dao_ms"].get<double>(), 0.0);
            EXPECT_NEAR(round["ratio"].get<double>(), round["equal_error_ms"].get<double>() / round["dao_ms"].get<double>(), 1e-6);
        }
    }
    ASSERT_TRUE(r.contains("popping"));
    const nlohmann::json& p = r["popping"];
    EXPECT_EQ(p["frames"].get<int>(), 3);
    EXPECT_LE(p["p99"].get<double>(), p["p999"].get<double>());
    EXPECT_LE(p["p999"].get<double>(), p["max"].get<double>());
    EXPECT_GT(p["max"].get<double>(), 0.0);  // the hierarchy's level switches move with the pose
    // The second difference over three frames: |e2 - 2 e1 + e0| <= |e2 - e1| + |e1 - e0|.
    EXPECT_LE(p["jumps_p999"].get<double>(), p["jumps_max"].get<double>());
    EXPECT_LE(p["jumps_max"].get<double>(), 2.0 * p["max"].get<double>() + 1e-6);
    // How far the hierarchy is from brute force: |bias| <= mean <= max, and every frame's change is
    // at most twice the largest difference.
    const nlohmann::json& d = p["difference"];
    EXPECT_LE(std::abs(d["bias"].get<double>()), d["mean"].get<double>() + 1e-9);
    EXPECT_LE(d["mean"].get<double>(), d["max"].get<double>());
    EXPECT_GT(d["mean"].get<double>(), 0.0);
    EXPECT_LE(p["max"].get<double>(), 2.0 * d["max"].get<double>() + 1e-6);
    // The vertices with the largest change, largest first: the first is the maximum itself.
    const nlohmann::json& worst = p["worst"];
    ASSERT_EQ(worst.size(), 10u);
    EXPECT_NEAR(worst[0]["change"].get<double>(), p["max"].get<double>(), 1e-6);
    std::set<uint32_t> vertices;
    for (size_t i = 0; i < worst.size(); ++i) {
        vertices.insert(worst[i]["vertex"].get<uint32_t>());
        EXPECT_LT(worst[i]["vertex"].get<double>(), r["disks"].get<double>());
        EXPECT_EQ(worst[i]["position"].size(), 3u);
        EXPECT_NEAR(glm::length(glm::vec3(worst[i]["normal"][0].get<float>(), worst[i]["normal"][1].get<float>(),
                                          worst[i]["normal"][2].get<float>())), 1.0f, 1e-3f);
        EXPECT_LE(std::abs(worst[i]["error"].get<double>()), 1.0);
        if (i > 0) {
            EXPECT_LE(worst[i]["change"].get<double>(), worst[i - 1]["change"].get<double>());
        }
    }
    EXPECT_EQ(vertices.size(), worst.size()) << "ten different vertices";
    // The p99.9 without the 1 % and the 5 % of vertices whose largest change is largest. Once at
    // least the ten listed are gone, no change left can exceed the tenth's largest. With them in,
    // the p99.9 of this scene's samples (about 2,800: fewer than 10,000, so the p99.9 is one of the
    // ten largest) lies above it, so the bound can fail; and some change is left (as max > 0).
    const nlohmann::json& without = p["without_worst"];
    ASSERT_EQ(without.size(), 2u);
    for (size_t i = 0; i < without.size(); ++i) {
        const double share = i == 0 ? 0.01 : 0.05;
        EXPECT_DOUBLE_EQ(without[i]["share"].get<double>(), share);
        EXPECT_EQ(without[i]["vertices"].get<size_t>(), size_t(std::ceil(share * r["disks"].get<double>())));
        EXPECT_GE(without[i]["p999"].get<double>(), 0.0);
        EXPECT_LE(without[i]["p999"].get<double>(), p["max"].get<double>());
    }
    ASSERT_GE(without[1]["vertices"].get<size_t>(), worst.size());
    EXPECT_LE(without[1]["p999"].get<double>(), worst[worst.size() - 1]["change"].get<double>() + 1e-9);
    EXPECT_GT(without[1]["p999"].get<double>(), 0.0);
    EXPECT_LT(worst[worst.size() - 1]["change"].get<double>(), p["p999"].get<double>()) << "the check above can fail";
    // A walk that opens every cluster evaluates what brute force does: no popping at all. (Without
    // the near field: on this coarse cage nearly every leaf is near every receiver, more than the
    // walk's near-field list holds.)
    const nlohmann::json exact = bench("--popping 3 --dt 0.05 --time 0.5 --threshold 1e30 --dark-threshold 0 --near-field 0");
    EXPECT_LE(exact["popping"]["max"].get<double>(), 1e-4);
    EXPECT_LE(exact["popping"]["jumps_max"].get<double>(), 2e-4);
    EXPECT_LE(exact["popping"]["worst"][0]["change"].get<double>(), 1e-4);
    EXPECT_LE(exact["popping"]["difference"]["max"].get<double>(), 1e-4);
}

TEST(BenchTool, RooflineKernelsMatchTheNativeSum) {
    DAO_REQUIRE_DEVICE();
    const std::string json = temp("bench_roofline.json");
    const std::string cmd = std::string(DAO_BENCH_EXE) + " --validate --subdiv 0 --frames 1 --warmup 0 --roofline --json " +
                            json + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(json);
    const nlohmann::json r = nlohmann::json::parse(in)["roofline"];
    for (const char* k : {"walk", "brute", "direct", "shared", "native"}) {
        ASSERT_TRUE(r.contains(k)) << k;
        EXPECT_GT(r[k]["evals_per_s"].get<double>(), 0.0) << k;
    }
    // Both GPU kernels compute the same disk sum as the C++ code, and that sum is not zero.
    EXPECT_LE(r["max_relative_difference"].get<double>(), 1e-3);
    EXPECT_GT(r["mean_shadow"].get<double>(), 0.01);
    EXPECT_EQ(r["direct"]["evaluations"].get<double>(), r["disks"].get<double>() * r["emitters"].get<double>());
}

TEST(RenderTool, ValidateReportsNothingOnTheBuiltinSceneAndEveryModel) {
    DAO_REQUIRE_DEVICE();
    // "" = the default built-in scene; then the other built-in scenes, then every shared model.
    std::vector<std::string> models = {"", "--scene sphere-plane", "--scene ball-bowl", "--scene hand"};
    for (const std::string& m : test::sharedModels()) models.push_back("\"" + m + "\"");
    if (models.size() == 4) std::printf("no shared models in %s: the built-in scenes only\n", test::modelsDir().c_str());
    for (const std::string& model : models) {
        SCOPED_TRACE(model.empty() ? "tube" : model);
        std::string err;
        // Default settings (subdiv 1, every occlusion option on); a small image.
        EXPECT_EQ(runRender(model + " --validate --size 64x64 --out " + temp("validate.png"), &err), 0) << err;
        EXPECT_EQ(err, "") << "dao-render printed on stderr";
    }
}

TEST(RenderTool, OutputIsByteIdenticalAcrossRuns) {
    DAO_REQUIRE_DEVICE();
    const auto bytes = [](const std::string& path) {
        std::ifstream f(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    };
    std::vector<std::string> cases = {"--time 0.7 --subdiv 2 --passes 2", "--scene hand --mode bent"};
    const std::string cesium = test::sharedModel("CesiumMan");
    if (!cesium.empty()) cases.push_back("\"" + cesium + "\" --time 1.1 --ground");
    for (const std::string& args : cases) {
        SCOPED_TRACE(args);
        std::string png[2], ply[2];
        for (int run = 0; run < 2; ++run) {
            const std::string base = temp("determinism_" + std::to_string(run));
            ASSERT_EQ(runRender(args + " --size 96x72 --out " + base + ".png --export-ply " + base + ".ply"), 0);
            png[run] = bytes(base + ".png");
            ply[run] = bytes(base + ".ply");
        }
        ASSERT_GT(png[0].size(), 100u);
        ASSERT_GT(ply[0].size(), 1000u);
        EXPECT_TRUE(png[0] == png[1]) << "the PNGs of two runs differ";
        EXPECT_TRUE(ply[0] == ply[1]) << "the PLYs of two runs differ";
    }
}

TEST(EveryTool, AReportThatCannotBeWrittenIsAnErrorAndLeavesNothing) {
    DAO_REQUIRE_DEVICE();
    // The reports go through the one atomic writer: a folder that is a file makes every write fail.
    const std::string blocker = temp("not_a_folder");
    std::ofstream(blocker) << "a file";
    const std::string out = blocker + "/report";
    const std::string cheapAccuracy = " --models none --subdiv 0 --rays 8 --kernels formfactor --facings auto --taus 8 "
                                      "--near-fields 16 --directional 1";
    for (const std::string& cmd :
         {std::string(DAO_RENDER_EXE) + " --subdiv 0 --size 32x32 --out " + temp("w.png") + " --json " + out + ".json",
          std::string(DAO_BENCH_EXE) + " --subdiv 0 --frames 1 --warmup 0 --json " + out + ".json",
          std::string(DAO_BENCH_EXE) + " --subdiv 0 --frames 1 --warmup 0 --plot " + out + ".svg",
          std::string(DAO_ACCURACY_EXE) + cheapAccuracy + " --json " + out + ".json",
          std::string(DAO_ACCURACY_EXE) + cheapAccuracy + " --markdown " + out + ".md"}) {
        const std::string errFile = temp("report_stderr.txt");
        const int status = std::system((cmd + " >/dev/null 2>" + errFile).c_str());
        std::ifstream f(errFile);
        const std::string err((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : 128, 1) << cmd;
        // The last line (progress lines of the work done come before it).
        const size_t start = err.rfind('\n', err.size() >= 2 ? err.size() - 2 : 0);
        const std::string last = start == std::string::npos ? err : err.substr(start + 1);
        EXPECT_EQ(last.rfind("error: " + out, 0), 0u) << cmd << ": " << err;
        EXPECT_NE(last.find(": cannot write the "), std::string::npos) << cmd << ": " << err;
    }
    EXPECT_FALSE(fs::exists(temp("w.png"))) << "a failed run leaves no PNG";
}

TEST(EveryTool, HelpUsageErrorsAndBrokenModelsFollowTheContract) {
    DAO_REQUIRE_DEVICE();
    std::vector<std::string> tools = {DAO_RENDER_EXE, DAO_BENCH_EXE, DAO_ACCURACY_EXE};
#ifdef DAO_VIEWER_EXE
    tools.push_back(DAO_VIEWER_EXE);  // --help and usage errors need no display
#endif
    const std::string broken = temp("broken.glb");
    std::ofstream(broken, std::ios::binary) << "glTF\x02";
    const auto run = [](const std::string& cmd, std::string& err) {
        const std::string errFile = temp("every_tool_stderr.txt");
        const int status = std::system((cmd + " >/dev/null 2>" + errFile).c_str());
        std::ifstream f(errFile);
        err.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    };
    for (const std::string& tool : tools) {
        SCOPED_TRACE(tool);
        std::string err;
        EXPECT_EQ(run(tool + " --help", err), 0);
        for (const std::string& args : {std::string("--no-such-flag"), std::string("one two three four")}) {
            EXPECT_EQ(run(tool + " " + args, err), 2) << args;
            EXPECT_EQ(err.rfind("error: ", 0), 0u) << args << ": " << err;
            EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << ": " << err;
        }
    }
    // The tools that build a hierarchy share its options, and refuse bad values before any work.
    for (const std::string& tool : {std::string(DAO_RENDER_EXE), std::string(DAO_BENCH_EXE), std::string(DAO_ACCURACY_EXE)}) {
        for (const auto& [args, message] : {std::pair<std::string, std::string>{"--cluster-size 1", "error: --cluster-size must be in [2, 256]\n"},
                                            {"--normal-threshold 2", "error: --normal-threshold must be in [-1, 1]\n"}}) {
            std::string err;
            EXPECT_EQ(run(tool + " " + args, err), 1) << tool << " " << args;
            EXPECT_EQ(err, message) << tool << " " << args;
        }
    }
    // The tools that take a model refuse a broken one with one line and exit 1.
    for (const std::string& tool : {std::string(DAO_RENDER_EXE), std::string(DAO_BENCH_EXE)}) {
        std::string err;
        EXPECT_EQ(run(tool + " " + broken, err), 1) << tool;
        EXPECT_EQ(err.rfind("error: " + broken + ": truncated GLB", 0), 0u) << tool << ": " << err;
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << tool << ": " << err;
    }
}
