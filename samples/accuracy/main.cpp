// dao-accuracy: measures the disk-based accessibility against the ray-traced reference over a grid
// of settings (kernel x facing x tau x blend) on the built-in scenes and the shared models, and
// writes the table that docs/ACCURACY.md shows. Uses the CPU reference of the occlusion passes
// (the same math as the GPU passes, which tests/test_gpu_occlusion.cpp holds to 1e-4).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dao/error.h"
#include "dao/io.h"
#include "dao/occlusion.h"
#include "dao/reference.h"
#include "dao/prepared_scene.h"
#include "command_line.h"

namespace fs = std::filesystem;
using namespace dao;

namespace {

struct Case {
    std::string name;
    Scene scene;
    float time = 0.0f;
};

struct Row {
    std::string kernel, facing, tau, near, directional, blend;
    std::vector<double> mae;  // per case
};

}  // namespace

int main(int argc, char** argv) {
    std::string modelsDir = "../shared/models", markdown, json;
    int subdiv = 1;
    uint32_t rays = 1024;
    std::vector<std::string> models = {"CesiumMan", "Fox", "RiggedFigure", "RiggedSimple"};
    std::vector<std::string> kernels = {"formfactor", "bunnell"}, facings = {"auto", "back", "front", "both"};
    std::vector<float> taus = {0.0f, 4.0f, 8.0f, 16.0f};  // 0 = brute force
    std::vector<float> nears = {0.0f, 16.0f};
    std::vector<int> directionals = {0, 1};
    float lodBand = OcclusionSettings{}.lodBand, horizonScale = OcclusionSettings{}.horizonScale;
    float edgeScale = OcclusionSettings{}.edgeScale;
    std::string cellFootprint = "auto";
    float darkThreshold = OcclusionSettings{}.darkThreshold, darkFrom = OcclusionSettings{}.darkFrom, darkTo = OcclusionSettings{}.darkTo;
    std::string coarseTolerance = "auto";
    std::string receivers = "auto", coverage = tool::coverageModeName(OcclusionSettings{}.coverage), clusterNormals = tool::clusterNormalsName(OcclusionSettings{}.clusterNormals);
    HierarchySettings hierarchy;
    CLI::App app{"dao-accuracy: MAE of disk-based accessibility against a ray-traced reference over a grid of settings"};
    app.add_option("--models-dir", modelsDir, "folder with the shared models (each in its own subfolder)")->capture_default_str();
    app.add_option("--models", models, "shared models to include (missing ones are skipped)")->capture_default_str();
    app.add_option("--subdiv", subdiv, "refinement level")->capture_default_str();
    app.add_option("--rays", rays, "reference rays per vertex")->capture_default_str();
    app.add_option("--kernels", kernels, "kernels to try")->capture_default_str();
    app.add_option("--facings", facings, "facing conventions to try")->capture_default_str();
    app.add_option("--taus", taus, "thresholds to try (0 = brute force)")->capture_default_str();
    app.add_option("--near-fields", nears, "near-field factors to try (0 = disks only)")->capture_default_str();
    app.add_option("--directional", directionals, "directional bins off (0) and/or on (1)")->capture_default_str();
    app.add_option("--coverage", coverage, std::string(tool::kCoverageHelp) + ", for every row")->capture_default_str();
    app.add_option("--cluster-normals", clusterNormals, std::string(tool::kClusterNormalsHelp) + ", for every row")->capture_default_str();
    app.add_option("--cell-footprint", cellFootprint, std::string(tool::kCellFootprintHelp) + ", for every row")->capture_default_str();
    app.add_option("--horizon-scale", horizonScale, std::string(tool::kHorizonScaleHelp) + ", for every row")
        ->capture_default_str();
    app.add_option("--edge-scale", edgeScale, std::string(tool::kEdgeScaleHelp) + ", for every row")->capture_default_str();
    tool::addDarkThresholdOptions(app, darkThreshold, darkFrom, darkTo, ", for every row but brute force");
    app.add_option("--lod-band", lodBand, "smooth level of detail band, for every row (0 = hard switches)")->capture_default_str();
    app.add_option("--coarse-tolerance", coarseTolerance, std::string(tool::kCoarseToleranceHelp) + ", for every row")
        ->capture_default_str();
    app.add_option("--receivers", receivers, "auto | fine | coarse, for every row")->capture_default_str();
    app.add_option("--drop-buried", hierarchy.dropBuriedEmitters,
                   "1: disks inside another closed body cast nothing, 0: every disk casts")
        ->capture_default_str();
    tool::addHierarchyOptions(app, hierarchy);
    app.add_option("--markdown", markdown, "write the table as Markdown");
    app.add_option("--json", json, "write the results as JSON");
    if (const std::optional<int> done = tool::parseCommandLine(app, argc, argv)) return *done;

    return tool::run([&] {
        const Receivers receiverMode = tool::parseReceivers(receivers);
        const Coverage coverageMode = tool::parseCoverage(coverage);
        const ClusterNormals normalsMode = tool::parseClusterNormals(clusterNormals);
        const float tolerance = tool::parseCoarseTolerance(coarseTolerance);
        tool::checkClusterScales(horizonScale, edgeScale);
        const float footprint = tool::parseCellFootprint(cellFootprint);
        tool::checkDarkThreshold(darkThreshold, darkFrom, darkTo);
        tool::checkHierarchy(hierarchy);
        std::vector<Case> cases;
        for (const std::string& name : builtinSceneNames()) {
            Scene s = builtinScene(name);
            const int a = findAnimation(s, "");
            const float t = a >= 0 ? 0.5f * (s.animations[a].start + s.animations[a].end) : 0.0f;
            cases.push_back({"builtin:" + name, std::move(s), t});
        }
        for (const std::string& m : models) {
            fs::path dir = fs::path(modelsDir) / m;
            fs::path file;
            for (const char* ext : {".glb", ".gltf"})
                if (fs::exists(dir / (m + ext))) file = dir / (m + ext);
            if (file.empty()) {
                std::fprintf(stderr, "skipping %s: not in %s\n", m.c_str(), modelsDir.c_str());
                continue;
            }
            Scene s = loadGltf(file.string());
            const int a = findAnimation(s, "");
            const float t = m == "CesiumMan" ? 1.0f : m == "BrainStem" ? 5.0f : a >= 0 ? 0.5f * (s.animations[a].start + s.animations[a].end) : 0.0f;
            cases.push_back({m, std::move(s), t});
        }

        const std::vector<float> blends = {0.0f, 0.25f, 0.5f, 0.75f, 1.0f};
        std::map<std::string, Row> rows;
        std::vector<std::string> order;
        nlohmann::json out;
        for (const Case& c : cases) {
            SceneOptions so;
            so.subdiv = subdiv;
            so.hierarchy = hierarchy;
            PreparedScene prepared(c.scene, so);  // (computeOcclusion refits its hierarchy)
            const Refinement& r = prepared.refinement;
            Hierarchy& h = prepared.hierarchy;
            const std::vector<glm::vec3> posed = applyStencils(r, prepared.cageAt(c.time));
            const std::vector<shader::Disk> disks = computeDisks(r, posed);
            std::vector<glm::vec3> normals;
            for (const shader::Disk& d : disks) normals.emplace_back(d.normal);
            ReferenceOptions ro;
            ro.rays = rays;
            const auto t0 = std::chrono::steady_clock::now();
            const std::vector<float> truth = rayTracedAccessibility(posed, normals, r.triangles, ro);
            const double refSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::fprintf(stderr, "%s: %zu disks, reference %.1f s\n", c.name.c_str(), disks.size(), refSeconds);
            // The clip's darkness for the dark threshold, on the CPU as the renderer takes it on the GPU.
            const std::vector<float> darkness = darkThreshold > 0.0f ? computeDarkness(prepared) : std::vector<float>{};
            out["scenes"][c.name] = {{"disks", disks.size()}, {"time", c.time}, {"reference_seconds", refSeconds}};
            for (const std::string& kernel : kernels)
                for (const std::string& facing : facings)
                    for (float tau : taus)
                    for (float nearField : nears)
                    for (int directional : directionals) {
                        OcclusionSettings s;
                        s.kernel = tool::parseKernel(kernel);
                        s.facing = tool::parseFacing(facing);
                        s.brute = tau == 0.0f;
                        s.threshold = tau;
                        s.passes = 2;
                        s.blend = 1.0f;
                        s.nearField = nearField;
                        s.directional = directional != 0;
                        s.coverage = coverageMode;
                        s.clusterNormals = normalsMode;
                        s.lodBand = lodBand;
                        s.horizonScale = horizonScale;
                        s.edgeScale = edgeScale;
                        s.cellFootprint = footprint;
                        s.darkThreshold = darkThreshold;
                        s.darkFrom = darkFrom;
                        s.darkTo = darkTo;
                        s.coarseReceivers = coarseReceiversFor(receiverMode, r);
                        s.coarseTolerance = tolerance;
                        std::vector<shader::Occlusion> p1;
                        const std::vector<shader::Occlusion> p2 = computeOcclusion(h, r, disks, s, &p1, &darkness);
                        for (float b : blends) {
                            std::vector<float> approx(disks.size());
                            for (size_t v = 0; v < disks.size(); ++v)
                                approx[v] = b * p2[v].bentAccessibility.w + (1.0f - b) * p1[v].bentAccessibility.w;
                            const AccessibilityError e = compareAccessibility(approx, truth);
                            char key[128];
                            std::snprintf(key, sizeof key, "%s|%s|%s|%g|%d|%.2f", kernel.c_str(), facing.c_str(),
                                          s.brute ? "brute" : std::to_string(int(tau)).c_str(), nearField, directional, b);
                            Row& row = rows[key];
                            if (row.mae.empty()) {
                                order.push_back(key);
                                // The dark receivers' tau beside tau itself (brute force takes neither).
                                const std::string tauName = s.brute ? "brute"
                                                            : s.darkThreshold > 0.0f
                                                                ? std::to_string(int(tau)) + " (dark " + std::to_string(int(s.darkThreshold)) + ")"
                                                                : std::to_string(int(tau));
                                row = {kernel, facing, tauName,
                                       nearField == 0.0f ? "off" : std::to_string(int(nearField)),
                                       directional ? "on" : "off",
                                       b == 0.0f ? "pass 1" : b == 1.0f ? "pass 2" : std::to_string(b).substr(0, 4), {}};
                            }
                            row.mae.push_back(e.mae);
                            out["results"].push_back({{"scene", c.name}, {"kernel", kernel}, {"facing", facing},
                                                      {"tau", s.brute ? 0.0f : tau}, {"near_field", nearField},
                                                      {"directional", directional},
                                                      {"coverage", coverageName(s, h.layered())},
                                                      {"cluster_normals", tool::clusterNormalsName(s.clusterNormals)},
                                                      {"cell_footprint", cellFootprintFor(s, h.layered())},
                                                      {"dark_threshold", s.brute ? 0.0f : s.darkThreshold},
                                                      {"blend", b}, {"mae", e.mae},
                                                      {"p95", e.p95}, {"bias", e.bias}});
                        }
                    }
        }
        std::string table = "| kernel | facing | tau | near field | bins | final |";
        for (const Case& c : cases) table += " " + c.name + " |";
        table += " mean |\n|---|---|---|---|---|---|";
        for (size_t i = 0; i <= cases.size(); ++i) table += "---|";
        table += "\n";
        for (const std::string& key : order) {
            const Row& row = rows[key];
            double mean = 0.0;
            table += "| " + row.kernel + " | " + row.facing + " | " + row.tau + " | " + row.near + " | " + row.directional + " | " + row.blend + " |";
            for (double m : row.mae) {
                char cell[32];
                std::snprintf(cell, sizeof cell, " %.4f |", m);
                table += cell;
                mean += m / double(row.mae.size());
            }
            char cell[32];
            std::snprintf(cell, sizeof cell, " %.4f |\n", mean);
            table += cell;
        }
        std::printf("%s", table.c_str());
        if (!markdown.empty()) writeTextFile(markdown, "Markdown table", table);
        if (!json.empty()) writeTextFile(json, "JSON report", out.dump(2) + "\n");
        return int(tool::kOk);
    });
}
