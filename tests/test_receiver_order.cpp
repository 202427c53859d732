// The receiver order pass (shaders/order.comp, OrderPass in passes.h): within each block of
// DAO_GROUP_SIZE listed receivers, sorted by their last walks' evaluations (the refine list by its
// keys), ties in list order; and the renderer's results with it, which must not depend on the order.
#include <algorithm>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "dao/passes.h"
#include "dao/prepared_scene.h"
#include "dao/renderer.h"
#include "test_support.h"

namespace dao {
namespace {

class ReceiverOrder : public test::GpuTest {};

template <class T>
gpu::Buffer filled(gpu::Context& context, const std::vector<T>& v) {
    gpu::Buffer b = gpu::storageBuffer(context, v.size() * sizeof(T));
    b.upload(v);
    return b;
}

std::vector<uint32_t> downloaded(gpu::Buffer& b, size_t count) {
    std::vector<uint32_t> v(count);
    b.download(v.data(), count * sizeof(uint32_t));
    return v;
}

// `words` sorted within each block of DAO_GROUP_SIZE by their keys, stably: the independent
// reference.
std::vector<uint32_t> sortedInBlocks(const std::vector<uint32_t>& words, size_t count, const std::vector<uint32_t>& keys) {
    std::vector<uint32_t> out = words;
    for (size_t b = 0; b < count; b += DAO_GROUP_SIZE) {
        const size_t end = std::min(count, b + DAO_GROUP_SIZE);
        std::vector<size_t> entries;
        for (size_t i = b; i < end; ++i) entries.push_back(i);
        std::stable_sort(entries.begin(), entries.end(), [&](size_t x, size_t y) { return keys[x] < keys[y]; });
        for (size_t k = 0; k < entries.size(); ++k) out[b + k] = words[entries[k]];
    }
    return out;
}

TEST_F(ReceiverOrder, SortsEachBlockByTheLastWalksAndKeepsTiesInOrder) {
    // 150 receivers: two whole blocks and a partial one. Keys with many ties, and some words
    // flagged cut short (the flag is not part of the key).
    const uint32_t receivers = 150, vertexCount = 400;
    std::vector<uint32_t> evaluations(vertexCount);
    for (uint32_t v = 0; v < vertexCount; ++v) evaluations[v] = (v * 7919u) % 23u + ((v % 11u) == 3u ? DAO_WALK_CUT_SHORT : 0u);
    std::vector<uint32_t> leaves, vertices, keys;
    for (uint32_t i = 0; i < receivers; ++i) {
        leaves.push_back(1000u + 3u * i);
        vertices.push_back((i * 37u) % vertexCount);
        keys.push_back(evaluations[vertices.back()] & ~DAO_WALK_CUT_SHORT);
    }
    gpu::Buffer leavesBuffer = filled(*context, leaves), verticesBuffer = filled(*context, vertices);
    gpu::Buffer evaluationsBuffer = filled(*context, evaluations);
    gpu::Buffer ordered = filled(*context, std::vector<uint32_t>(receivers, 0xDEADu));
    // A refine list of 137 entries (vertex, weight bits) in room for 200, with a key per entry.
    const uint32_t refineCapacity = 200, refineCount = 137;
    std::vector<uint32_t> refine = {refineCount}, refineKeys;
    for (uint32_t i = 0; i < refineCapacity; ++i) {
        refine.push_back((i * 53u + 5u) % vertexCount);
        refine.push_back(0x3f000000u + i);  // distinct per entry
        refineKeys.push_back((i * 31u) % 17u);
    }
    gpu::Buffer refineBuffer = filled(*context, refine), refineKeysBuffer = filled(*context, refineKeys);
    OrderPass pass(*context, leavesBuffer, verticesBuffer, evaluationsBuffer, ordered, refineBuffer, refineKeysBuffer,
                   receivers, refineCapacity);

    context->submitAndWait([&](VkCommandBuffer cmd) { pass.record(cmd, true); });
    const std::vector<uint32_t> sorted = downloaded(ordered, receivers);
    EXPECT_EQ(sorted, sortedInBlocks(leaves, receivers, keys));
    EXPECT_NE(sorted, leaves) << "the keys should reorder something";

    context->submitAndWait([&](VkCommandBuffer cmd) { pass.record(cmd, false); });
    EXPECT_EQ(downloaded(ordered, receivers), leaves) << "without sorting the leaves keep their order";

    // The refine list in place: its listed entries (vertex with weight) by their keys, block by
    // block; the room past the count untouched.
    context->submitAndWait([&](VkCommandBuffer cmd) { pass.recordRefineList(cmd); });
    const std::vector<uint32_t> after = downloaded(refineBuffer, refine.size());
    EXPECT_EQ(after[0], refineCount);
    std::vector<uint32_t> entries, sortedEntries;
    for (uint32_t i = 0; i < refineCapacity; ++i) entries.push_back(i);
    sortedEntries = sortedInBlocks(entries, refineCount, refineKeys);
    for (uint32_t i = 0; i < refineCapacity; ++i) {
        EXPECT_EQ(after[1 + 2 * i], refine[1 + 2 * sortedEntries[i]]) << "entry " << i;
        EXPECT_EQ(after[2 + 2 * i], refine[2 + 2 * sortedEntries[i]]) << "entry " << i;
    }
}

TEST_F(ReceiverOrder, ConsecutiveFramesMatchTheCpuReferenceInTheirNewOrder) {
    // Coarse receivers with the receiver walk: from the second frame on the receivers walk in
    // the order of the frame before, and the refine list in its parents' order. Each frame must
    // still match the CPU.
    const PreparedScene s(builtinScene("hand"), SceneOptions{2});
    Renderer renderer(*context, s, 16, 16);
    std::vector<uint32_t> lastCounts;  // per vertex, the frame before's
    for (float t : {0.4f, 0.9f}) {
        FrameInputs in = s.frameAt(t);
        in.occlusion.coarseReceivers = true;
        in.occlusion.walk = Walk::Receiver;
        renderer.render(in);
        const std::vector<shader::Disk> disks = renderer.disks();
        Hierarchy cpu = s.hierarchy;
        const std::vector<float> darkness = renderer.darkness();  // (the default's dark threshold)
        const std::vector<shader::Occlusion> expected = computeOcclusion(cpu, s.refinement, disks, in.occlusion, nullptr, &darkness);
        const std::vector<shader::Occlusion> got = renderer.occlusion();
        float worst = 0.0f;
        for (size_t v = 0; v < got.size(); ++v) worst = std::max(worst, std::abs(got[v].bentAccessibility.w - expected[v].bentAccessibility.w));
        EXPECT_LE(worst, 1e-4f) << "t = " << t;
        // The walks took the receivers sorted, block by block, by the frame before's counts.
        const std::vector<uint32_t> order = renderer.orderedReceivers();
        ASSERT_EQ(order.size(), s.refinement.carry.receivers.size());
        if (!lastCounts.empty()) {
            size_t moved = 0;
            for (size_t i = 0; i < order.size(); ++i) {
                moved += i > 0 && order[i] < order[i - 1] ? 1 : 0;  // (the leaves' own order ascends)
                if (i % DAO_GROUP_SIZE == 0) continue;
                const uint32_t before = lastCounts[shader::nodeVertex(s.hierarchy.nodes[order[i - 1]].links)];
                const uint32_t here = lastCounts[shader::nodeVertex(s.hierarchy.nodes[order[i]].links)];
                EXPECT_LE(before, here) << "receiver " << i;
            }
            EXPECT_GT(moved, 0u) << "some receivers should leave their leaf order";
        }
        lastCounts.assign(s.refinement.vertexCount(), 0);
        const std::vector<uint32_t> counts = renderer.evaluations();  // (coarse: in the receivers' order)
        for (size_t i = 0; i < counts.size(); ++i) lastCounts[s.refinement.carry.receivers[i]] = counts[i];
    }
}

}  // namespace
}  // namespace dao
