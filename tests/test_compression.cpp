// Compressed glTF geometry (EXT_meshopt_compression, KHR_draco_mesh_compression) against the same
// model uncompressed: the skinned arm compressed in the test with the libraries themselves,
// gltfpack's output against its uncompressed twin, and the Draco 2CylinderEngine of Debian's assimp
// corpus against its plain copy. Broken compressed files are in test_broken_variants.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unordered_map>

#include "compressed_arm.h"
#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/prepared_scene.h"
#include "dao/scene.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

using namespace dao;
using namespace dao::test::arm;

Scene load(const Gltf& g, const std::string& name) {
    const std::vector<char> glb = g.glb();
    return loadGltfFromMemory(glb.data(), glb.size(), name);
}

// Faces as triangles with their smallest index first (a codec may rotate a triangle, keeping its
// winding).
std::vector<glm::uvec3> canonicalFaces(const Primitive& p) {
    std::vector<glm::uvec3> out;
    for (size_t f = 0; f + 2 < p.faceVertexIndices.size(); f += 3) {
        glm::uvec3 t(p.faceVertexIndices[f], p.faceVertexIndices[f + 1], p.faceVertexIndices[f + 2]);
        while (t.x > t.y || t.x > t.z) t = glm::uvec3(t.y, t.z, t.x);
        out.push_back(t);
    }
    return out;
}

// The largest distance from a point of `a` to the nearest point of `b`, looking no further than
// `reach` (beyond it: infinity). A grid of reach-sized cells keeps it linear.
float oneSidedDistance(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b, float reach) {
    const auto key = [reach](glm::vec3 p, glm::ivec3 d) {
        const glm::ivec3 c = glm::ivec3(glm::floor(p / reach)) + d;
        return (int64_t(c.x) * 73856093) ^ (int64_t(c.y) * 19349663) ^ (int64_t(c.z) * 83492791);
    };
    std::unordered_multimap<int64_t, size_t> grid;
    for (size_t i = 0; i < b.size(); ++i) grid.emplace(key(b[i], glm::ivec3(0)), i);
    float worst = 0.0f;
    for (const glm::vec3& p : a) {
        float best = INFINITY;
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    const auto [lo, hi] = grid.equal_range(key(p, {dx, dy, dz}));
                    for (auto it = lo; it != hi; ++it) best = std::min(best, glm::length(p - b[it->second]));
                }
        worst = std::max(worst, best > reach ? INFINITY : best);
    }
    return worst;
}

// Both ways, relative to the diagonal of `a`'s bounds.
float relativeSetDistance(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b, float reach) {
    const float d = dao::test::diagonal(a);
    return std::max(oneSidedDistance(a, b, reach * d), oneSidedDistance(b, a, reach * d)) / d;
}

size_t triangleCount(const Scene& s) {
    size_t n = 0;
    for (const Instance& inst : sceneInstances(s))
        for (const Primitive& p : s.meshes[size_t(inst.mesh)].primitives) n += p.faceVertexIndices.size() / 3;
    return n;
}

// The posed cages of `a` and `b` (loaded from files) agree as point sets at the start, middle and
// end of their first animation (the rest pose when there is none), within `tolerance` of the
// bounding-box diagonal, and they have the same triangles (b up to `trianglesLost` fewer).
void expectSamePosedGeometry(const Scene& a, const Scene& b, float tolerance, const std::string& what,
                             size_t trianglesLost = 0) {
    EXPECT_LE(triangleCount(b), triangleCount(a)) << what;
    EXPECT_GE(triangleCount(b) + trianglesLost, triangleCount(a)) << what;
    const Cage ca = buildCage(a), cb = buildCage(b);
    const int animation = a.animations.empty() ? -1 : 0;
    ASSERT_EQ(b.animations.empty() ? -1 : 0, animation) << what;
    for (float u : {0.0f, 0.5f, 1.0f}) {
        const float t = animation < 0 ? 0.0f : a.animations[0].start + u * (a.animations[0].end - a.animations[0].start);
        const float d = relativeSetDistance(posedCage(a, ca, animation, t), posedCage(b, cb, animation, t), 0.01f);
        EXPECT_LE(d, tolerance) << what << " at t " << t;
    }
}

// A command's exit status, its output discarded.
int run(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()); }

std::string tempPath(const std::string& name) {
    return (fs::path(testing::TempDir()) / ("dao_compression_" + std::to_string(getpid()) + "_" + name)).string();
}

void writeFile(const std::string& path, const std::vector<char>& bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

TEST(MeshoptCompression, DecodesEveryBufferViewOfTheArmExactly) {
    const Scene plain = load(serialise(baseArm()), "arm.glb");
    const Scene packed = load(meshoptCompress(serialise(baseArm()), false), "arm-meshopt.glb");
    const Primitive &p = plain.meshes.at(0).primitives.at(0), &q = packed.meshes.at(0).primitives.at(0);
    EXPECT_EQ(p.positions, q.positions);
    EXPECT_EQ(p.joints, q.joints);
    EXPECT_EQ(p.weights, q.weights);
    EXPECT_EQ(canonicalFaces(p), canonicalFaces(q));
    ASSERT_EQ(packed.animations.size(), 1u);
    const Cage ca = buildCage(plain), cb = buildCage(packed);
    EXPECT_EQ(posedCage(plain, ca, 0, 0.5f), posedCage(packed, cb, 0, 0.5f)) << "the skin or the animation differs";
}

TEST(MeshoptCompression, FiltersDecodeToTheirQuantizedValues) {
    const Gltf withNormals = armWithNormals();
    const Scene plain = load(withNormals, "arm.glb");
    const Scene packed = load(meshoptCompress(withNormals, true), "arm-meshopt-filters.glb");
    const Primitive &p = plain.meshes.at(0).primitives.at(0), &q = packed.meshes.at(0).primitives.at(0);
    ASSERT_EQ(p.positions.size(), q.positions.size());
    float position = 0.0f, normal = 0.0f;
    for (size_t v = 0; v < p.positions.size(); ++v) {
        position = std::max(position, glm::length(p.positions[v] - q.positions[v]));
        normal = std::max(normal, glm::length(p.normals[v] - q.normals[v]));
    }
    EXPECT_LE(position, 1e-6f) << "EXPONENTIAL keeps 24 bits of mantissa";
    EXPECT_LE(normal, 0.02f) << "OCTAHEDRAL at 8 bits";
    EXPECT_GT(normal, 0.0f) << "the normals did not go through the 8-bit filter";
    const float diag = dao::test::diagonal(p.positions);
    const std::vector<glm::vec3> a = posedCage(plain, buildCage(plain), 0, 0.5f),
                                 b = posedCage(packed, buildCage(packed), 0, 0.5f);
    ASSERT_EQ(a.size(), b.size());
    float posed = 0.0f;
    for (size_t v = 0; v < a.size(); ++v) posed = std::max(posed, glm::length(a[v] - b[v]));
    EXPECT_LE(posed, 1e-4f * diag) << "QUATERNION keys at 16 bits";
}

// gltfpack quantizes (KHR_mesh_quantization) and resamples the animation, so its compressed
// output is compared with its own uncompressed output of the same model: -c (no filters) must
// decode exactly; -cc also filters, storing rotation keys in 12 bits (QUATERNION), which moves a
// posed CesiumMan by up to 2.7e-4 of its diagonal, so 1e-3. The rest pose of -c must match the
// original within its 14-bit positions.
void checkGltfpack(const std::string& source, const std::string& name) {
    ASSERT_EQ(run("gltfpack -h"), 256) << "gltfpack is not installed (scripts/install-deps.sh installs it)";
    const std::string plain = tempPath(name + "_q.glb"), c = tempPath(name + "_c.glb"), cc = tempPath(name + "_cc.glb");
    ASSERT_EQ(run("gltfpack -i '" + source + "' -o '" + plain + "'"), 0);
    ASSERT_EQ(run("gltfpack -c -i '" + source + "' -o '" + c + "'"), 0);
    ASSERT_EQ(run("gltfpack -cc -i '" + source + "' -o '" + cc + "'"), 0);
    const Scene original = loadGltf(source), twin = loadGltf(plain), compressed = loadGltf(c),
                moreCompressed = loadGltf(cc);
    expectSamePosedGeometry(twin, compressed, 1e-6f, name + ": gltfpack -c against gltfpack");
    expectSamePosedGeometry(twin, moreCompressed, 1e-3f, name + ": gltfpack -cc against gltfpack");
    // The original is not resampled, so only its rest pose is compared.
    const float rest = relativeSetDistance(posedCage(original, buildCage(original), -1, 0.0f),
                                           posedCage(compressed, buildCage(compressed), -1, 0.0f), 0.01f);
    EXPECT_LE(rest, 1e-4f) << name << ": gltfpack -c against the original, rest pose";
    for (const std::string& f : {plain, c, cc}) fs::remove(f);
}

TEST(MeshoptCompression, GltfpackOutputOfTheArmMatchesItsUncompressedTwin) {
    const std::string source = tempPath("arm.glb");
    writeFile(source, baseGlb());
    checkGltfpack(source, "arm");
    fs::remove(source);
}

TEST(MeshoptCompression, GltfpackOutputOfCesiumManMatchesItsUncompressedTwin) {
    const std::string source = dao::test::sharedModel("CesiumMan");
    if (source.empty()) GTEST_SKIP() << "CesiumMan is not among the shared models";
    checkGltfpack(source, "CesiumMan");
}

TEST(DracoCompression, DecodesTheArmLosslessly) {
    const Scene plain = load(serialise(baseArm()), "arm.glb");
    const Scene packed = load(dracoArm(), "arm-draco.glb");
    expectSamePosedGeometry(plain, packed, 0.0f, "Draco arm");
    // Draco renumbers the vertices: match each decoded vertex to its original by position.
    const Primitive &p = plain.meshes.at(0).primitives.at(0), &q = packed.meshes.at(0).primitives.at(0);
    ASSERT_EQ(q.positions.size(), p.positions.size());
    for (size_t v = 0; v < q.positions.size(); ++v) {
        const auto it = std::find(p.positions.begin(), p.positions.end(), q.positions[v]);
        ASSERT_NE(it, p.positions.end()) << "decoded vertex " << v << " is not an original one";
        const size_t o = size_t(it - p.positions.begin());
        EXPECT_EQ(q.joints[v], p.joints[o]) << v;
        EXPECT_EQ(q.weights[v], p.weights[o]) << v;
    }
}

TEST(DracoCompression, TheAssimpEngineMatchesItsUncompressedCopy) {
    const std::string corpus = "/usr/share/assimp/models/glTF2/";
    const std::string draco = corpus + "draco/2CylinderEngine.gltf", plain = corpus + "2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
    if (!fs::exists(draco) || !fs::exists(plain)) GTEST_SKIP() << "assimp-testmodels is not installed";
    const Scene a = loadGltf(plain), b = loadGltf(draco);
    // The file's Draco positions are quantized to 11 bits (mesh 0: a range of 106.5, so half a step
    // is 0.026): vertices move by up to 1.3e-4 of the diagonal. 6 of the 110,342 triangles are missing
    // after the import (degenerate ones are dropped). The decoder itself is checked losslessly above.
    expectSamePosedGeometry(a, b, 2e-4f, "2CylinderEngine", 6);
}

TEST(Compression, UnsupportedRequiredExtensionsAreNamed) {
    Gltf g = serialise(baseArm());
    require(g, "EXT_made_up_compression");
    EXPECT_THROW(
        {
            try {
                load(g, "arm.glb");
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find("requires the extension EXT_made_up_compression"),
                          std::string::npos)
                    << e.what();
                throw;
            }
        },
        InputError);
}

}  // namespace
