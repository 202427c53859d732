// Tests of the built-in scene and of glTF import: the sample models (when present), hand-made
// files that exercise each check and repair, truncated and foreign files, and Debian's
// assimp-testmodels glTF corpus, which must load or fail with InputError, never crash.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <tuple>

#include "dao/error.h"
#include "dao/scene.h"
#include "gltf_builder.h"

#ifndef DAO_SOURCE_DIR
#define DAO_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// Helpers

// Every structural promise of scene.h, for any scene.
void expectWellFormed(const dao::Scene& s, const std::string& label) {
    for (size_t m = 0; m < s.meshes.size(); ++m) {
        for (size_t pi = 0; pi < s.meshes[m].primitives.size(); ++pi) {
            const dao::Primitive& p = s.meshes[m].primitives[pi];
            SCOPED_TRACE(label + " mesh " + std::to_string(m) + " primitive " + std::to_string(pi));
            ASSERT_EQ(p.normals.size(), p.positions.size());
            ASSERT_TRUE(p.joints.empty() || p.joints.size() == p.positions.size());
            ASSERT_EQ(p.weights.size(), p.joints.size());
            size_t total = 0;
            for (uint32_t c : p.faceVertexCounts) {
                ASSERT_GE(c, 3u);
                total += c;
            }
            ASSERT_EQ(total, p.faceVertexIndices.size());
            for (uint32_t i : p.faceVertexIndices) ASSERT_LT(i, p.positions.size());
            for (const glm::vec3& n : p.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f);
            for (const glm::vec4& w : p.weights) {
                ASSERT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-5f);
                ASSERT_TRUE(w.x >= 0 && w.y >= 0 && w.z >= 0 && w.w >= 0);
            }
        }
    }
    for (const dao::Instance& inst : dao::sceneInstances(s)) {
        if (inst.skin < 0) continue;
        const size_t joints = s.skins[size_t(inst.skin)].joints.size();
        for (const dao::Primitive& p : s.meshes[size_t(inst.mesh)].primitives) {
            ASSERT_FALSE(p.joints.empty()) << label << ": skinned primitive without joints";
            for (const glm::uvec4& j : p.joints)
                for (int c = 0; c < 4; ++c) ASSERT_LT(j[c], joints) << label;
        }
    }
}

size_t triangleCount(const dao::Mesh& mesh) {
    size_t n = 0;
    for (const dao::Primitive& p : mesh.primitives) n += p.faceVertexCounts.size();
    return n;
}

std::string tempPath(const std::string& name) { return testing::TempDir() + "dao_scene_" + name; }

void writeFile(const std::string& path, const void* data, size_t size) {
    std::ofstream f(path, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(size));
}

void writeFile(const std::string& path, const std::string& text) {
    writeFile(path, text.data(), text.size());
}

std::vector<char> readFile(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// Loads; returns the InputError's message, or "" when it loaded. Any other exception fails.
std::string loadError(const std::string& path) {
    try {
        dao::loadGltf(path);
    } catch (const dao::InputError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << path << ": not an InputError: " << e.what();
        return e.what();
    }
    return "";
}

// A dao::test::GltfDoc that loads itself from a temporary .gltf. The defaults of quadDoc() describe
// a unit quad made of two triangles: 4 positions in buffer view 0 / accessor 0, 6 unsigned-short
// indices in buffer view 1 / accessor 1, one node, one scene.
struct Doc : dao::test::GltfDoc {
    dao::Scene load(const std::string& name) const {
        const std::string path = tempPath(name + ".gltf");
        writeFile(path, json());
        return dao::loadGltf(path);
    }
    std::string error(const std::string& name) const {
        const std::string path = tempPath(name + ".gltf");
        writeFile(path, json());
        return loadError(path);
    }
};

Doc quadDoc() {
    Doc d;
    d.append<float>({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    d.append<uint16_t>({0, 1, 2, 0, 2, 3});
    d.bufferViews =
        R"([{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}])";
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},)"
                  R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}])";
    d.meshes = R"([{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}])";
    d.nodes = R"([{"mesh":0}])";
    return d;
}

void expectErrorMentions(const std::string& error, const std::string& part) {
    EXPECT_FALSE(error.empty()) << "loaded, expected an error about " << part;
    EXPECT_NE(error.find(part), std::string::npos) << error;
}

fs::path modelsDir() {
    if (const char* env = std::getenv("DAO_MODELS_DIR")) return env;
    return fs::path(DAO_SOURCE_DIR) / ".." / "shared" / "models";
}

fs::path modelPath(const std::string& name) { return modelsDir() / fs::path(name).stem() / name; }

#define REQUIRE_MODEL(var, name)          \
    const fs::path var = modelPath(name); \
    if (!fs::exists(var)) GTEST_SKIP() << "no sample model at " << var.string()

std::vector<fs::path> gltfFilesUnder(const fs::path& dir) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (!it->is_regular_file()) continue;
        std::string ext = it->path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(),
                       [](unsigned char c) { return char(std::tolower(c)); });
        if (ext == ".gltf" || ext == ".glb") files.push_back(it->path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

// ---------------------------------------------------------------------------------------------
// Built-in scene

TEST(BuiltinScene, IsWellFormed) {
    const dao::Scene s = dao::builtinScene();
    expectWellFormed(s, "builtin");
    ASSERT_EQ(s.meshes.size(), 2u);
    ASSERT_EQ(s.skins.size(), 1u);
    ASSERT_EQ(s.animations.size(), 1u);
    EXPECT_EQ(s.animations[0].name, "bend");
    EXPECT_EQ(s.animations[0].start, 0.0f);
    EXPECT_GE(s.animations[0].end, 3.0f);
    const auto instances = dao::sceneInstances(s);
    ASSERT_EQ(instances.size(), 2u);
    EXPECT_EQ(
        std::count_if(instances.begin(), instances.end(), [](const dao::Instance& i) { return i.skin >= 0; }),
        1);

    const dao::Primitive& tube = s.meshes[0].primitives.at(0);
    ASSERT_EQ(tube.joints.size(), tube.positions.size());
    // No two tube vertices share a position bit for bit (the subdivision cage must be welded).
    std::set<std::tuple<uint32_t, uint32_t, uint32_t>> seen;
    for (const glm::vec3& p : tube.positions) {
        uint32_t b[3];
        std::memcpy(b, &p, sizeof b);
        EXPECT_TRUE(seen.insert({b[0], b[1], b[2]}).second) << p.x << " " << p.y << " " << p.z;
    }
    size_t quads = 0, triangles = 0;
    for (uint32_t c : tube.faceVertexCounts) {
        EXPECT_TRUE(c == 3 || c == 4);
        (c == 4 ? quads : triangles)++;
    }
    EXPECT_GT(quads, 0u);
    EXPECT_GT(triangles, 0u);
    for (const glm::uvec4& j : tube.joints)
        for (int c = 0; c < 4; ++c) EXPECT_LT(j[c], s.skins[0].joints.size());
    for (const glm::vec3& p : s.meshes[1].primitives.at(0).positions) EXPECT_EQ(p.y, 0.0f);
    for (const glm::vec3& p : tube.positions) EXPECT_GT(p.y, 0.0f);
}

TEST(BuiltinScene, FacesWindOutward) {
    // Each face's (Newell) normal agrees with the vertex normals: counter-clockwise from outside.
    const dao::Scene s = dao::builtinScene();
    for (const dao::Mesh& mesh : s.meshes) {
        for (const dao::Primitive& p : mesh.primitives) {
            size_t offset = 0;
            for (uint32_t count : p.faceVertexCounts) {
                glm::vec3 newell(0.0f), normal(0.0f);
                for (uint32_t k = 0; k < count; ++k) {
                    const uint32_t a = p.faceVertexIndices[offset + k],
                                   b = p.faceVertexIndices[offset + (k + 1) % count];
                    newell += glm::cross(p.positions[a], p.positions[b]);
                    normal += p.normals[a];
                }
                EXPECT_GT(glm::dot(glm::normalize(newell), glm::normalize(normal)), 0.9f) << mesh.name;
                offset += count;
            }
        }
    }
}

TEST(BuiltinScene, RestPoseSkinsToBindPositions) {
    const dao::Scene s = dao::builtinScene();
    const auto world = dao::poseNodes(s, -1, 0.0f);
    for (const dao::Instance& inst : dao::sceneInstances(s)) {
        const auto palette = dao::instancePalette(s, inst, world);
        for (const dao::Primitive& p : s.meshes[size_t(inst.mesh)].primitives) {
            for (size_t v = 0; v < p.positions.size(); ++v) {
                const glm::uvec4 j = p.joints.empty() ? glm::uvec4(0) : p.joints[v];
                const glm::vec4 w = p.weights.empty() ? glm::vec4(1, 0, 0, 0) : p.weights[v];
                const glm::vec3 q = dao::skinPoint(palette, j, w, p.positions[v]);
                ASSERT_LT(glm::length(q - p.positions[v]), 1e-5f) << "mesh " << inst.mesh << " vertex " << v;
            }
        }
    }
}

TEST(BuiltinScene, BendLoopsAndStaysAboveTheGround) {
    const dao::Scene s = dao::builtinScene();
    const dao::Animation& a = s.animations[0];
    const auto first = dao::poseNodes(s, 0, a.start), last = dao::poseNodes(s, 0, a.end);
    for (size_t i = 0; i < first.size(); ++i)
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) EXPECT_NEAR(first[i][c][r], last[i][c][r], 1e-5f);

    const dao::Instance tube = dao::sceneInstances(s).at(1);
    ASSERT_EQ(tube.skin, 0);
    const dao::Primitive& p = s.meshes[size_t(tube.mesh)].primitives[0];
    float maxMove = 0.0f;
    for (float t = a.start; t <= a.end; t += 0.1f) {
        const auto palette = dao::instancePalette(s, tube, dao::poseNodes(s, 0, t));
        for (size_t v = 0; v < p.positions.size(); ++v) {
            const glm::vec3 q = dao::skinPoint(palette, p.joints[v], p.weights[v], p.positions[v]);
            ASSERT_GT(q.y, 0.0f) << "t = " << t << " vertex " << v;
            maxMove = std::max(maxMove, glm::length(q - p.positions[v]));
        }
    }
    EXPECT_GT(maxMove, 1.0f) << "the tube hardly moves";
}

TEST(BuiltinScene, IsDeterministic) {
    const dao::Scene a = dao::builtinScene(), b = dao::builtinScene();
    ASSERT_EQ(a.meshes[0].primitives[0].positions.size(), b.meshes[0].primitives[0].positions.size());
    EXPECT_EQ(
        0, std::memcmp(a.meshes[0].primitives[0].positions.data(), b.meshes[0].primitives[0].positions.data(),
                       a.meshes[0].primitives[0].positions.size() * sizeof(glm::vec3)));
}

// ---------------------------------------------------------------------------------------------
// Sample models (../shared/models or $DAO_MODELS_DIR)

TEST(SampleModels, AllLoadWellFormed) {
    const fs::path dir = modelsDir();
    if (!fs::is_directory(dir)) GTEST_SKIP() << "no models folder at " << dir.string();
    const auto files = gltfFilesUnder(dir);
    ASSERT_FALSE(files.empty()) << "no .gltf/.glb under " << dir.string();
    for (const fs::path& f : files) {
        SCOPED_TRACE(f.string());
        dao::Scene s;
        ASSERT_NO_THROW(s = dao::loadGltf(f.string()));
        expectWellFormed(s, f.filename().string());
        EXPECT_FALSE(dao::sceneInstances(s).empty());
        for (int a = -1; a < int(s.animations.size()); ++a) {
            const float t =
                a < 0 ? 0.0f : 0.5f * (s.animations[size_t(a)].start + s.animations[size_t(a)].end);
            for (const glm::mat4& m : dao::poseNodes(s, a, t))
                for (int c = 0; c < 4; ++c)
                    for (int r = 0; r < 4; ++r) ASSERT_TRUE(std::isfinite(m[c][r]));
        }
    }
}

TEST(SampleModels, Fox) {
    REQUIRE_MODEL(path, "Fox.glb");
    const dao::Scene s = dao::loadGltf(path.string());
    ASSERT_EQ(s.animations.size(), 3u);
    EXPECT_EQ(s.animations[0].name, "Survey");
    EXPECT_EQ(s.animations[1].name, "Walk");
    EXPECT_EQ(s.animations[2].name, "Run");
    EXPECT_EQ(dao::findAnimation(s, "Run"), 2);
    for (const dao::Animation& a : s.animations) EXPECT_GT(a.end, a.start);
    // No indices: one vertex per triangle corner (normals are computed; AllLoadWellFormed checks them).
    const dao::Primitive& p = s.meshes.at(0).primitives.at(0);
    EXPECT_EQ(p.positions.size(), 3 * p.faceVertexCounts.size());
}

TEST(SampleModels, RecursiveSkeletons) {
    REQUIRE_MODEL(path, "RecursiveSkeletons.glb");
    const dao::Scene s = dao::loadGltf(path.string());
    const auto instances = dao::sceneInstances(s);
    EXPECT_EQ(
        std::count_if(instances.begin(), instances.end(), [](const dao::Instance& i) { return i.skin >= 0; }),
        84);
}

TEST(SampleModels, BrainStem) {
    REQUIRE_MODEL(path, "BrainStem.glb");
    const dao::Scene s = dao::loadGltf(path.string());
    size_t primitives = 0;
    for (const dao::Mesh& m : s.meshes) primitives += m.primitives.size();
    EXPECT_EQ(primitives, 59u);
    EXPECT_EQ(s.skins.size(), 1u);
}

TEST(SampleModels, SimpleSkin) {
    REQUIRE_MODEL(path, "SimpleSkin.gltf");
    const dao::Scene s = dao::loadGltf(path.string());
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].primitives.size(), 1u);
    EXPECT_EQ(s.meshes[0].primitives[0].positions.size(), 10u);
    EXPECT_EQ(triangleCount(s.meshes[0]), 8u);
    ASSERT_EQ(s.skins.size(), 1u);
    EXPECT_EQ(s.skins[0].joints.size(), 2u);
    ASSERT_EQ(s.animations.size(), 1u);
}

TEST(SampleModels, RestPoseIsTheBindPose) {
    // In these models the nodes' rest transforms are the bind pose, so skinning at rest puts each
    // vertex where the mesh node's own transform would (IBM_j * rest world_j cancel out).
    size_t checked = 0;
    for (const char* name : {"CesiumMan.glb", "RiggedFigure.glb", "BrainStem.glb", "Fox.glb"}) {
        const fs::path path = modelPath(name);
        if (!fs::exists(path)) continue;
        const dao::Scene s = dao::loadGltf(path.string());
        const auto world = dao::poseNodes(s, -1, 0.0f);
        for (const dao::Instance& inst : dao::sceneInstances(s)) {
            if (inst.skin < 0) continue;
            const auto palette = dao::instancePalette(s, inst, world);
            for (const dao::Primitive& p : s.meshes[size_t(inst.mesh)].primitives) {
                for (size_t v = 0; v < p.positions.size(); ++v) {
                    const glm::vec3 skinned =
                        dao::skinPoint(palette, p.joints[v], p.weights[v], p.positions[v]);
                    const glm::vec3 placed(world[size_t(inst.node)] * glm::vec4(p.positions[v], 1.0f));
                    ASSERT_LT(glm::distance(skinned, placed), 1e-4f) << name << " vertex " << v;
                }
            }
            ++checked;
        }
    }
    if (checked == 0) GTEST_SKIP() << "no sample models under " << modelsDir().string();
}

// ---------------------------------------------------------------------------------------------
// Hand-made files: each check and repair

TEST(GltfImport, LoadsAQuad) {
    const dao::Scene s = quadDoc().load("quad");
    ASSERT_EQ(s.meshes.size(), 1u);
    const dao::Primitive& p = s.meshes[0].primitives.at(0);
    EXPECT_EQ(p.faceVertexIndices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    for (const glm::vec3& n : p.normals) EXPECT_NEAR(glm::distance(n, glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
    EXPECT_TRUE(p.joints.empty());
    EXPECT_EQ(p.baseColor, glm::vec4(1.0f));
    EXPECT_EQ(s.roots, std::vector<int>{0});
}

TEST(GltfImport, StripsFansAndDegenerates) {
    Doc strip = quadDoc();
    // Strip 0 1 3 2: triangles (0,1,3) and, with the odd triangle's swap, (1,2,3): both face +Z.
    strip.bin.resize(48);
    strip.append<uint16_t>({0, 1, 3, 2});
    strip.bufferViews = R"([{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":8}])";
    strip.accessors = R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},)"
                      R"({"bufferView":1,"componentType":5123,"count":4,"type":"SCALAR"}])";
    strip.meshes = R"([{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":5}]}])";
    const dao::Primitive s = strip.load("strip").meshes[0].primitives.at(0);
    EXPECT_EQ(s.faceVertexIndices, (std::vector<uint32_t>{0, 1, 3, 1, 2, 3}));

    Doc fan = strip;
    fan.meshes = R"([{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":6}]}])";
    const dao::Primitive f = fan.load("fan").meshes[0].primitives.at(0);
    EXPECT_EQ(f.faceVertexIndices, (std::vector<uint32_t>{1, 3, 0, 3, 2, 0}));

    Doc degenerate = quadDoc();
    degenerate.bin.resize(48);
    degenerate.append<uint16_t>({0, 1, 2, 0, 0, 3});
    EXPECT_EQ(degenerate.load("degenerate").meshes[0].primitives.at(0).faceVertexCounts.size(), 1u);
}

TEST(GltfImport, NonIndexedWithoutNormals) {
    Doc d = quadDoc();
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}])";
    d.meshes = R"([{"primitives":[{"attributes":{"POSITION":0}}]}])";
    const dao::Primitive p = d.load("nonindexed").meshes[0].primitives.at(0);
    EXPECT_EQ(p.faceVertexIndices, (std::vector<uint32_t>{0, 1, 2}));
    for (const glm::vec3& n : p.normals) EXPECT_NEAR(glm::distance(n, glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
}

TEST(GltfImport, SkinWeightsAreRepaired) {
    Doc d = quadDoc();
    const size_t joints = d.append<uint8_t>({0, 1, 0, 0, 1, 0, 0, 0, 0, 1, 9, 9, 0, 1, 0, 0});
    // Vertex 0 sums to 2 (renormalised), vertex 2 has junk joints under zero weights, vertex 3
    // has no weight at all (rigid on joint 0).
    const size_t weights = d.append<float>({1, 1, 0, 0, 1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 0, 0, 0, 0});
    const size_t ibm = d.append<float>(
        {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1});
    d.bufferViews = R"([{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12},)"
                    R"({"buffer":0,"byteOffset":)" +
                    std::to_string(joints) +
                    R"(,"byteLength":16},)"
                    R"({"buffer":0,"byteOffset":)" +
                    std::to_string(weights) +
                    R"(,"byteLength":64},)"
                    R"({"buffer":0,"byteOffset":)" +
                    std::to_string(ibm) + R"(,"byteLength":128}])";
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},)"
                  R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"},)"
                  R"({"bufferView":2,"componentType":5121,"count":4,"type":"VEC4"},)"
                  R"({"bufferView":3,"componentType":5126,"count":4,"type":"VEC4"},)"
                  R"({"bufferView":4,"componentType":5126,"count":2,"type":"MAT4"}])";
    d.meshes = R"([{"primitives":[{"attributes":{"POSITION":0,"JOINTS_0":2,"WEIGHTS_0":3},"indices":1}]}])";
    d.nodes = R"([{"children":[1,2]},{"mesh":0,"skin":0},{"translation":[1,0,0]}])";
    d.extra = R"(,"skins":[{"joints":[0,2],"inverseBindMatrices":4}])";
    const dao::Scene s = d.load("weights");
    const dao::Primitive& p = s.meshes[0].primitives.at(0);
    EXPECT_EQ(p.weights[0], glm::vec4(0.5f, 0.5f, 0, 0));
    EXPECT_EQ(p.joints[1], glm::uvec4(1, 0, 0, 0));
    EXPECT_EQ(p.joints[2], glm::uvec4(0, 1, 0, 0));
    EXPECT_EQ(p.joints[3], glm::uvec4(0, 0, 0, 0));
    EXPECT_EQ(p.weights[3], glm::vec4(1, 0, 0, 0));
    EXPECT_EQ(s.skins[0].inverseBindMatrices[1][3], glm::vec4(-1, 0, 0, 1));
    // Bind pose: joint 1's rest world (translate +1) times its inverse bind matrix is identity.
    const auto world = dao::poseNodes(s, -1, 0.0f);
    const auto palette = dao::instancePalette(s, dao::sceneInstances(s).at(0), world);
    for (size_t v = 0; v < 4; ++v)
        EXPECT_LT(
            glm::distance(dao::skinPoint(palette, p.joints[v], p.weights[v], p.positions[v]), p.positions[v]),
            1e-6f);

    // A joint index the skin does not have, under a nonzero weight, is an error.
    Doc bad = d;
    bad.extra = R"(,"skins":[{"joints":[0],"inverseBindMatrices":4}])";
    expectErrorMentions(bad.error("badjoint"), "joint 1");
}

TEST(GltfImport, SparseAccessorsAreApplied) {
    Doc d = quadDoc();
    const size_t idx = d.append<uint8_t>({2});
    const size_t val = d.append<float>({5, 5, 0});
    d.bufferViews = R"([{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12},)"
                    R"({"buffer":0,"byteOffset":)" +
                    std::to_string(idx) +
                    R"(,"byteLength":1},)"
                    R"({"buffer":0,"byteOffset":)" +
                    std::to_string(val) + R"(,"byteLength":12}])";
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","sparse":{"count":1,)"
                  R"("indices":{"bufferView":2,"componentType":5121},"values":{"bufferView":3}}},)"
                  R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}])";
    const dao::Primitive p = d.load("sparse").meshes[0].primitives.at(0);
    EXPECT_EQ(p.positions[2], glm::vec3(5, 5, 0));
    EXPECT_EQ(p.positions[1], glm::vec3(1, 0, 0));
}

TEST(GltfImport, RejectsBrokenData) {
    Doc outOfRange = quadDoc();
    outOfRange.bin.resize(48);
    outOfRange.append<uint16_t>({0, 1, 2, 0, 2, 4});
    expectErrorMentions(outOfRange.error("index"), "index 4");

    Doc pastEnd = quadDoc();
    pastEnd.accessors = R"([{"bufferView":0,"componentType":5126,"count":5,"type":"VEC3"},)"
                        R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}])";
    expectErrorMentions(pastEnd.error("pastend"), "reads past the end of buffer view 0");

    Doc hugeOffset = quadDoc();
    hugeOffset.accessors =
        R"([{"bufferView":0,"byteOffset":18446744073709551600,"componentType":5126,"count":4,"type":"VEC3"},)"
        R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}])";
    EXPECT_FALSE(hugeOffset.error("hugeoffset").empty());

    Doc viewPastBuffer = quadDoc();
    viewPastBuffer.bufferViews =
        R"([{"buffer":0,"byteOffset":40,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}])";
    expectErrorMentions(viewPastBuffer.error("viewpast"), "lies outside buffer 0");

    Doc wrongType = quadDoc();
    wrongType.accessors = R"([{"bufferView":0,"componentType":5126,"count":6,"type":"VEC2"},)"
                          R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}])";
    expectErrorMentions(wrongType.error("wrongtype"), "has type VEC2, expected VEC3");

    Doc nan = quadDoc();
    nan.bin.clear();
    nan.append<float>({0, 0, 0, 1, 0, 0, 1, NAN, 0, 0, 1, 0});
    nan.append<uint16_t>({0, 1, 2, 0, 2, 3});
    expectErrorMentions(nan.error("nan"), "non-finite");

    Doc badAccessor = quadDoc();
    badAccessor.meshes = R"([{"primitives":[{"attributes":{"POSITION":7},"indices":1}]}])";
    expectErrorMentions(badAccessor.error("badaccessor"), "accessor 7");

    Doc noPosition = quadDoc();
    noPosition.meshes = R"([{"primitives":[{"attributes":{"NORMAL":0},"indices":1}]}])";
    expectErrorMentions(noPosition.error("noposition"), "no POSITION");

    Doc points = quadDoc();
    points.meshes = R"([{"primitives":[{"attributes":{"POSITION":0},"mode":0}]}])";
    expectErrorMentions(points.error("points"), "no triangles");

    Doc countMismatch = quadDoc();
    countMismatch.accessors = R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},)"
                              R"({"bufferView":1,"componentType":5123,"count":5,"type":"SCALAR"}])";
    expectErrorMentions(countMismatch.error("notmultiple"), "not a multiple of 3");
}

TEST(GltfImport, RejectsBrokenNodeGraphs) {
    Doc cycle = quadDoc();
    cycle.nodes = R"([{"mesh":0},{"children":[2]},{"children":[1]}])";
    expectErrorMentions(cycle.error("cycle"), "cycle");

    Doc twoParents = quadDoc();
    twoParents.nodes = R"([{"children":[2]},{"children":[2]},{"mesh":0}])";
    expectErrorMentions(twoParents.error("twoparents"), "two parents");

    Doc self = quadDoc();
    self.nodes = R"([{"mesh":0,"children":[0]}])";
    expectErrorMentions(self.error("self"), "own child");

    Doc badChild = quadDoc();
    badChild.nodes = R"([{"mesh":0,"children":[5]}])";
    expectErrorMentions(badChild.error("badchild"), "child node 5");

    Doc badMesh = quadDoc();
    badMesh.nodes = R"([{"mesh":3}])";
    expectErrorMentions(badMesh.error("badmesh"), "mesh 3");

    Doc notRoot = quadDoc();
    notRoot.nodes = R"([{"children":[1]},{"mesh":0}])";
    notRoot.scenes = R"([{"nodes":[1]}])";
    expectErrorMentions(notRoot.error("notroot"), "has a parent");

    Doc noScene = quadDoc();  // no scenes: every parentless node is shown
    noScene.scenes.clear();
    noScene.nodes = R"([{"children":[1]},{"mesh":0},{"mesh":0}])";
    EXPECT_EQ(noScene.load("noscene").roots, (std::vector<int>{0, 2}));

    Doc emptyScene = quadDoc();
    emptyScene.scenes = R"([{"nodes":[]}])";
    expectErrorMentions(emptyScene.error("emptyscene"), "no triangles");
}

TEST(GltfImport, Animations) {
    Doc d = quadDoc();
    const size_t times = d.append<float>({0, 1, 2});
    const size_t values = d.append<float>({0, 0, 0, 1, 0, 0, 2, 0, 0});
    d.bufferViews = R"([{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12},)"
                    R"({"buffer":0,"byteOffset":)" +
                    std::to_string(times) +
                    R"(,"byteLength":12},)"
                    R"({"buffer":0,"byteOffset":)" +
                    std::to_string(values) + R"(,"byteLength":36}])";
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},)"
                  R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"},)"
                  R"({"bufferView":2,"componentType":5126,"count":3,"type":"SCALAR"},)"
                  R"({"bufferView":3,"componentType":5126,"count":3,"type":"VEC3"}])";
    const std::string channels = R"("channels":[{"sampler":0,"target":{"node":0,"path":"translation"}},)"
                                 R"({"sampler":0,"target":{"node":0,"path":"weights"}}])";
    d.extra = R"(,"animations":[{"name":"move","samplers":[{"input":2,"output":3}],)" + channels + "}]";
    const dao::Scene s = d.load("anim");
    ASSERT_EQ(s.animations.size(), 1u);
    EXPECT_EQ(s.animations[0].channels.size(), 1u);  // node 0 has no morph targets: its "weights" channel is ignored
    EXPECT_EQ(s.animations[0].start, 0.0f);
    EXPECT_EQ(s.animations[0].end, 2.0f);
    EXPECT_NEAR(dao::poseNodes(s, 0, 1.5f)[0][3].x, 1.5f, 1e-6f);

    Doc decreasing = d;
    decreasing.bin.resize(times);
    decreasing.append<float>({0, 2, 1});
    decreasing.append<float>({0, 0, 0, 1, 0, 0, 2, 0, 0});
    expectErrorMentions(decreasing.error("decreasing"), "decreasing key times");

    Doc badNode = d;
    badNode.extra = R"(,"animations":[{"samplers":[{"input":2,"output":3}],)"
                    R"("channels":[{"sampler":0,"target":{"node":4,"path":"translation"}}]}])";
    expectErrorMentions(badNode.error("animnode"), "node 4");

    Doc rotation = d;  // VEC3 output for a rotation channel
    rotation.extra = R"(,"animations":[{"samplers":[{"input":2,"output":3}],)"
                     R"("channels":[{"sampler":0,"target":{"node":0,"path":"rotation"}}]}])";
    expectErrorMentions(rotation.error("animrotation"), "expected VEC4");

    Doc cubic = d;  // CUBICSPLINE needs three outputs per key
    cubic.extra = R"(,"animations":[{"samplers":[{"input":2,"output":3,"interpolation":"CUBICSPLINE"}],)"
                  R"("channels":[{"sampler":0,"target":{"node":0,"path":"translation"}}]}])";
    expectErrorMentions(cubic.error("animcubic"), "output values for 3 keys");
}

// ---------------------------------------------------------------------------------------------
// Foreign, missing and truncated files

TEST(GltfImport, RejectsMissingAndForeignFiles) {
    expectErrorMentions(loadError(tempPath("does_not_exist.glb")), "does_not_exist.glb");
    writeFile(tempPath("model.obj"), "v 0 0 0\n");
    expectErrorMentions(loadError(tempPath("model.obj")), "not a glTF file");
    writeFile(tempPath("text.gltf"), "this is not JSON at all\n");
    EXPECT_FALSE(loadError(tempPath("text.gltf")).empty());
    writeFile(tempPath("json.gltf"), R"({"hello": [1, 2, 3]})");
    EXPECT_FALSE(loadError(tempPath("json.gltf")).empty());
    writeFile(tempPath("text.glb"), "this is not a binary glTF container either\n");
    EXPECT_FALSE(loadError(tempPath("text.glb")).empty());
    writeFile(tempPath("empty.glb"), "");
    EXPECT_FALSE(loadError(tempPath("empty.glb")).empty());
    // The message is one line starting with the file name.
    const std::string e = loadError(tempPath("text.glb"));
    EXPECT_EQ(e.rfind(tempPath("text.glb") + ": ", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

void expectTruncationsFail(const std::vector<char>& glb, const std::vector<size_t>& lengths,
                           const std::string& name) {
    size_t rejected = 0;
    for (size_t len : lengths) {
        if (len >= glb.size()) continue;
        const std::string path = tempPath(name + "_" + std::to_string(len) + ".glb");
        writeFile(path, glb.data(), len);
        const std::string e = loadError(path);
        EXPECT_FALSE(e.empty()) << name << " truncated to " << len << " bytes loaded";
        rejected += !e.empty();
        std::remove(path.c_str());
    }
    std::printf("[          ] %s: %zu truncated copies rejected\n", name.c_str(), rejected);
}

TEST(GltfImport, TruncatedGlbIsRejected) {
    Doc d = quadDoc();
    std::string json = d.json();
    // The same document with its buffer in the GLB's BIN chunk instead of a data URI.
    const size_t uri = json.find(R"(,"uri")");
    json.erase(uri, json.find('}', uri) - uri);
    const std::vector<char> glb = dao::test::makeGlb(json, d.bin);
    const std::string whole = tempPath("quad.glb");
    writeFile(whole, glb.data(), glb.size());
    ASSERT_EQ(loadError(whole), "");
    std::vector<size_t> every(glb.size());
    for (size_t i = 0; i < glb.size(); ++i) every[i] = i;
    expectTruncationsFail(glb, every, "quad.glb");
}

TEST(GltfImport, TruncatedSampleModelsAreRejected) {
    REQUIRE_MODEL(path, "RiggedSimple.glb");
    const std::vector<char> glb = readFile(path.string());
    ASSERT_GT(glb.size(), 1000u);
    const size_t n = glb.size();
    expectTruncationsFail(glb, {0, 4, 11, 12, 19, 20, 21, 100, 1000, n / 3, n / 2, n - 100, n - 4, n - 1},
                          "RiggedSimple.glb");
}

// Debian's assimp-testmodels: broken and odd glTF files. Each must load or throw InputError.
TEST(GltfImport, AssimpCorpusLoadsOrFailsCleanly) {
    const char* env = std::getenv("DAO_ASSIMP_GLTF_DIR");
    const fs::path dir = env ? env : "/usr/share/assimp/models/glTF2";
    if (!fs::is_directory(dir)) GTEST_SKIP() << "no assimp glTF corpus at " << dir.string();
    size_t loaded = 0, rejected = 0;
    for (const fs::path& f : gltfFilesUnder(dir)) {
        try {
            const dao::Scene s = dao::loadGltf(f.string());
            expectWellFormed(s, f.string());
            ++loaded;
        } catch (const dao::InputError& e) {
            ++rejected;
            std::printf("[          ] rejected %s\n", e.what());
        } catch (const std::exception& e) {
            ADD_FAILURE() << f << ": not an InputError: " << e.what();
        }
    }
    std::printf("[          ] assimp glTF corpus: %zu loaded, %zu rejected\n", loaded, rejected);
    EXPECT_GT(loaded + rejected, 0u);
}

}  // namespace
