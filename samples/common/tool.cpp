// The command-line tools' shared plumbing (tool.h).
#include "tool.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "dao/error.h"
#include "dao/passes.h"

namespace dao::tool {

namespace {
bool progressOpen = false;
}

void progress(const std::string& line) {
    std::fprintf(stderr, "\r%s", line.c_str());
    std::fflush(stderr);
    progressOpen = true;
}

void endProgress() {
    if (progressOpen) std::fputc('\n', stderr);
    progressOpen = false;
}

int run(const std::function<int()>& body, const std::function<void()>& cleanup) {
    auto fail = [&](const std::string& what, int code) {
        endProgress();
        if (cleanup) cleanup();
        std::fprintf(stderr, "error: %s\n", what.c_str());
        return code;
    };
    try {
        return body();
    } catch (const ExternalFileError& e) {
        return fail(std::string(e.what()) + " (--allow-external-files reads it)", kBadInput);
    } catch (const InputError& e) {
        return fail(e.what(), kBadInput);
    } catch (const DeviceError& e) {
        return fail(e.what(), kNoDevice);
    } catch (const std::bad_alloc&) {
        return fail("out of memory", kBadInput);
    } catch (const std::exception& e) {
        return fail(e.what(), kBadInput);
    }
}

void parseSize(const std::string& text, uint32_t& width, uint32_t& height) {
    unsigned w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%u%c%u%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 1 ||
        h < 1 || w > 16384 || h > 16384)
        throw InputError("--size " + text + ": expected WxH with 1 <= W, H <= 16384, e.g. 640x480");
    width = w;
    height = h;
}

Timing chooseTiming(const gpu::Context& context, const std::string& mode) {
    const bool timestamps = gpu::Timestamps::available(context);
    if (mode == "timestamps" && !timestamps)
        throw InputError("--timing timestamps: " + context.deviceName() +
                         " cannot time work on its queue (no timestamps); use --timing isolated");
    if (mode == "timestamps") return Timing::GpuTimestamps;
    if (mode == "isolated") return Timing::Isolated;
    if (mode != "auto") throw InputError("--timing " + mode + ": expected auto, timestamps or isolated");
    // auto: CPU devices' timestamps miss compute work (lavapipe), and some devices have none.
    return context.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU || !timestamps ? Timing::Isolated
                                                                                        : Timing::GpuTimestamps;
}

Kernel parseKernel(const std::string& name) {
    if (name == "formfactor") return Kernel::FormFactor;
    if (name == "bunnell") return Kernel::Bunnell;
    throw InputError("--kernel " + name + ": expected formfactor or bunnell");
}

Facing parseFacing(const std::string& name) {
    if (name == "front") return Facing::Front;
    if (name == "back") return Facing::Back;
    if (name == "both") return Facing::Both;
    if (name == "auto") return Facing::Auto;
    throw InputError("--facing " + name + ": expected auto, back, front or both");
}

Walk parseWalk(const std::string& name) {
    if (name == "auto") return Walk::Auto;
    if (name == "receiver") return Walk::Receiver;
    if (name == "subgroup") return Walk::Subgroup;
    throw InputError("--walk " + name + ": expected auto, receiver or subgroup");
}

Coverage parseCoverage(const std::string& name) {
    if (name == "auto") return Coverage::Auto;
    if (name == "bins") return Coverage::Bins;
    if (name == "cells") return Coverage::Cells;
    throw InputError("--coverage " + name + ": expected auto, bins or cells");
}

ClusterNormals parseClusterNormals(const std::string& name) {
    if (name == "mean") return ClusterNormals::Mean;
    if (name == "limit") return ClusterNormals::Limit;
    if (name == "shadow") return ClusterNormals::Shadow;
    throw InputError("--cluster-normals " + name + ": expected mean, limit or shadow");
}

const char* coverageModeName(Coverage c) {
    return c == Coverage::Auto ? "auto" : c == Coverage::Bins ? "bins" : "cells";
}

const char* clusterNormalsName(ClusterNormals c) {
    return c == ClusterNormals::Mean ? "mean" : c == ClusterNormals::Limit ? "limit" : "shadow";
}

const char* const kClusterNormalsHelp =
    "what a cluster's leaf normals say in the walk: mean (the cluster is its disk, with their mean normal) | limit "
    "(their spread, kept by the refit, says how edge-on the cluster is in its limit) | shadow (and how much of it "
    "faces the receiver, in its shadow)";

const char* const kCoverageHelp =
    "how the shadow is clamped over the hemisphere (with --bins 1): cells (60 coverage cells: parts pushed into "
    "other parts stop counting twice, and small shadows move smoothly with --cell-footprint) | bins (16 direction "
    "bins: cheaper, and they pop more in motion) | auto (cells on layered models, with at least 1 % of their disks "
    "buried inside another closed body, bins elsewhere)";

const char* const kCellFootprintHelp =
    "with the coverage cells: the least side of a shadow's footprint, in the units of the unit disk that the cells "
    "tile (a cell is 0.25 across); 0.25 lets a small shadow move from cell to cell smoothly, 0 puts it in one cell; "
    "auto: 0.25 on models of one layer, 0 on layered ones, where a spread shadow is clamped less by the layers";

const char* const kWalkHelp =
    "the GPU walk's form, with the same results: receiver (each invocation walks on its own) | subgroup (the "
    "subgroup walks its receivers' walks in lockstep, sharing node loads) | auto (receiver on CPU devices such as "
    "lavapipe, subgroup on GPUs)";

const char* const kHorizonScaleHelp =
    "a cluster low over the receiver's horizon stands in for its subtree from closer: tau * area is scaled by the "
    "elevation of the cluster's bounding sphere top, (n . d + r) / |d|, clamped to [scale, 1] (1 = off)";

const char* const kEdgeScaleHelp =
    "a cluster seen edge-on stands in for its subtree from closer: tau * area is also scaled by |m . d| / |d| + "
    "scale, at most 1 (m: the cluster's mean normal; 1 = off)";

void checkClusterScales(float horizonScale, float edgeScale) {
    if (!(horizonScale >= 0.0f && horizonScale <= 1.0f)) throw InputError("--horizon-scale must be in [0, 1]");
    if (!(edgeScale >= 0.0f && edgeScale <= 1.0f)) throw InputError("--edge-scale must be in [0, 1]");
}

void checkDarkThreshold(float threshold, float from, float to) {
    if (!(threshold >= 0.0f && threshold < 1e6f)) throw InputError("--dark-threshold must be 0 (off) or a number > 0 below 1e6");
    if (!(from >= 0.0f && to <= 1.0f && from <= to)) throw InputError("--dark-from and --dark-to must lie in [0, 1], from <= to");
}

void checkHierarchy(const HierarchySettings& h) {
    if (h.childrenPerCluster < 2 || h.childrenPerCluster > 256) throw InputError("--cluster-size must be in [2, 256]");
    if (!(h.normalThreshold >= -1.0f && h.normalThreshold <= 1.0f)) throw InputError("--normal-threshold must be in [-1, 1]");
}

Method parseMethod(const std::string& name) {
    if (name == "disks") return Method::Disks;
    if (name == "depthmaps") return Method::DepthMaps;
    throw InputError("--method " + name + ": expected disks or depthmaps");
}

void checkDepthMaps(uint32_t directions, uint32_t resolution) {
    if (directions < 1 || directions > kMaxDepthMapDirections)
        throw InputError("--directions must be in [1, " + std::to_string(kMaxDepthMapDirections) + "]");
    if (resolution < 16 || resolution > DepthMapPass::kMaxResolution)
        throw InputError("--depth-resolution must be in [16, " + std::to_string(DepthMapPass::kMaxResolution) + "]");
}

namespace {

/// "auto" gives `automatic`; otherwise a plain decimal number in [low, high], or InputError
/// naming `option` and `expected`.
float parseAutoOrNumber(const std::string& text, float automatic, const char* option, float low, float high,
                        const char* expected) {
    if (text == "auto") return automatic;
    size_t used = 0;
    float value = -1.0f;
    if (!text.empty() && (std::isdigit(static_cast<unsigned char>(text[0])) || text[0] == '.')) {
        try {
            value = std::stof(text, &used);
        } catch (const std::exception&) {
            used = 0;
        }
    }
    if (used == 0 || used != text.size() || !std::isfinite(value) || value < low || value > high)
        throw InputError(std::string(option) + " " + text + ": expected " + expected);
    return value;
}

}  // namespace

float parseCoarseTolerance(const std::string& text) {
    return parseAutoOrNumber(text, kCoarseToleranceAuto, "--coarse-tolerance", 0.0f, INFINITY, "auto or a number >= 0");
}

float parseCellFootprint(const std::string& text) {
    return parseAutoOrNumber(text, kCellFootprintAuto, "--cell-footprint", 0.0f, 2.0f, "auto or a number in [0, 2]");
}

const char* const kCoarseToleranceHelp =
    "coarse receivers: a carried vertex whose parents' accessibility changes or bends by about this much is "
    "computed directly (auto: 0.15, and 0.3 where the receivers are a subdivided level of 4096 vertices or more, whose carry is twice as accurate)";

Receivers parseReceivers(const std::string& name) {
    if (name == "coarse") return Receivers::Coarse;
    if (name == "fine") return Receivers::Fine;
    if (name == "auto") return Receivers::Auto;
    throw InputError("--receivers " + name + ": expected auto, fine or coarse");
}

}  // namespace dao::tool
