// dao-render: offscreen renders of a glTF model (or a built-in animated sample) to PNG, with
// dynamic ambient occlusion, optional PLY export of the refined posed mesh, a ray-traced accuracy
// check and a JSON report. See README.md for the contract.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/gpu.h"
#include "dao/io.h"
#include "dao/reference.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "command_line.h"

namespace fs = std::filesystem;
using namespace dao;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
    std::string model, scene, anim, out, ply, json, device, size = "640x480", mode = "shaded";
    std::string kernel = "formfactor", facing = "auto", receivers = "auto", method = "disks", coarseTolerance = "auto";
    std::string cellFootprint = "auto";
    std::string walk = "auto", coverage = tool::coverageModeName(OcclusionSettings{}.coverage), clusterNormals = tool::clusterNormalsName(OcclusionSettings{}.clusterNormals);
    float time = -1.0f, fps = 24.0f;
    int frames = 0, subdiv = 1;
    OcclusionSettings occlusion;
    HierarchySettings hierarchy;
    uint32_t clusterLevel = 2, referenceRays = 0, textures = 1;
    bool ground = false, validate = false, listDevices = false, isolate = false, timeGiven = false, allowExternalFiles = false;
    std::string timing = "auto";
};

uint32_t modeOf(const std::string& m) {
    static const std::map<std::string, uint32_t> modes = {{"shaded", DAO_MODE_SHADED}, {"ao", DAO_MODE_AO},
                                                          {"bent", DAO_MODE_BENT}, {"clusters", DAO_MODE_CLUSTERS},
                                                          {"normals", DAO_MODE_NORMALS}, {"albedo", DAO_MODE_ALBEDO}};
    auto it = modes.find(m);
    if (it == modes.end()) throw InputError("--mode " + m + ": expected shaded, ao, bent, clusters, normals or albedo");
    return it->second;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void writeJson(const std::string& path, const nlohmann::json& report) {
    writeTextFile(path, "JSON report", report.dump(2) + "\n");
}

// Creates the folders of `dir` that do not exist yet, remembering them (outermost first) so a
// failed run can remove them again.
void createDirectories(const fs::path& dir, std::vector<std::string>& created) {
    if (dir.empty() || fs::exists(dir)) return;
    createDirectories(dir.parent_path(), created);
    std::error_code ec;
    if (!fs::create_directory(dir, ec) && !fs::is_directory(dir))
        throw InputError(dir.string() + ": cannot create the folder (" + ec.message() + ")");
    created.push_back(dir.string());
}

int render(Options o, std::vector<std::string>& written, std::vector<std::string>& folders) {
    uint32_t width = 0, height = 0;
    tool::parseSize(o.size, width, height);
    const uint32_t mode = modeOf(o.mode);
    o.occlusion.kernel = tool::parseKernel(o.kernel);
    o.occlusion.facing = tool::parseFacing(o.facing);
    o.occlusion.method = tool::parseMethod(o.method);
    o.occlusion.walk = tool::parseWalk(o.walk);
    o.occlusion.coverage = tool::parseCoverage(o.coverage);
    o.occlusion.clusterNormals = tool::parseClusterNormals(o.clusterNormals);
    tool::checkDepthMaps(o.occlusion.directions, o.occlusion.depthMapResolution);
    const Receivers receivers = tool::parseReceivers(o.receivers);
    o.occlusion.coarseTolerance = tool::parseCoarseTolerance(o.coarseTolerance);
    if (o.frames < 0) throw InputError("--frames must be >= 0");
    if (o.frames > 0 && !(o.fps >= 1e-3f && o.fps <= 1e4f)) throw InputError("--fps must be in [0.001, 10000]");
    if (o.frames > 100000) throw InputError("--frames must be at most 100000");
    if (o.timeGiven && !(o.time >= 0.0f && o.time < 1e7f)) throw InputError("--time must be in [0, 1e7) seconds");
    tool::checkHierarchy(o.hierarchy);
    if (!(o.occlusion.nearField >= 0.0f && o.occlusion.nearField < 1e6f)) throw InputError("--near-field must be >= 0");
    if (!(o.occlusion.threshold > 0.0f)) throw InputError("--threshold must be > 0");
    tool::checkClusterScales(o.occlusion.horizonScale, o.occlusion.edgeScale);
    tool::checkDarkThreshold(o.occlusion.darkThreshold, o.occlusion.darkFrom, o.occlusion.darkTo);
    o.occlusion.cellFootprint = tool::parseCellFootprint(o.cellFootprint);
    if (!(o.occlusion.lodBand >= 0.0f && o.occlusion.lodBand < 1.0f)) throw InputError("--lod-band must be in [0, 1)");
    if (!(o.occlusion.blend >= 0.0f && o.occlusion.blend <= 1.0f)) throw InputError("--blend must be in [0, 1]");
    if (!o.model.empty() && !o.scene.empty()) throw InputError("give a MODEL or --scene, not both");

    SceneOptions so;
    so.subdiv = o.subdiv;
    so.animation = o.anim;
    so.hierarchy = o.hierarchy;
    so.ground = o.ground;
    const PreparedScene prepared(o.model.empty() ? builtinScene(o.scene.empty() ? builtinSceneNames().front() : o.scene)
                                                 : loadGltf(o.model, LoadOptions{o.allowExternalFiles}),
                                 so);
    const Scene& scene = prepared.scene;
    const Cage& cage = prepared.cage;
    const Refinement& refinement = prepared.refinement;
    const Hierarchy& hierarchy = prepared.hierarchy;
    const int animation = prepared.animation;
    o.occlusion.coarseReceivers = coarseReceiversFor(receivers, refinement);

    // Frame times: one frame at --time (default: the clip's start), or --frames at --fps.
    const float start = prepared.start();
    std::vector<float> times;
    if (o.frames > 0)
        for (int i = 0; i < o.frames; ++i) times.push_back(start + float(i) / o.fps);
    else
        times.push_back(o.timeGiven ? o.time : start);
    const bool sequence = o.frames > 0;
    const std::string out = !o.out.empty() ? o.out : (sequence ? "out" : "out/frame.png");

    gpu::ContextOptions co;
    co.device = o.device;
    co.validate = o.validate;
    gpu::Context context(co);
    const Timing timing = tool::chooseTiming(context, o.isolate ? "isolated" : o.timing);
    Renderer renderer(context, prepared, width, height);

    std::map<std::string, std::vector<double>> passMs;
    std::vector<std::vector<uint8_t>> frames;
    const uint32_t columns = static_cast<uint32_t>(std::ceil(std::sqrt(double(times.size()))));
    const uint32_t thumbFactor = std::max(1u, (columns * width + 4095) / 4096);
    const uint32_t thumbWidth = std::max(1u, width / thumbFactor), thumbHeight = std::max(1u, height / thumbFactor);
    nlohmann::json report;
    createDirectories(sequence ? fs::path(out) : fs::path(out).parent_path(), folders);
    if (!o.ply.empty()) createDirectories(fs::path(o.ply).parent_path(), folders);
    if (!o.json.empty()) createDirectories(fs::path(o.json).parent_path(), folders);
    for (size_t i = 0; i < times.size(); ++i) {
        FrameInputs in = prepared.frameAt(times[i], float(width) / float(height));
        in.mode = mode;
        in.textures = o.textures != 0;
        in.occlusion = o.occlusion;
        in.clusterLevel = o.clusterLevel;
        const auto t0 = Clock::now();
        renderer.render(in, timing);
        renderer.checkWalksComplete();
        passMs["wall"].push_back(msSince(t0));
        double frameMs = 0.0;
        for (const auto& s : renderer.passTimes()) {
            passMs[s.name].push_back(s.milliseconds);
            frameMs += s.milliseconds;
        }
        passMs["frame"].push_back(frameMs);
        std::vector<uint8_t> pixels = renderer.pixels();
        std::string path = out;
        if (sequence) {
            char name[32];
            std::snprintf(name, sizeof name, "frame_%04zu.png", i);
            path = (fs::path(out) / name).string();
            tool::progress("frame " + std::to_string(i + 1) + "/" + std::to_string(times.size()));
        }
        writePng(path, width, height, pixels);
        written.push_back(path);
        if (sequence) {
            // Thumbnails for the contact sheet, small enough that the sheet stays within 4096 px wide.
            uint32_t tw = 0, th = 0;
            frames.push_back(downscaleImage(pixels, width, height, thumbFactor, tw, th));
        }
        if (i > 0) continue;
        const std::vector<uint32_t> evaluations = renderer.evaluations();
        double evaluationSum = 0.0;
        for (uint32_t c : evaluations) evaluationSum += c;
        report["evaluations_per_receiver"] =
            evaluations.empty() || o.occlusion.method != Method::Disks ? 0.0 : evaluationSum / double(evaluations.size());
        if (o.ply.empty() && o.referenceRays == 0) continue;

        // The first frame's mesh: PLY export and the ray-traced accuracy check.
        PlyMesh mesh;
        for (const glm::vec4& p : renderer.refinedPositions()) mesh.positions.emplace_back(p);
        for (const shader::Disk& d : renderer.disks()) mesh.normals.emplace_back(d.normal);
        for (const shader::Occlusion& a : renderer.occlusion()) {
            mesh.accessibility.push_back(a.bentAccessibility.w);
            mesh.bentNormals.emplace_back(a.bentAccessibility);
        }
        mesh.faces = refinement.faces;
        if (!o.ply.empty()) {
            writePly(o.ply, mesh);
            written.push_back(o.ply);
        }
        if (o.referenceRays > 0) {
            ReferenceOptions ro;
            ro.rays = o.referenceRays;
            ro.progress = [](float f) { tool::progress("reference " + std::to_string(int(100.0f * f)) + "%"); };
            std::vector<glm::vec3> bent;
            ro.bent = &bent;
            const auto t0 = Clock::now();
            const std::vector<float> truth = rayTracedAccessibility(mesh.positions, mesh.normals, refinement.triangles, ro);
            tool::endProgress();
            const double referenceSeconds = msSince(t0) / 1000.0;
            if (o.occlusion.indirect == 1) {
                const auto t1 = Clock::now();  // one bounce ray traced, lit with the reference's own visibility
                std::vector<glm::vec3> albedo;
                for (const glm::vec4& a : vertexAlbedo(cage, refinement)) albedo.emplace_back(a);
                IndirectReferenceOptions io;
                io.rays = o.referenceRays;
                io.progress = [](float f) { tool::progress("indirect reference " + std::to_string(int(100.0f * f)) + "%"); };
                const std::vector<glm::vec3> bounce =
                    rayTracedIndirect(mesh.positions, mesh.normals, refinement.triangles, albedo, truth, bent, io);
                tool::endProgress();
                const IndirectError ie = compareIndirect(renderer.indirect(), bounce);
                report["indirect_reference"] = {{"rays", o.referenceRays},
                                                {"mae", {ie.mae.r, ie.mae.g, ie.mae.b}},
                                                {"bias", {ie.bias.r, ie.bias.g, ie.bias.b}},
                                                {"largest", ie.largest},
                                                {"seconds", msSince(t1) / 1000.0}};
                std::printf("indirect light against a %u-ray traced bounce: MAE r %.4f g %.4f b %.4f (%.1f%%, %.1f%%, %.1f%% of "
                            "the largest, %.3f)\n",
                            o.referenceRays, ie.mae.r, ie.mae.g, ie.mae.b, 100.0f * ie.mae.r / std::max(ie.largest, 1e-9f),
                            100.0f * ie.mae.g / std::max(ie.largest, 1e-9f), 100.0f * ie.mae.b / std::max(ie.largest, 1e-9f),
                            ie.largest);
            }
            const AccessibilityError e = compareAccessibility(mesh.accessibility, truth);
            report["reference"] = {{"rays", o.referenceRays}, {"mae", e.mae}, {"p95", e.p95}, {"bias", e.bias},
                                   {"max", e.max}, {"vertices", e.count}, {"seconds", referenceSeconds}};
            std::printf("accuracy against %u-ray reference: MAE %.4f  p95 %.4f  bias %+.4f  max %.3f\n",
                        o.referenceRays, e.mae, e.p95, e.bias, e.max);
        }
    }
    // The clip's darkness for --dark-threshold, taken once before the first frame (in its wall time).
    if (renderer.darknessCalibrated()) report["darkness_ms"] = renderer.darknessMs();
    if (sequence) {
        tool::endProgress();
        uint32_t sw = 0, sh = 0;
        const std::vector<uint8_t> sheet = tileImages(frames, thumbWidth, thumbHeight, columns, sw, sh);
        const std::string sheetPath = (fs::path(out) / "contact_sheet.png").string();
        writePng(sheetPath, sw, sh, sheet);
        written.push_back(sheetPath);
    }

    if (o.validate && context.validationMessageCount() > 0) {
        std::fprintf(stderr, "error: %u Vulkan validation message(s) reported\n", context.validationMessageCount());
        return tool::kValidation;
    }

    report["device"] = context.deviceName();
    report["model"] = o.model.empty() ? "builtin:" + (o.scene.empty() ? builtinSceneNames().front() : o.scene) : o.model;
    report["animation"] = animation >= 0 ? scene.animations[animation].name : "";
    report["times"] = times;
    report["subdiv"] = o.subdiv;
    report["cage_vertices"] = cage.vertices.size();
    report["refined_vertices"] = refinement.vertexCount();
    report["disks"] = hierarchy.leafCount();
    report["nodes"] = hierarchy.nodes.size();
    report["hierarchy"] = {{"levels", hierarchy.levels.size()}, {"build_ms", prepared.hierarchyMs},
                           {"k", o.hierarchy.childrenPerCluster}, {"normal_threshold", o.hierarchy.normalThreshold},
                           {"drop_buried", o.hierarchy.dropBuriedEmitters}, {"buried_disks", hierarchy.buriedLeaves}};
    report["method"] = o.method;
    report["indirect"] = o.occlusion.indirect;
    if (o.occlusion.method == Method::DepthMaps)
        report["depth_maps"] = {{"directions", o.occlusion.directions}, {"resolution", o.occlusion.depthMapResolution}};
    report["occlusion"] = {{"kernel", o.kernel}, {"facing", o.facing}, {"threshold", o.occlusion.threshold},
                           {"horizon_scale", o.occlusion.horizonScale}, {"edge_scale", o.occlusion.edgeScale},
                           {"dark_threshold", o.occlusion.darkThreshold}, {"dark_ramp", {o.occlusion.darkFrom, o.occlusion.darkTo}},
                           {"passes", o.occlusion.passes}, {"blend", o.occlusion.blend}, {"brute", o.occlusion.brute},
                           {"near_field", o.occlusion.nearField}, {"bins", o.occlusion.directional},
                           {"coverage", coverageName(o.occlusion, hierarchy.layered())},
                           {"cluster_normals", tool::clusterNormalsName(o.occlusion.clusterNormals)},
                           {"cell_footprint", cellFootprintFor(o.occlusion, hierarchy.layered())},
                           {"receivers", o.occlusion.coarseReceivers ? "coarse" : "fine"},
                           {"coarse_tolerance", carryTolerance(o.occlusion, refinement.level, refinement.carry.receivers.size())}, {"lod_band", o.occlusion.lodBand},
                           {"horizon_cull", o.occlusion.horizonCull}, {"walk", walkName(context, o.occlusion.walk)}};
    report["timing"] = timing == Timing::Isolated ? "isolated" : "timestamps";
    report["faces"] = refinement.faces.size();
    report["triangles"] = refinement.triangles.size() / 3;
    report["validation_messages"] = context.validationMessageCount();
    for (const auto& [name, ms] : passMs) report["passes_ms"][name] = {{"median", median(ms)}};
    report["outputs"] = written;
    if (!o.json.empty()) {
        writeJson(o.json, report);
        written.push_back(o.json);
    }
    std::printf("%s: %zu frame(s), %u cage -> %u refined vertices (subdiv %d), %zu nodes in %zu levels, on %s\n",
                report["model"].get<std::string>().c_str(), times.size(), unsigned(cage.vertices.size()),
                refinement.vertexCount(), o.subdiv, hierarchy.nodes.size(), hierarchy.levels.size(),
                context.deviceName().c_str());
    for (const char* name : {"skin", "refine", "disks", "refit", "occlusion1", "occlusion2", "depthmaps", "indirect1",
                             "indirect2", "shade", "frame", "wall"})
        if (passMs.count(name)) std::printf("  %-10s %9.3f ms (median)\n", name, median(passMs[name]));
    std::printf("wrote %s%s\n", sequence ? (out + "/").c_str() : out.c_str(),
                sequence ? " (frames and contact_sheet.png)" : "");
    return tool::kOk;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"dao-render: offscreen renders of animated glTF models with dynamic ambient occlusion\n"
                 "(GPU skinning, OpenSubdiv refinement, disk hierarchy, two occlusion passes).\n"
                 "Without MODEL it renders a built-in animated sample."};
    app.add_option("model", o.model, "glTF 2.0 model (.gltf or .glb); none = a built-in scene");
    app.add_option("--scene", o.scene, "built-in scene: tube (default), sphere-plane, merged-sphere-plane, open-tube, ball-bowl, hand, bleeding");
    app.add_option("--time", o.time, "render one frame at this time in seconds (default: clip start)");
    app.add_option("--frames", o.frames, "render a sequence of N frames into the --out folder");
    app.add_option("--fps", o.fps, "frames per second of the sequence")->capture_default_str();
    app.add_option("--anim", o.anim, "animation by name or index (default: the first)");
    app.add_option("--subdiv", o.subdiv, "OpenSubdiv refinement level, 0 = the cage itself")->capture_default_str();
    app.add_option("--mode", o.mode, "shading: shaded | ao | bent | clusters | normals | albedo (base colour, unlit)")->capture_default_str();
    app.add_option("--textures", o.textures, "draw the base colour textures (0: factor and vertex colours only)")
        ->capture_default_str()->check(CLI::Range(0, 1));
    app.add_option("--cluster-level", o.clusterLevel, "hierarchy level coloured by --mode clusters")->capture_default_str();
    app.add_option("--method", o.method,
                   "disks (dao) | depthmaps (the outside-in baseline: depth maps from --directions directions, "
                   "each vertex looked up in every map; the disk settings below do not apply)")
        ->capture_default_str();
    app.add_option("--directions", o.occlusion.directions, "depth maps per frame (--method depthmaps)")->capture_default_str();
    app.add_option("--depth-resolution", o.occlusion.depthMapResolution, "texels along a side of each depth map")
        ->capture_default_str();
    app.add_option("--indirect", o.occlusion.indirect,
                   "bounces of indirect light (0, 1 or 2): each disk reflects the light that reaches it, times its base "
                   "colour, and a gather over the disk hierarchy brings it to every vertex (colour bleeding)")
        ->capture_default_str()
        ->check(CLI::Range(0, 2));
    app.add_option("--passes", o.occlusion.passes, "occlusion passes, 1 or 2")->capture_default_str()->check(CLI::Range(1, 2));
    app.add_option("--kernel", o.kernel, "emitter kernel: formfactor | bunnell")->capture_default_str();
    app.add_option("--facing", o.facing, "which emitter face casts shadow: auto (back on closed surfaces, both on open sheets) | back | front | both")
        ->capture_default_str();
    app.add_option("--threshold", o.occlusion.threshold, "tau: a cluster with d^2 > tau * area stands in for its subtree")
        ->capture_default_str();
    app.add_option("--horizon-scale", o.occlusion.horizonScale, tool::kHorizonScaleHelp)->capture_default_str();
    app.add_option("--edge-scale", o.occlusion.edgeScale, tool::kEdgeScaleHelp)->capture_default_str();
    tool::addDarkThresholdOptions(app, o.occlusion.darkThreshold, o.occlusion.darkFrom, o.occlusion.darkTo);
    app.add_option("--blend", o.occlusion.blend, "final = blend * pass2 + (1 - blend) * pass1")->capture_default_str();
    app.add_flag("--brute", o.occlusion.brute, "every disk against every disk (no hierarchy)");
    app.add_option("--near-field", o.occlusion.nearField,
                   "leaves with d^2 < K * area cast through their exact faces (0 = disks only)")
        ->capture_default_str();
    app.add_option("--lod-band", o.occlusion.lodBand,
                   "smooth level of detail: blend cluster/children and disk/faces across d^2 within +-band of the "
                   "limit (0 = hard switches)")
        ->capture_default_str();
    app.add_option("--receivers", o.receivers,
                   "fine: every refined vertex receives; coarse: the vertices of subdiv level - 1 receive, the others "
                   "take the mean of the parents they lie between or, where those differ, receive too; auto: coarse from "
                   "subdiv 2, and at subdiv 1 from 4096 vertices")
        ->capture_default_str();
    app.add_option("--coarse-tolerance", o.coarseTolerance, tool::kCoarseToleranceHelp)->capture_default_str();
    app.add_option("--bins", o.occlusion.directional,
                   "1: clamp shadow per direction bin or coverage cell (fixes layered occluders), 0: plain sum")
        ->capture_default_str();
    app.add_option("--coverage", o.coverage, tool::kCoverageHelp)->capture_default_str();
    app.add_option("--cluster-normals", o.clusterNormals, tool::kClusterNormalsHelp)->capture_default_str();
    app.add_option("--cell-footprint", o.cellFootprint, tool::kCellFootprintHelp)->capture_default_str();
    app.add_option("--horizon-cull", o.occlusion.horizonCull,
                   "1: the walk skips subtrees wholly below each receiver's horizon (same result, fewer evaluations); 0: walks them")
        ->capture_default_str();
    app.add_option("--walk", o.walk, tool::kWalkHelp)->capture_default_str();
    tool::addHierarchyOptions(app, o.hierarchy);
    app.add_option("--drop-buried", o.hierarchy.dropBuriedEmitters,
                   "1: disks inside another closed body cast nothing (they still receive); 0: every disk casts")
        ->capture_default_str();
    app.add_flag("--ground", o.ground, "add a ground plane under the model (contact shadows)");
    app.add_option("--size", o.size, "image size WxH")->capture_default_str();
    app.add_option("--out", o.out, "PNG file for one frame (default out/frame.png), folder for --frames (default out)");
    app.add_option("--export-ply", o.ply, "write the refined, posed, world-space mesh of the (first) frame as PLY");
    app.add_option("--reference-rays", o.referenceRays,
                   "also ray trace the accessibility (N rays per vertex) and report the error; with --indirect 1 also "
                   "one bounce of light (N rays per vertex, lit with the traced accessibility and a shadow ray)");
    app.add_option("--json", o.json, "write a machine-readable report");
    app.add_option("--device", o.device, "Vulkan device: index or name substring (default: discrete GPU, else lavapipe)");
    app.add_flag("--validate", o.validate, "Khronos validation + synchronization validation; any message fails (exit 4)");
    tool::addAllowExternalFiles(app, o.allowExternalFiles);
    app.add_flag("--list-devices", o.listDevices, "print the Vulkan devices and exit");
    app.add_option("--timing", o.timing,
                   "auto (each pass in its own submission on CPU devices, whose timestamps miss compute work; GPU "
                   "timestamps elsewhere) | timestamps | isolated")
        ->capture_default_str();
    app.add_flag("--isolate-passes", o.isolate,
                 "same as --timing isolated: each pass in its own submission, timed on the host");
    if (const std::optional<int> done = tool::parseCommandLine(app, argc, argv)) return *done;
    o.timeGiven = app.get_option("--time")->count() > 0;
    std::vector<std::string> written, folders;
    auto removeOutputs = [&] {
        for (const std::string& f : written) removeFile(f);
        for (auto it = folders.rbegin(); it != folders.rend(); ++it) {
            std::error_code ec;
            fs::remove(*it, ec);  // only removes a folder that is empty again
        }
    };
    return tool::run(
        [&] {
            if (o.listDevices) {
                const std::vector<std::string> names = gpu::listDevices();
                for (size_t i = 0; i < names.size(); ++i) std::printf("%zu: %s\n", i, names[i].c_str());
                return int(tool::kOk);
            }
            const int code = render(o, written, folders);
            if (code != tool::kOk) removeOutputs();
            return code;
        },
        removeOutputs);
}
