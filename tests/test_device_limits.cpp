// Scenes larger than the device's limits. The limits a Buffer and a dispatch check are lowered in
// the context (a smaller device, simulated): a pass with more workgroups than one row allows must
// give the same result as one row, and a buffer over the storage range, the allocation limit or
// the heap must be refused with a DeviceError that names the limit, before anything is lost.
#include <gtest/gtest.h>

#include <cstdio>

#include "dao/error.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "refit_comp.h"
#include "test_support.h"

using namespace dao;

namespace {

// The built-in tube at `level`, and the inputs of its frame at t = 0.8 in the AO view.
struct TubeFrame {
    PreparedScene prepared;
    FrameInputs inputs;
    explicit TubeFrame(int level) : prepared(builtinScene(), SceneOptions{level, "", {}, false}) {
        inputs = prepared.frameAt(0.8f);
        inputs.mode = DAO_MODE_AO;
    }
};

// The message of the DeviceLimitError f throws ("" if none; any other exception fails the test).
std::string limitErrorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const DeviceLimitError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(GroupGrid, FoldsRowsAboveTheDeviceLimit) {
    VkPhysicalDeviceLimits limits{};
    limits.maxComputeWorkGroupCount[0] = 65535;
    limits.maxComputeWorkGroupCount[1] = 65535;
    EXPECT_EQ(gpu::groupGrid(limits, 0).x, 0u);
    EXPECT_EQ(gpu::groupGrid(limits, 1).x, 1u);
    EXPECT_EQ(gpu::groupGrid(limits, 65535u * DAO_GROUP_SIZE).y, 1u);
    // One group more than a row holds: two rows, evenly filled.
    const gpu::GroupGrid two = gpu::groupGrid(limits, 65535u * DAO_GROUP_SIZE + 1);
    EXPECT_EQ(two.y, 2u);
    EXPECT_EQ(two.x, 32768u);
    // Every count: the grid covers it, each row within the limit, less than one row of slack.
    limits.maxComputeWorkGroupCount[0] = 7;
    for (uint32_t count = 1; count < 4000; count += 13) {
        const gpu::GroupGrid g = gpu::groupGrid(limits, count);
        const uint64_t groups = (count + DAO_GROUP_SIZE - 1) / DAO_GROUP_SIZE;
        ASSERT_LE(g.x, 7u);
        ASSERT_GE(uint64_t(g.x) * g.y, groups) << count;
        ASSERT_LT(uint64_t(g.x) * g.y - groups, g.y) << count;
    }
    // The largest count a uint32 holds needs 2^26 groups: more rows than 65535 x 7 allows.
    limits.maxComputeWorkGroupCount[1] = 65535;
    EXPECT_THROW(gpu::groupGrid(limits, 0xFFFFFFFFu), DeviceLimitError);
}

class DeviceLimits : public test::GpuTest {};

TEST_F(DeviceLimits, PassesSplitIntoRowsMatchOneRow) {
    const TubeFrame s(1);
    ASSERT_GT(s.prepared.refinement.vertexCount(), 8u * DAO_GROUP_SIZE);
    // Both renderers live at once, so the second cannot find the first one's results in
    // recycled memory.
    Renderer oneRowRenderer(*context, s.prepared, 32, 32);
    oneRowRenderer.render(s.inputs);
    const std::vector<shader::Occlusion> oneRow = oneRowRenderer.occlusion();
    const std::vector<glm::vec4> oneRowPositions = oneRowRenderer.refinedPositions();
    // Three groups per row: every pass (skin, refine, disks, refit, occlusion) runs as many rows.
    context->properties.limits.maxComputeWorkGroupCount[0] = 3;
    Renderer rowsRenderer(*context, s.prepared, 32, 32);
    rowsRenderer.render(s.inputs);
    const std::vector<shader::Occlusion> rows = rowsRenderer.occlusion();
    const std::vector<glm::vec4> rowsPositions = rowsRenderer.refinedPositions();
    ASSERT_EQ(rows.size(), oneRow.size());
    ASSERT_EQ(rowsPositions, oneRowPositions);
    for (size_t i = 0; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].bentAccessibility, oneRow[i].bentAccessibility) << "vertex " << i;
    }
}

TEST_F(DeviceLimits, BufferOverStorageRangeIsRefused) {
    const TubeFrame s(2);
    context->properties.limits.maxStorageBufferRange = 64 * 1024;
    const std::string e = limitErrorOf([&] { Renderer renderer(*context, s.prepared, 32, 32); });
    std::printf("[          ] %s\n", e.c_str());
    EXPECT_NE(e.find("exceeds the device's storage buffer range (65536 bytes)"), std::string::npos) << e;
    EXPECT_NE(e.find("does not fit " + context->deviceName() + "; a lower subdivision level does"), std::string::npos) << e;
    for (VkDeviceSize bytes : context->heapBytesInUse) EXPECT_EQ(bytes, 0u) << "memory left allocated";
}

// Brute force's per-receiver state (BruteState, 544 bytes) is the largest buffer per vertex, and
// only brute force uses it: a device whose storage range holds every other buffer but not that
// one still renders the scene, and refuses brute force on it with a clear error.
TEST_F(DeviceLimits, BruteForceStateOverStorageRangeRefusesOnlyBruteForce) {
    const TubeFrame s(1);
    const VkDeviceSize states = VkDeviceSize(s.prepared.refinement.vertexCount()) * sizeof(shader::BruteState);
    context->properties.limits.maxStorageBufferRange = uint32_t(states - 1);
    Renderer renderer(*context, s.prepared, 32, 32);
    EXPECT_NO_THROW(renderer.render(s.inputs));
    FrameInputs brute = s.inputs;
    brute.occlusion.brute = true;
    try {
        renderer.render(brute);
        ADD_FAILURE() << "brute force ran without its state buffer";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("brute force is limited to"), std::string::npos) << e.what();
    }
}

// The disks and occlusion passes read their inputs through texel views (the disks pass, built first,
// over the refined positions): a view over more texels than the device allows is refused like a
// buffer over the storage range.
TEST_F(DeviceLimits, TexelViewOverTheDeviceLimitIsRefused) {
    const TubeFrame s(2);
    context->properties.limits.maxTexelBufferElements = 4096;
    const std::string e = limitErrorOf([&] { Renderer renderer(*context, s.prepared, 32, 32); });
    std::printf("[          ] %s\n", e.c_str());
    EXPECT_NE(e.find("exceeds the device's texel buffer limit (4096 texels)"), std::string::npos) << e;
    EXPECT_NE(e.find("does not fit " + context->deviceName() + "; a lower subdivision level does"), std::string::npos) << e;
    for (VkDeviceSize bytes : context->heapBytesInUse) EXPECT_EQ(bytes, 0u) << "memory left allocated";
}

TEST_F(DeviceLimits, BufferOverAllocationLimitIsRefused) {
    const TubeFrame s(2);
    context->maxAllocationSize = 100 * 1024;
    const std::string e = limitErrorOf([&] { Renderer renderer(*context, s.prepared, 32, 32); });
    EXPECT_NE(e.find("more than " + context->deviceName() + " can allocate (largest allocation 100 KiB"),
              std::string::npos)
        << e;
    for (VkDeviceSize bytes : context->heapBytesInUse) EXPECT_EQ(bytes, 0u) << "memory left allocated";
}

TEST_F(DeviceLimits, SceneOverTheMemoryHeapIsRefused) {
    const TubeFrame s(2);
    // Pretend the heaps are nearly full: 256 KiB left in each.
    for (uint32_t h = 0; h < context->memoryProperties.memoryHeapCount; ++h)
        context->heapBytesInUse[h] = context->memoryProperties.memoryHeaps[h].size - (256u << 10);
    const std::vector<VkDeviceSize> before(context->heapBytesInUse.begin(), context->heapBytesInUse.end());
    const std::string e = limitErrorOf([&] { Renderer renderer(*context, s.prepared, 32, 32); });
    EXPECT_NE(e.find("already in dao's buffers"), std::string::npos) << e;
    // Everything the failed construction allocated was freed again.
    EXPECT_EQ(std::vector<VkDeviceSize>(context->heapBytesInUse.begin(), context->heapBytesInUse.end()), before);
    context->heapBytesInUse = {};
}

// A pass's descriptor set must name every binding of its shader once (shared.h's DAO_* names): a
// missing or repeated binding is a programming error caught when the set is written.
TEST_F(DeviceLimits, ADescriptorSetWithAMissingOrRepeatedBindingIsRefused) {
    gpu::ComputePipeline pipeline(*context, refit_comp_spv, sizeof(refit_comp_spv), DAO_REFIT_BINDINGS,
                                  sizeof(shader::RefitPush));
    static_assert(DAO_REFIT_BINDINGS == 7, "one buffer per binding below");
    gpu::Buffer a = gpu::storageBuffer(*context, 64), b = gpu::storageBuffer(*context, 64), c = gpu::storageBuffer(*context, 64);
    // Every binding but the last given (in a shuffled order), then one of them again, or one past the end.
    std::vector<gpu::Binding> most = {{DAO_REFIT_NODES, &c}, {DAO_REFIT_DISKS, &a}, {DAO_REFIT_PASS1, &b},
                                      {DAO_REFIT_FINAL, &a}, {DAO_REFIT_ALBEDO, &b}, {DAO_REFIT_INDIRECT, &c}};
    EXPECT_THROW(pipeline.makeSet(most), std::logic_error);
    std::vector<gpu::Binding> repeated = most;
    repeated.push_back({DAO_REFIT_DISKS, &b});
    EXPECT_THROW(pipeline.makeSet(repeated), std::logic_error);
    std::vector<gpu::Binding> beyond = most;
    beyond.push_back({DAO_REFIT_BINDINGS, &b});
    EXPECT_THROW(pipeline.makeSet(beyond), std::logic_error);
    most.push_back({DAO_REFIT_RADIANCE, &a});
    EXPECT_NO_THROW(pipeline.makeSet(most));
}
