// Inputs found by scripts/fuzz.sh, replayed through the same path as the fuzz target: each must
// load and build, or be refused with dao::InputError; nothing else (no other exception, no crash,
// no sanitizer report in the asan preset).
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/occlusion.h"
#include "dao/scene.h"

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryFindingIsRefusedOrBuilt) {
    const fs::path dir = fs::path(DAO_SOURCE_DIR) / "tests" / "data" / "fuzz";
    size_t count = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        SCOPED_TRACE(entry.path().string());
        std::ifstream in(entry.path(), std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        ++count;
        try {
            const dao::Scene scene = dao::loadGltfFromMemory(bytes.data(), bytes.size(), entry.path().filename().string());
            const dao::Cage cage = dao::buildCage(scene);
            const dao::Refinement refinement = dao::buildRefinement(cage, 1);
            std::vector<glm::vec3> rest;
            for (const auto& v : cage.vertices) rest.emplace_back(v.restPosition);
            (void)dao::buildHierarchy(dao::computeDisks(refinement, dao::applyStencils(refinement, rest)), {},
                                      refinement.openSheet);
        } catch (const dao::InputError&) {
        }
    }
    EXPECT_GT(count, 0u);
}
