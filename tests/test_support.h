// Helpers shared by the tests: the validated GPU context, model discovery, tolerances.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dao/geometry.h"
#include "dao/gpu.h"

namespace dao::test {

/// The shared sample models folder: $DAO_MODELS_DIR, else ../shared/models beside the checkout.
inline std::string modelsDir() {
    if (const char* env = std::getenv("DAO_MODELS_DIR")) return env;
    return std::string(DAO_SOURCE_DIR) + "/../shared/models";
}

/// Every .glb/.gltf directly inside a subfolder of modelsDir(), sorted.
inline std::vector<std::string> sharedModels() {
    std::vector<std::string> out;
    std::error_code ec;
    if (!std::filesystem::is_directory(modelsDir(), ec)) return out;
    for (const auto& dir : std::filesystem::directory_iterator(modelsDir(), ec))
        for (const auto& f : std::filesystem::directory_iterator(dir.path(), ec)) {
            const std::string ext = f.path().extension().string();
            if (ext == ".glb" || ext == ".gltf") out.push_back(f.path().string());
        }
    std::sort(out.begin(), out.end());
    return out;
}

inline std::string sharedModel(const std::string& name) {
    for (const std::string& m : sharedModels())
        if (std::filesystem::path(m).stem() == name) return m;
    return {};
}

/// DAO_CPU_TESTS_ONLY=1 skips every test that needs a Vulkan device (scripts/test.sh asan-cpu).
inline bool cpuTestsOnly() {
    const char* v = std::getenv("DAO_CPU_TESTS_ONLY");
    return v && *v && std::string(v) != "0";
}

/// Set by every test that opens a Vulkan device, in its own process or in a tool it runs.
/// LeakSanitizer cannot name the frames of drivers and layers that the Vulkan loader has already
/// unloaded, so tests/test_main.cpp leak-checks a test process only when this stayed false; the
/// GPU tests' Vulkan objects are checked by the validation layer instead.
inline bool& deviceOpened() {
    static bool opened = false;
    return opened;
}

/// First line of a test that runs a tool (which opens a Vulkan device).
#define DAO_REQUIRE_DEVICE() \
    do { \
        ::dao::test::deviceOpened() = true; \
        if (::dao::test::cpuTestsOnly()) GTEST_SKIP() << "needs a Vulkan device (DAO_CPU_TESTS_ONLY is set)"; \
    } while (0)

/// A GPU test: one validated context per test, and a check that no validation message arrived.
class GpuTest : public ::testing::Test {
protected:
    void SetUp() override {
        DAO_REQUIRE_DEVICE();
        gpu::ContextOptions o;
        o.validate = true;
        if (const char* d = std::getenv("DAO_DEVICE")) o.device = d;
        context = std::make_unique<gpu::Context>(o);
    }
    void TearDown() override {
        if (!context) return;  // skipped
        const uint32_t messages = context->validationMessageCount();
        context.reset();
        EXPECT_EQ(messages, 0u) << "Vulkan validation reported messages (printed above)";
    }
    std::unique_ptr<gpu::Context> context;
};

inline float diagonal(const std::vector<glm::vec3>& points) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : points) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    return glm::length(hi - lo);
}

}  // namespace dao::test
