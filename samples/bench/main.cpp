// dao-bench: the timing harness. Per-pass times (median, min, max over frames after warm-up),
// whole-frame time, disk and node counts, emitter evaluations per receiver; the brute-force
// baseline in the same run; a sweep over sizes with a log-log SVG plot; Embree at equal error and
// the popping metric (versus.h). See docs/PERFORMANCE.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dao/error.h"
#include "dao/io.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "command_line.h"
#include "roofline.h"
#include "depth_maps.h"
#include "versus.h"

using namespace dao;

namespace {

const char* const kPasses[] = {"skin", "refine", "disks", "refit", "occlusion1", "occlusion2", "indirect1", "indirect2", "shade"};

struct Options {
    std::string model, scene, device, json, plot, timing = "auto", kernel = "formfactor", facing = "auto", receivers = "auto";
    std::string method = "disks";
    std::vector<uint32_t> directions = {32, 128, 512, 2048};
    uint32_t depthResolution = OcclusionSettings{}.depthMapResolution;
    int subdiv = 2, frames = 10, warmup = 3, passes = 1, popping = 0, rounds = 1;
    uint32_t indirect = 0;
    float threshold = OcclusionSettings{}.threshold, nearField = OcclusionSettings{}.nearField, time = 1.0f, dt = 1.0f / 60.0f;
    float lodBand = OcclusionSettings{}.lodBand, horizonScale = OcclusionSettings{}.horizonScale;
    float edgeScale = OcclusionSettings{}.edgeScale;
    std::string cellFootprint = "auto";
    float darkThreshold = OcclusionSettings{}.darkThreshold, darkFrom = OcclusionSettings{}.darkFrom, darkTo = OcclusionSettings{}.darkTo;
    std::string coarseTolerance = "auto", walk = "auto", coverage = tool::coverageModeName(OcclusionSettings{}.coverage), clusterNormals = tool::clusterNormalsName(OcclusionSettings{}.clusterNormals);
    bool bins = OcclusionSettings{}.directional;
    bool horizonCull = OcclusionSettings{}.horizonCull;
    bool brute = false, sweep = false, validate = false, versusRays = false, roofline = false, allowExternalFiles = false;
    uint32_t sweepMax = 250000, bruteMax = 15000;
    HierarchySettings hierarchy;
};

struct Stats {
    double median = 0, min = 0, max = 0;
};

Stats statsOf(std::vector<double> v) {
    Stats s;
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    s.min = v.front();
    s.max = v.back();
    s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    return s;
}

// One measured configuration.
nlohmann::json measure(gpu::Context& context, const PreparedScene& prepared, const std::string& name, Options o,
                       bool brute, Timing timing) {
    const Refinement& refinement = prepared.refinement;
    const Hierarchy& hierarchy = prepared.hierarchy;
    const int subdiv = refinement.level;
    if (o.sweep && refinement.vertexCount() > 100000) {  // big sweep points: one frame, no warm-up
        o.frames = 1;
        o.warmup = 0;
    }
    Renderer renderer(context, prepared, 320, 240);
    FrameInputs in = prepared.frameAt(prepared.start(), 320.0f / 240.0f);
    in.occlusion.brute = brute;
    in.occlusion.passes = o.passes;
    in.occlusion.kernel = tool::parseKernel(o.kernel);
    in.occlusion.facing = tool::parseFacing(o.facing);
    in.occlusion.threshold = o.threshold;
    in.occlusion.horizonScale = o.horizonScale;
    in.occlusion.edgeScale = o.edgeScale;
    in.occlusion.darkThreshold = o.darkThreshold;
    in.occlusion.darkFrom = o.darkFrom;
    in.occlusion.darkTo = o.darkTo;
    in.occlusion.cellFootprint = tool::parseCellFootprint(o.cellFootprint);
    in.occlusion.nearField = o.nearField;
    in.occlusion.coarseReceivers = coarseReceiversFor(tool::parseReceivers(o.receivers), refinement);
    in.occlusion.lodBand = o.lodBand;
    in.occlusion.coarseTolerance = tool::parseCoarseTolerance(o.coarseTolerance);
    in.occlusion.directional = o.bins;
    in.occlusion.coverage = tool::parseCoverage(o.coverage);
    in.occlusion.clusterNormals = tool::parseClusterNormals(o.clusterNormals);
    in.occlusion.horizonCull = o.horizonCull;
    in.occlusion.walk = tool::parseWalk(o.walk);
    in.occlusion.indirect = brute ? 0 : o.indirect;  // the gather always walks the hierarchy
    const float start = prepared.start(), end = prepared.end();
    std::map<std::string, std::vector<double>> ms;
    double evaluations = 0.0;
    size_t refined = 0;
    double refinedEvaluations = 0.0;
    const int total = o.warmup + o.frames;
    for (int f = 0; f < total; ++f) {
        const float t = start + (end - start) * float(f % 16) / 16.0f;
        in.palette = prepared.paletteAt(t);
        in.morphWeights = prepared.morphWeightsAt(t);
        renderer.render(in, timing);
        if (f == 0) {
            renderer.checkWalksComplete();
            const std::vector<uint32_t> e = renderer.evaluations();
            for (uint32_t c : e) evaluations += c;
            evaluations /= std::max<size_t>(1, e.size());
        }
        if (f == total - 1) {  // the last frame
            const std::vector<uint32_t> r = renderer.refinedEvaluations();
            refined = r.size();
            for (uint32_t c : r) refinedEvaluations += c;
            refinedEvaluations /= std::max<size_t>(1, r.size());
        }
        if (f < o.warmup) continue;
        double frame = 0.0;
        for (const auto& s : renderer.passTimes()) {
            ms[s.name].push_back(s.milliseconds);
            frame += s.milliseconds;
        }
        ms["frame"].push_back(frame);
        std::fprintf(stderr, "\r%s subdiv %d%s: frame %d/%d   ", name.c_str(), subdiv, brute ? " brute" : "", f + 1 - o.warmup,
                     o.frames);
    }
    std::fprintf(stderr, "\n");
    if (in.occlusion.coarseReceivers)
        std::fprintf(stderr,
                     "coarse receivers: %zu carried vertices computed directly in the last frame (%.0f evaluations each)\n",
                     refined, refinedEvaluations);
    nlohmann::json r;
    r["device"] = context.deviceName();
    r["model"] = name;
    r["subdiv"] = subdiv;
    r["receivers"] = in.occlusion.coarseReceivers ? "coarse" : "fine";
    r["brute"] = brute;
    r["disks"] = hierarchy.leafCount();
    r["nodes"] = hierarchy.nodes.size();
    r["frames"] = o.frames;
    r["warmup"] = o.warmup;
    r["timing"] = timing == Timing::Isolated ? "isolated" : "timestamps";
    r["walk"] = walkName(context, in.occlusion.walk);  // (the setting; brute force walks nothing)
    r["coverage"] = coverageName(in.occlusion, hierarchy.layered());
    r["cluster_normals"] = tool::clusterNormalsName(in.occlusion.clusterNormals);
    r["cell_footprint"] = cellFootprintFor(in.occlusion, hierarchy.layered());
    r["dark_threshold"] = in.occlusion.darkThreshold;
    if (renderer.darknessCalibrated()) {
        r["dark_ramp"] = {in.occlusion.darkFrom, in.occlusion.darkTo};
        r["darkness_ms"] = renderer.darknessMs();  // (once, before the first frame; in no frame's time)
    }
    r["hierarchy_build_ms"] = prepared.hierarchyMs;
    r["cluster_size"] = o.hierarchy.childrenPerCluster;
    r["normal_threshold"] = o.hierarchy.normalThreshold;
    r["evaluations_per_receiver"] = evaluations;
    if (in.occlusion.coarseReceivers) {  // last frame: carried vertices computed directly
        r["refined_receivers"] = refined;
        r["evaluations_per_refined_receiver"] = refinedEvaluations;
    }
    for (const auto& [pass, v] : ms) {
        const Stats s = statsOf(v);
        if (pass == "frame") r["frame_ms"] = {{"median", s.median}, {"min", s.min}, {"max", s.max}};
        else r["passes_ms"][pass] = {{"median", s.median}, {"min", s.min}, {"max", s.max}};
    }
    return r;
}

void printRow(const nlohmann::json& r) {
    std::printf("%-22s %6d %5s %9u %9u %8.0f", r["model"].get<std::string>().c_str(), r["subdiv"].get<int>(),
                r["brute"].get<bool>() ? "brute" : "tree", r["disks"].get<unsigned>(), r["nodes"].get<unsigned>(),
                r["evaluations_per_receiver"].get<double>());
    for (const char* p : kPasses)
        std::printf(" %10.2f", r["passes_ms"].contains(p) ? r["passes_ms"][p]["median"].get<double>() : 0.0);
    std::printf(" %10.2f\n", r["frame_ms"]["median"].get<double>());
}

void printHeader() {
    std::printf("%-22s %6s %5s %9s %9s %8s", "model", "subdiv", "walk", "disks", "nodes", "evals");
    for (const char* p : kPasses) std::printf(" %10s", p);
    std::printf(" %10s   (ms, median)\n", "frame");
}

// Log-log plot of occlusion time against disks, hierarchy and brute force.
void writePlot(const std::string& path, const std::vector<nlohmann::json>& points, const std::string& device) {
    const double w = 640, h = 420, left = 70, right = 20, top = 40, bottom = 50;
    double xmin = 1e30, xmax = 0, ymin = 1e30, ymax = 0;
    auto occlusion = [](const nlohmann::json& r) {
        double v = 0;
        for (const char* p : {"occlusion1", "occlusion2"})
            if (r["passes_ms"].contains(p)) v += r["passes_ms"][p]["median"].get<double>();
        return std::max(v, 1e-3);
    };
    for (const auto& r : points) {
        xmin = std::min(xmin, r["disks"].get<double>());
        xmax = std::max(xmax, r["disks"].get<double>());
        ymin = std::min(ymin, occlusion(r));
        ymax = std::max(ymax, occlusion(r));
    }
    const double lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax));
    const double ly0 = std::floor(std::log10(ymin)), ly1 = std::ceil(std::log10(ymax));
    auto X = [&](double x) { return left + (std::log10(x) - lx0) / std::max(lx1 - lx0, 1.0) * (w - left - right); };
    auto Y = [&](double y) { return h - bottom - (std::log10(y) - ly0) / std::max(ly1 - ly0, 1.0) * (h - top - bottom); };
    std::ostringstream f;
    f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h << "' font-family='sans-serif' font-size='12'>\n";
    f << "<rect width='100%' height='100%' fill='white'/>\n";
    f << "<text x='" << left << "' y='22' font-size='14'>occlusion time per frame against disks (" << device << ")</text>\n";
    for (double e = lx0; e <= lx1; ++e)
        f << "<line x1='" << X(std::pow(10, e)) << "' y1='" << top << "' x2='" << X(std::pow(10, e)) << "' y2='" << h - bottom
          << "' stroke='#ddd'/><text x='" << X(std::pow(10, e)) - 12 << "' y='" << h - bottom + 16 << "'>1e" << int(e) << "</text>\n";
    for (double e = ly0; e <= ly1; ++e)
        f << "<line x1='" << left << "' y1='" << Y(std::pow(10, e)) << "' x2='" << w - right << "' y2='" << Y(std::pow(10, e))
          << "' stroke='#ddd'/><text x='8' y='" << Y(std::pow(10, e)) + 4 << "'>1e" << int(e) << " ms</text>\n";
    f << "<text x='" << (w / 2) << "' y='" << h - 12 << "'>disks</text>\n";
    const char* colors[2] = {"#1f77b4", "#d62728"};
    for (int brute = 0; brute < 2; ++brute) {
        std::vector<std::pair<double, double>> xy;
        for (const auto& r : points)
            if (r["brute"].get<bool>() == bool(brute)) xy.emplace_back(r["disks"].get<double>(), occlusion(r));
        std::sort(xy.begin(), xy.end());
        if (xy.empty()) continue;
        f << "<polyline fill='none' stroke='" << colors[brute] << "' stroke-width='2' points='";
        for (const auto& [x, y] : xy) f << X(x) << "," << Y(y) << " ";
        f << "'/>\n";
        for (const auto& [x, y] : xy) f << "<circle cx='" << X(x) << "' cy='" << Y(y) << "' r='3' fill='" << colors[brute] << "'/>\n";
        f << "<text x='" << w - right - 150 << "' y='" << top + 16 + 16 * brute << "' fill='" << colors[brute] << "'>"
          << (brute ? "brute force (every disk)" : "hierarchy walk") << "</text>\n";
    }
    f << "</svg>\n";
    writeTextFile(path, "SVG plot", f.str());
}

int run(const Options& o) {
    if (o.frames < 1 || o.warmup < 0) throw InputError("--frames must be >= 1 and --warmup >= 0");
    if (!(o.threshold > 0.0f)) throw InputError("--threshold must be > 0");
    tool::checkClusterScales(o.horizonScale, o.edgeScale);
    tool::checkDarkThreshold(o.darkThreshold, o.darkFrom, o.darkTo);
    tool::parseCellFootprint(o.cellFootprint);
    tool::checkHierarchy(o.hierarchy);
    if (!(o.nearField >= 0.0f && o.nearField < 1e6f)) throw InputError("--near-field must be >= 0");
    if (!(o.lodBand >= 0.0f && o.lodBand < 1.0f)) throw InputError("--lod-band must be in [0, 1)");
    tool::parseReceivers(o.receivers);  // a bad name is refused before any work
    tool::parseCoarseTolerance(o.coarseTolerance);
    tool::parseWalk(o.walk);
    tool::parseCoverage(o.coverage);
    tool::parseClusterNormals(o.clusterNormals);
    if (o.popping < 0 || !(o.dt > 0.0f && o.dt < 1e3f)) throw InputError("--popping must be >= 0 and --dt > 0");
    if (!std::isfinite(o.time)) throw InputError("--time must be a finite number of seconds");
    const bool depthMaps = tool::parseMethod(o.method) == Method::DepthMaps;
    if (depthMaps && o.directions.empty()) throw InputError("--directions needs at least one count");
    for (uint32_t n : o.directions) tool::checkDepthMaps(n, o.depthResolution);
    gpu::ContextOptions co;
    co.device = o.device;
    co.validate = o.validate;
    gpu::Context context(co);
    const Timing timing = tool::chooseTiming(context, o.timing);

    const std::string name = o.model.empty() ? "builtin:" + (o.scene.empty() ? builtinSceneNames().front() : o.scene) : o.model;
    const Scene scene = o.model.empty() ? builtinScene(o.scene.empty() ? builtinSceneNames().front() : o.scene) : loadGltf(o.model, LoadOptions{o.allowExternalFiles});
    std::vector<nlohmann::json> points;
    printHeader();
    const auto prepare = [&](int level) {
        SceneOptions so;
        so.subdiv = level;
        so.hierarchy = o.hierarchy;
        return PreparedScene(scene, so);
    };
    if (!o.sweep) {
        const PreparedScene prepared = prepare(o.subdiv);
        points.push_back(measure(context, prepared, name, o, false, timing));
        printRow(points.back());
        if (o.brute) {
            points.push_back(measure(context, prepared, name, o, true, timing));
            printRow(points.back());
            auto occlusionMs = [](const nlohmann::json& r) {
                double ms = 0.0;
                for (const char* p : {"occlusion1", "occlusion2"})
                    if (r["passes_ms"].contains(p)) ms += r["passes_ms"][p]["median"].get<double>();
                return ms;
            };
            const double tree = occlusionMs(points[0]), brute = occlusionMs(points[1]);
            std::printf("occlusion passes: hierarchy %.2f ms, brute force %.2f ms: %.1fx faster\n", tree, brute,
                        brute / tree);
        }
    } else {
        // Subdivision levels of the scene while the disks stay under --sweep-max; brute force
        // beside them while it stays under --brute-max.
        const Cage cage = buildCage(scene);
        for (int level = 0; level <= 6; ++level) {
            const size_t disks = buildRefinement(cage, level).vertexCount();
            if (disks > o.sweepMax) break;
            const PreparedScene prepared = prepare(level);
            points.push_back(measure(context, prepared, name, o, false, timing));
            printRow(points.back());
            if (disks <= o.bruteMax) {
                try {
                    points.push_back(measure(context, prepared, name, o, true, timing));
                    printRow(points.back());
                } catch (const DeviceError& e) {
                    std::fprintf(stderr, "brute force at %zu disks skipped: %s\n", disks, e.what());
                }
            }
        }
    }
    nlohmann::json versus, popping, roof, maps;
    if (o.versusRays || o.popping > 0 || o.roofline || depthMaps) {
        const PreparedScene prepared = prepare(o.subdiv);
        OcclusionSettings settings;
        settings.passes = o.passes;
        settings.kernel = tool::parseKernel(o.kernel);
        settings.facing = tool::parseFacing(o.facing);
        settings.threshold = o.threshold;
        settings.horizonScale = o.horizonScale;
        settings.edgeScale = o.edgeScale;
        settings.darkThreshold = o.darkThreshold;
        settings.darkFrom = o.darkFrom;
        settings.darkTo = o.darkTo;
        settings.cellFootprint = tool::parseCellFootprint(o.cellFootprint);
        settings.nearField = o.nearField;
        settings.coarseReceivers = coarseReceiversFor(tool::parseReceivers(o.receivers), prepared.refinement);
        settings.lodBand = o.lodBand;
        settings.coarseTolerance = tool::parseCoarseTolerance(o.coarseTolerance);
        settings.directional = o.bins;
        settings.coverage = tool::parseCoverage(o.coverage);
        settings.clusterNormals = tool::parseClusterNormals(o.clusterNormals);
        settings.horizonCull = o.horizonCull;
        settings.walk = tool::parseWalk(o.walk);
        const float time = std::clamp(o.time, prepared.start(), std::max(prepared.start(), prepared.end()));
        if (o.versusRays) versus = bench::versusRays(context, prepared, settings, timing, time, o.frames, o.warmup, o.rounds);
        if (o.popping > 0) popping = bench::popping(context, prepared, settings, time, o.popping, o.dt);
        if (o.roofline) roof = bench::roofline(context, prepared, settings, time, std::max(1, o.frames));
        if (depthMaps)
            maps = bench::depthMaps(context, prepared, settings, timing, time, o.directions, o.depthResolution, o.frames,
                                    o.warmup);
    }
    if (o.validate && context.validationMessageCount() > 0) {
        std::fprintf(stderr, "error: %u Vulkan validation message(s) reported\n", context.validationMessageCount());
        return tool::kValidation;
    }
    if (!o.json.empty()) {
        // One configuration: its measurement at the top level (with the brute-force baseline inside);
        // a sweep: every point.
        nlohmann::json out;
        if (o.sweep) {
            out = {{"device", context.deviceName()}, {"points", points}};
        } else {
            out = points[0];
            if (points.size() > 1) out["brute_force"] = points[1];
        }
        if (!versus.is_null()) out["versus_rays"] = versus;
        if (!popping.is_null()) out["popping"] = popping;
        if (!roof.is_null()) out["roofline"] = roof;
        if (!maps.is_null()) out["depth_maps"] = maps;
        writeTextFile(o.json, "JSON report", out.dump(2) + "\n");
    }
    if (!o.plot.empty()) writePlot(o.plot, points, context.deviceName());
    return tool::kOk;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"dao-bench: per-pass timings of the dynamic ambient occlusion pipeline.\n"
                 "Without MODEL it times a built-in scene."};
    app.add_option("model", o.model, "glTF 2.0 model (.gltf or .glb)");
    app.add_option("--scene", o.scene, "built-in scene when no MODEL (tube, sphere-plane, merged-sphere-plane, open-tube, ball-bowl, hand, bleeding)");
    app.add_option("--subdiv", o.subdiv, "refinement level")->capture_default_str();
    app.add_option("--frames", o.frames, "measured frames")->capture_default_str();
    app.add_option("--warmup", o.warmup, "frames rendered before measuring")->capture_default_str();
    app.add_option("--passes", o.passes, "occlusion passes, 1 or 2")->capture_default_str()->check(CLI::Range(1, 2));
    app.add_option("--kernel", o.kernel, "formfactor | bunnell")->capture_default_str();
    app.add_option("--facing", o.facing, "auto | back | front | both")->capture_default_str();
    app.add_option("--threshold", o.threshold, "tau: a cluster with d^2 > tau * area stands in for its subtree")
        ->capture_default_str();
    app.add_option("--horizon-scale", o.horizonScale, tool::kHorizonScaleHelp)->capture_default_str();
    app.add_option("--edge-scale", o.edgeScale, tool::kEdgeScaleHelp)->capture_default_str();
    tool::addDarkThresholdOptions(app, o.darkThreshold, o.darkFrom, o.darkTo);
    tool::addHierarchyOptions(app, o.hierarchy);
    app.add_option("--near-field", o.nearField, "leaves with d^2 < K * area cast through their exact faces (0 = disks only)")
        ->capture_default_str();
    app.add_option("--bins", o.bins, "1: clamp shadow per direction bin or coverage cell, 0: plain sum")->capture_default_str();
    app.add_option("--coverage", o.coverage, tool::kCoverageHelp)->capture_default_str();
    app.add_option("--cluster-normals", o.clusterNormals, tool::kClusterNormalsHelp)->capture_default_str();
    app.add_option("--cell-footprint", o.cellFootprint, tool::kCellFootprintHelp)->capture_default_str();
    app.add_option("--horizon-cull", o.horizonCull, "1: the walk skips subtrees wholly below each receiver's horizon, 0: walks them")
        ->capture_default_str();
    app.add_option("--walk", o.walk, tool::kWalkHelp)->capture_default_str();
    app.add_option("--lod-band", o.lodBand, "smooth level of detail band (0 = hard switches)")->capture_default_str();
    app.add_option("--coarse-tolerance", o.coarseTolerance, tool::kCoarseToleranceHelp)->capture_default_str();
    app.add_option("--receivers", o.receivers, "auto | fine | coarse (the vertices of subdiv level - 1 receive; auto: from subdiv 2, and at subdiv 1 from 4096 vertices)")
        ->capture_default_str();
    app.add_flag("--brute", o.brute, "also time the O(n^2) brute force in the same run");
    app.add_option("--indirect", o.indirect, "bounces of indirect light to time beside the occlusion (0, 1 or 2)")
        ->capture_default_str()
        ->check(CLI::Range(0, 2));
    app.add_flag("--versus-rays", o.versusRays,
                 "also ray trace the frame at --time with Embree at 4..1024 rays per vertex and report Embree's time at "
                 "dao's MAE (against a 1024-ray reference) and the ratio");
    app.add_option("--rounds", o.rounds,
                   "--versus-rays: rounds of dao's frames then Embree at the ray counts around dao's MAE, each pair "
                   "seconds apart; reports the round of the median ratio and every round")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    app.add_flag("--roofline", o.roofline,
                 "also measure emitter evaluations per second of the walk, brute force, the minimal disk-sum kernels "
                 "(direct and subgroup-shared loads) and the same sum in C++ on 2 threads, on the frame at --time");
    app.add_option("--popping", o.popping,
                   "also render K+1 frames dt apart from --time, with the hierarchy and brute force, and report p99, "
                   "p99.9 and max of the frame-to-frame change of (hierarchy - brute)")
        ->capture_default_str();
    app.add_option("--method", o.method,
                   "disks | depthmaps: also time the outside-in depth-map baseline at each of --directions on the frame "
                   "at --time, with its MAE against a 1024-ray reference, beside dao's disks at equal error")
        ->capture_default_str();
    app.add_option("--directions", o.directions, "depth maps per frame for --method depthmaps, comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    app.add_option("--depth-resolution", o.depthResolution, "texels along a side of each depth map")->capture_default_str();
    app.add_option("--dt", o.dt, "seconds between the --popping frames")->capture_default_str();
    app.add_option("--time", o.time, "seconds into the clip for --versus-rays, --popping and --method depthmaps (clamped to the clip)")
        ->capture_default_str();
    app.add_flag("--sweep", o.sweep, "time every subdivision level up to --sweep-max disks (brute force up to --brute-max)");
    app.add_option("--sweep-max", o.sweepMax, "largest disk count of the sweep")->capture_default_str();
    app.add_option("--brute-max", o.bruteMax, "largest disk count timed with brute force in a sweep")->capture_default_str();
    app.add_option("--timing", o.timing,
                   "auto (isolated on CPU devices, whose timestamps miss compute work) | timestamps | isolated")
        ->capture_default_str();
    app.add_option("--json", o.json, "write the measurements as JSON");
    app.add_option("--plot", o.plot, "write a log-log SVG plot of occlusion time against disks");
    app.add_option("--device", o.device, "Vulkan device: index or name substring");
    app.add_flag("--validate", o.validate, "Khronos validation + synchronization validation; any message fails (exit 4)");
    tool::addAllowExternalFiles(app, o.allowExternalFiles);
    if (const std::optional<int> done = tool::parseCommandLine(app, argc, argv)) return *done;
    return tool::run([&] { return run(o); });
}
