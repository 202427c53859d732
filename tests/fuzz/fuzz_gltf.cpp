// libFuzzer target for the glTF import path: bytes -> loadGltfFromMemory -> welded cage -> one
// level of OpenSubdiv refinement -> disks and the hierarchy. Any outcome but success or
// dao::InputError (another exception, a crash, a sanitizer report, a hang) is a finding.
// Each input is also loaded from a file in a folder that holds a buffer file (beside.bin), with a
// FIFO above it (above.bin), so that the URI rules (what a model may read) are fuzzed too: a
// model that opens above.bin blocks there, and libFuzzer reports the hang. Seeds with external URIs:
// tests/data/fuzz/uri_*.gltf. Built by scripts/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <sys/stat.h>
#include <unistd.h>

#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/occlusion.h"
#include "dao/scene.h"

namespace {

// A unit quad's 60 bytes (4 float positions, 6 ushort indices) in model/beside.bin, and the FIFO
// above.bin beside the model's folder.
std::filesystem::path makeFolders() {
    const std::filesystem::path base = std::filesystem::temp_directory_path() / ("dao_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(base / "model");
    const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const uint16_t i[6] = {0, 1, 2, 0, 2, 3};
    std::ofstream f(base / "model" / "beside.bin", std::ios::binary);
    f.write(reinterpret_cast<const char*>(p), sizeof(p));
    f.write(reinterpret_cast<const char*>(i), sizeof(i));
    mkfifo((base / "above.bin").c_str(), 0600);
    return base / "model";
}

void loadFromFolder(const uint8_t* data, size_t size) {
    static const std::filesystem::path folder = makeFolders();
    const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::filesystem::path path = folder / (binary ? "input.glb" : "input.gltf");
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
    (void)dao::loadGltf(path.string());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        loadFromFolder(data, size);
    } catch (const dao::InputError&) {
    }
    try {
        const dao::Scene scene = dao::loadGltfFromMemory(data, size, "fuzz input");
        const int animation = dao::findAnimation(scene, "");
        const std::vector<glm::mat4> world = dao::poseNodes(scene, animation, 0.5f);
        const dao::Cage cage = dao::buildCage(scene);
        (void)dao::skinCage(cage, dao::scenePalette(scene, cage, world));
        if (cage.faceVertexCounts.size() > 20000) return 0;  // keep each input fast
        const dao::Refinement refinement = dao::buildRefinement(cage, 1);
        std::vector<glm::vec3> rest;
        for (const auto& v : cage.vertices) rest.emplace_back(v.restPosition);
        (void)dao::buildHierarchy(dao::computeDisks(refinement, dao::applyStencils(refinement, rest)), {},
                                  refinement.openSheet);
    } catch (const dao::InputError&) {
        // A clear rejection is a correct outcome.
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected exception: %s\n", e.what());
        std::abort();
    }
    return 0;
}
