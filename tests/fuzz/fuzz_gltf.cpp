// libFuzzer target for the glTF import path: bytes -> loadGltfFromMemory -> welded cage -> one
// level of OpenSubdiv refinement -> disks and the hierarchy. Any outcome but success or
// dao::InputError (another exception, a crash, a sanitizer report, a hang) is a finding.
// Built by scripts/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/occlusion.h"
#include "dao/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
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
