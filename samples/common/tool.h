// dao's command-line tools: what they share beyond parsing (command_line.h). The exit codes of the
// contract, error reporting as one "error: ..." line, the progress line, and the values of the
// options every tool has (--size, --timing, --kernel, --facing, --receivers), with messages
// that name the option. The engine knows none of these.
#pragma once

#include <functional>
#include <string>

#include "dao/gpu.h"
#include "dao/occlusion.h"
#include "dao/renderer.h"

namespace dao::tool {

enum ExitCode { kOk = 0, kBadInput = 1, kUsage = 2, kNoDevice = 3, kValidation = 4 };

/// Runs body() and maps exceptions to exit codes: InputError -> 1, DeviceError -> 3, anything else
/// -> 1, each printed as one line "error: <what>" on stderr (an ExternalFileError also names
/// --allow-external-files). `cleanup` runs on every failure (it removes partial outputs).
int run(const std::function<int()>& body, const std::function<void()>& cleanup = {});

/// Rewrites the terminal's progress line on stderr ("\rframe 3/24"); endProgress() ends it with a
/// newline. run() ends an open progress line before it prints an error, so "error:" starts a line.
void progress(const std::string& line);
void endProgress();

/// --timing: "timestamps", "isolated", or "auto" = isolated on CPU devices (lavapipe's timestamps
/// miss compute work, so only separate submissions give true pass times) and on devices without
/// timestamps, GPU timestamps elsewhere. Throws InputError on anything else.
Timing chooseTiming(const gpu::Context& context, const std::string& mode);

/// --size: "WxH" (e.g. 640x480). Throws InputError on anything else or sizes outside 1..16384.
void parseSize(const std::string& text, uint32_t& width, uint32_t& height);

Kernel parseKernel(const std::string& name);        ///< --kernel: "formfactor" | "bunnell"
Facing parseFacing(const std::string& name);        ///< --facing: "auto" | "back" | "front" | "both"
Receivers parseReceivers(const std::string& name);  ///< --receivers: "auto" | "fine" | "coarse"
Method parseMethod(const std::string& name);        ///< --method: "disks" | "depthmaps"
Walk parseWalk(const std::string& name);            ///< --walk: "auto" | "receiver" | "subgroup"
Coverage parseCoverage(const std::string& name);    ///< --coverage: "auto" | "bins" | "cells"
const char* coverageModeName(Coverage c);            ///< the name parseCoverage reads
/// The help text of --walk, the same in every tool.
extern const char* const kWalkHelp;
extern const char* const kCoverageHelp;
ClusterNormals parseClusterNormals(const std::string& name);  ///< --cluster-normals: "mean" | "limit" | "shadow"
const char* clusterNormalsName(ClusterNormals c);
extern const char* const kClusterNormalsHelp;
/// --cell-footprint (OcclusionSettings::cellFootprint): "auto" (kCellFootprintAuto: cellFootprintFor
/// picks it by the scene) or a number in [0, 2]; InputError otherwise.
float parseCellFootprint(const std::string& text);
extern const char* const kCellFootprintHelp;
/// The help texts of --horizon-scale and --edge-scale, the same in every tool.
extern const char* const kHorizonScaleHelp;
extern const char* const kEdgeScaleHelp;
/// Checks --horizon-scale and --edge-scale (OcclusionSettings::horizonScale, edgeScale): each in
/// [0, 1]. Throws InputError naming the flag.
void checkClusterScales(float horizonScale, float edgeScale);
/// --dark-threshold (0 = off, else > 0), --dark-from and --dark-to (in [0, 1], from <= to);
/// throws InputError.
void checkDarkThreshold(float threshold, float from, float to);
/// --cluster-size in [2, 256], --normal-threshold in [-1, 1]; throws InputError.
void checkHierarchy(const HierarchySettings& h);
/// --coarse-tolerance: "auto" (kCoarseToleranceAuto: carryTolerance picks it) or a number
/// >= 0. Throws InputError on anything else.
float parseCoarseTolerance(const std::string& text);
/// The help text of --coarse-tolerance, the same in every tool.
extern const char* const kCoarseToleranceHelp;
/// Checks --directions and --depth-resolution for Method::DepthMaps (InputError naming the flag).
void checkDepthMaps(uint32_t directions, uint32_t resolution);

}  // namespace dao::tool
