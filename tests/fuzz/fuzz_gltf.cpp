// libFuzzer target for the glTF import path: bytes -> loadGltfFromMemory -> welded cage -> one
// level of OpenSubdiv refinement -> disks and the hierarchy. Any outcome but success or
// dao::InputError (another exception, a crash, a sanitizer report, a hang) is a finding.
// Each input is also loaded from a file in a folder that holds a buffer file (beside.bin), with
// another one above it (above.bin), so that the URI rules (what a model may read) are fuzzed too:
// above.bin's access time starts at the epoch, and a load that reads it (the time moves: relatime)
// is a finding. (On a file system mounted noatime the check sees nothing; it never misfires.) Seeds with external URIs:
// tests/data/fuzz/uri_*.gltf. Built by scripts/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/occlusion.h"
#include "dao/prepared_scene.h"
#include "dao/scene.h"

namespace {

// A unit quad's 60 bytes (4 float positions, 6 ushort indices) in model/beside.bin and in
// above.bin, beside the model's folder.
std::filesystem::path above;

std::filesystem::path makeFolders() {
    const std::filesystem::path base = std::filesystem::temp_directory_path() / ("dao_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(base / "model");
    above = base / "above.bin";
    const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const uint16_t i[6] = {0, 1, 2, 0, 2, 3};
    for (const std::filesystem::path& file : {base / "model" / "beside.bin", above}) {
        std::ofstream f(file, std::ios::binary);
        f.write(reinterpret_cast<const char*>(p), sizeof(p));
        f.write(reinterpret_cast<const char*>(i), sizeof(i));
    }
    const struct timespec times[2] = {{0, 0}, {0, UTIME_OMIT}};  // atime: the epoch
    utimensat(AT_FDCWD, above.c_str(), times, 0);
    return base / "model";
}

void loadFromFolder(const uint8_t* data, size_t size) {
    static const std::filesystem::path folder = makeFolders();
    const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::filesystem::path path = folder / (binary ? "input.glb" : "input.gltf");
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
    try {
        (void)dao::loadGltf(path.string());
    } catch (const dao::InputError&) {
    }
    struct stat st {};
    if (stat(above.c_str(), &st) == 0 && st.st_atime != 0) {
        std::fprintf(stderr, "the model read %s, outside its folder\n", above.c_str());
        std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    loadFromFolder(data, size);
    try {
        const dao::Scene scene = dao::loadGltfFromMemory(data, size, "fuzz input");
        const int animation = dao::findAnimation(scene, "");
        const dao::Cage cage = dao::buildCage(scene);
        (void)dao::posedCage(scene, cage, animation, 0.5f);  // morph weights, then skin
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
