// dao-bench --roofline: see roofline.h.
#include "roofline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "clock.h"
#include "dao/prepared_scene.h"
#include "tool.h"
#include "roofline_direct_comp.h"
#include "roofline_shared_comp.h"

namespace dao::bench {

namespace {

nlohmann::json entry(double evaluations, double ms) {
    return {{"evaluations", evaluations}, {"ms", ms}, {"evals_per_s", ms > 0.0 ? evaluations / (ms * 1e-3) : 0.0}};
}

// Occlusion pass 1 of the frame: total evaluations of its receivers and the median pass time.
nlohmann::json occlusionRate(gpu::Context& context, const PreparedScene& s, OcclusionSettings settings, float time,
                             int frames) {
    settings.coarseReceivers = false;
    settings.passes = 1;
    Renderer renderer(context, s, 32, 32);
    FrameInputs in;
    in.palette = s.paletteAt(time);
    in.morphWeights = s.morphWeightsAt(time);
    in.occlusion = settings;
    std::vector<double> ms;
    for (int f = 0; f < frames; ++f) {
        renderer.render(in, Timing::Isolated);
        for (const auto& p : renderer.passTimes())
            if (p.name == "occlusion1") ms.push_back(p.milliseconds);
    }
    renderer.checkWalksComplete();
    double evaluations = 0.0;
    for (uint32_t e : renderer.evaluations()) evaluations += e;
    return entry(evaluations, median(ms));
}

// One minimal kernel: sums per receiver and the median time of its own submission.
std::vector<float> runKernel(gpu::Context& context, const uint32_t* spirv, size_t bytes, const gpu::Buffer& disks,
                             gpu::Buffer& sums, shader::RooflinePush push, int frames, double& ms) {
    gpu::ComputePipeline pipeline(context, spirv, bytes, DAO_ROOFLINE_BINDINGS, sizeof(shader::RooflinePush));
    const VkDescriptorSet set = pipeline.makeSet({{DAO_ROOFLINE_DISKS, &disks}, {DAO_ROOFLINE_SUMS, &sums}});
    std::vector<double> times;
    for (int f = 0; f < frames; ++f) {
        const auto t0 = Clock::now();
        context.submitAndWait([&](VkCommandBuffer cmd) {
            pipeline.dispatch(cmd, set, &push, push.receiverCount);
            gpu::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                               VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_HOST_BIT,
                               VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_HOST_READ_BIT);
        });
        times.push_back(msSince(t0));
    }
    ms = median(times);
    std::vector<float> out(push.receiverCount);
    sums.download(out.data(), out.size() * sizeof(float));
    return out;
}

}  // namespace

nlohmann::json roofline(gpu::Context& context, const PreparedScene& s, const OcclusionSettings& settings, float time,
                        int frames) {
    frames = std::max(1, frames);
    // The frame's disks, as the GPU computed them.
    std::vector<shader::Disk> disks;
    {
        Renderer renderer(context, s, 32, 32);
        FrameInputs in;
        in.palette = s.paletteAt(time);
        in.morphWeights = s.morphWeightsAt(time);
        in.occlusion = settings;
        in.occlusion.darkThreshold = 0.0f;  // (only the disks are read: no darkness to take)
        renderer.render(in, Timing::Isolated);
        disks = renderer.disks();
    }
    nlohmann::json out;
    out["disks"] = disks.size();
    out["walk"] = occlusionRate(context, s, settings, time, frames);
    if (disks.size() <= kRooflineBruteMax) {
        OcclusionSettings brute = settings;
        brute.brute = true;
        out["brute"] = occlusionRate(context, s, brute, time, 1);
    }

    shader::RooflinePush push{};
    push.receiverCount = static_cast<uint32_t>(disks.size());
    push.emitterCount = std::min<uint32_t>(push.receiverCount, kRooflineEmitterMax);
    const double evaluations = double(push.receiverCount) * double(push.emitterCount);
    gpu::Buffer diskBuffer = gpu::storageBuffer(context, disks.size() * sizeof(shader::Disk));
    diskBuffer.upload(disks);
    gpu::Buffer sums = gpu::storageBuffer(context, disks.size() * sizeof(float));
    double directMs = 0.0, sharedMs = 0.0;
    const std::vector<float> direct = runKernel(context, roofline_direct_comp_spv, sizeof(roofline_direct_comp_spv),
                                                diskBuffer, sums, push, frames, directMs);
    const std::vector<float> shared = runKernel(context, roofline_shared_comp_spv, sizeof(roofline_shared_comp_spv),
                                                diskBuffer, sums, push, frames, sharedMs);
    out["direct"] = entry(evaluations, directMs);
    out["shared"] = entry(evaluations, sharedMs);

    // The same sum in C++, 2 threads.
    std::vector<float> native(disks.size());
    const auto sumRange = [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) {
            const glm::vec3 p(disks[i].positionArea), n(disks[i].normal);
            float sum = 0.0f;
            for (uint32_t j = 0; j < push.emitterCount; ++j)
                sum += shader::emitterShadow(p, n, glm::vec3(disks[j].positionArea), glm::vec3(disks[j].normal),
                                             disks[j].positionArea.w, DAO_KERNEL_FORMFACTOR, DAO_FACING_BACK)
                           .w;
            native[i] = sum;
        }
    };
    const auto t0 = Clock::now();
    std::thread helper(sumRange, size_t(0), disks.size() / 2);
    sumRange(disks.size() / 2, disks.size());
    helper.join();
    out["native"] = entry(evaluations, msSince(t0));
    out["native"]["threads"] = 2;
    double worst = 0.0, meanShadow = 0.0;
    for (size_t i = 0; i < disks.size(); ++i) {
        meanShadow += native[i] / double(disks.size());
        const double scale = std::max(1e-3, double(std::abs(native[i])));
        worst = std::max({worst, std::abs(double(direct[i]) - native[i]) / scale,
                          std::abs(double(shared[i]) - native[i]) / scale});
    }
    out["max_relative_difference"] = worst;
    out["mean_shadow"] = meanShadow;  // of the native sums: what the kernels compute is not nothing
    out["emitters"] = push.emitterCount;

    std::printf("\nroofline: %zu disks, emitter evaluations per second\n", disks.size());
    for (const char* k : {"walk", "brute", "direct", "shared", "native"}) {
        if (!out.contains(k)) continue;
        std::printf("  %-7s %10.1f M/s  (%.0f evaluations in %.1f ms)\n", k, out[k]["evals_per_s"].get<double>() * 1e-6,
                    out[k]["evaluations"].get<double>(), out[k]["ms"].get<double>());
    }
    std::printf("  kernels against native: max relative difference %.2g\n", worst);
    return out;
}

}  // namespace dao::bench
