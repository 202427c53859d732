// dao-render: offscreen renders of a glTF model (or the built-in animated sample) to PNG, with
// optional PLY export of the refined posed mesh and a JSON report. See README.md for the contract.
#include <algorithm>
#include <chrono>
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
#include "dao/renderer.h"
#include "dao/tool.h"

namespace fs = std::filesystem;
using namespace dao;

namespace {

struct Options {
    std::string model, anim, out, ply, json, device, size = "640x480", mode = "shaded";
    float time = -1.0f, fps = 24.0f;
    int frames = 0, subdiv = 1;
    bool validate = false, listDevices = false;
};

uint32_t modeOf(const std::string& m) {
    if (m == "shaded") return DAO_MODE_SHADED;
    if (m == "normals") return DAO_MODE_NORMALS;
    throw InputError("--mode " + m + ": expected shaded or normals");
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

int render(const Options& o, std::vector<std::string>& written) {
    uint32_t width = 0, height = 0;
    tool::parseSize(o.size, width, height);
    const uint32_t mode = modeOf(o.mode);
    if (o.frames < 0) throw InputError("--frames must be >= 0");
    if (o.frames > 0 && !(o.fps > 0.0f)) throw InputError("--fps must be > 0");

    const Scene scene = tool::loadScene(o.model);
    const int animation = findAnimation(scene, o.anim);
    const Cage cage = buildCage(scene);
    const Refinement refinement = buildRefinement(cage, o.subdiv);
    glm::vec3 lo, hi;
    tool::animationBounds(scene, cage, animation, 16, lo, hi);

    // Frame times: one frame at --time (default: the clip's start), or --frames at --fps.
    const float start = animation >= 0 ? scene.animations[animation].start : 0.0f;
    std::vector<float> times;
    if (o.frames > 0)
        for (int i = 0; i < o.frames; ++i) times.push_back(start + float(i) / o.fps);
    else
        times.push_back(o.time >= 0.0f ? o.time : start);
    const bool sequence = o.frames > 0;
    const std::string out = !o.out.empty() ? o.out : (sequence ? "out" : "out/frame.png");

    gpu::ContextOptions co;
    co.device = o.device;
    co.validate = o.validate;
    gpu::Context context(co);
    Renderer renderer(context, cage, refinement, width, height);
    const Camera camera = frameBounds(lo, hi, float(width) / float(height));

    std::map<std::string, std::vector<double>> passMs;
    std::vector<std::vector<uint8_t>> frames;
    if (sequence) fs::create_directories(out);
    else if (fs::path(out).has_parent_path()) fs::create_directories(fs::path(out).parent_path());
    for (size_t i = 0; i < times.size(); ++i) {
        FrameInputs in;
        in.palette = scenePalette(scene, cage, poseNodes(scene, animation, times[i]));
        in.camera = camera;
        in.mode = mode;
        const auto t0 = std::chrono::steady_clock::now();
        renderer.render(in);
        passMs["wall"].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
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
            std::fprintf(stderr, "\rframe %zu/%zu", i + 1, times.size());
        }
        writePng(path, width, height, pixels);
        written.push_back(path);
        if (sequence) frames.push_back(std::move(pixels));
        if (i == 0 && !o.ply.empty()) {
            PlyMesh mesh;
            for (const glm::vec4& p : renderer.refinedPositions()) mesh.positions.emplace_back(p);
            for (const shader::Disk& d : renderer.disks()) mesh.normals.emplace_back(d.normal);
            mesh.faces = refinement.faces;
            writePly(o.ply, mesh);
            written.push_back(o.ply);
        }
    }
    if (sequence) {
        std::fprintf(stderr, "\n");
        uint32_t sw = 0, sh = 0;
        const uint32_t columns = static_cast<uint32_t>(std::ceil(std::sqrt(double(frames.size()))));
        std::vector<uint8_t> sheet = tileImages(frames, width, height, columns, sw, sh);
        const std::string sheetPath = (fs::path(out) / "contact_sheet.png").string();
        writePng(sheetPath, sw, sh, sheet);
        written.push_back(sheetPath);
    }

    if (o.validate && context.validationMessageCount() > 0) {
        std::fprintf(stderr, "error: %u Vulkan validation message(s) reported\n", context.validationMessageCount());
        return tool::kValidation;
    }

    nlohmann::json report;
    report["device"] = context.deviceName();
    report["model"] = o.model.empty() ? "builtin" : o.model;
    report["animation"] = animation >= 0 ? scene.animations[animation].name : "";
    report["times"] = times;
    report["subdiv"] = o.subdiv;
    report["cage_vertices"] = cage.vertices.size();
    report["refined_vertices"] = refinement.vertexCount();
    report["faces"] = refinement.faces.size();
    report["triangles"] = refinement.triangles.size() / 3;
    report["validation_messages"] = context.validationMessageCount();
    for (const auto& [name, ms] : passMs) report["passes_ms"][name] = {{"median", median(ms)}};
    report["outputs"] = written;
    if (!o.json.empty()) {
        std::ofstream f(o.json + ".partial");
        f << report.dump(2) << "\n";
        f.close();
        if (!f || std::rename((o.json + ".partial").c_str(), o.json.c_str()) != 0)
            throw InputError(o.json + ": cannot write the JSON report");
        written.push_back(o.json);
    }
    std::printf("%s: %zu frame(s), %u cage -> %u refined vertices (subdiv %d) on %s\n",
                o.model.empty() ? "builtin" : o.model.c_str(), times.size(), unsigned(cage.vertices.size()),
                refinement.vertexCount(), o.subdiv, context.deviceName().c_str());
    for (const auto& [name, ms] : passMs) std::printf("  %-8s %8.3f ms (median)\n", name.c_str(), median(ms));
    std::printf("wrote %s%s\n", sequence ? (out + "/").c_str() : out.c_str(),
                sequence ? " (frames and contact_sheet.png)" : "");
    return tool::kOk;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"dao-render: offscreen renders of animated glTF models with GPU skinning and OpenSubdiv refinement.\n"
                 "Without MODEL it renders the built-in animated sample."};
    app.add_option("model", o.model, "glTF 2.0 model (.gltf or .glb); none = built-in sample");
    app.add_option("--time", o.time, "render one frame at this time in seconds (default: clip start)");
    app.add_option("--frames", o.frames, "render a sequence of N frames into the --out folder");
    app.add_option("--fps", o.fps, "frames per second of the sequence")->capture_default_str();
    app.add_option("--anim", o.anim, "animation by name or index (default: the first)");
    app.add_option("--subdiv", o.subdiv, "OpenSubdiv refinement level, 0 = the cage itself")->capture_default_str();
    app.add_option("--mode", o.mode, "shading: shaded | normals")->capture_default_str();
    app.add_option("--size", o.size, "image size WxH")->capture_default_str();
    app.add_option("--out", o.out, "PNG file for one frame (default out/frame.png), folder for --frames (default out)");
    app.add_option("--export-ply", o.ply, "write the refined, posed, world-space mesh of the (first) frame as PLY");
    app.add_option("--json", o.json, "write a machine-readable report");
    app.add_option("--device", o.device, "Vulkan device: index or name substring (default: discrete GPU, else lavapipe)");
    app.add_flag("--validate", o.validate, "Khronos validation + synchronization validation; any message fails (exit 4)");
    app.add_flag("--list-devices", o.listDevices, "print the Vulkan devices and exit");
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "error: %s (see --help)\n", e.what());
        return tool::kUsage;
    }
    std::vector<std::string> written;
    return tool::run(
        [&] {
            if (o.listDevices) {
                std::vector<std::string> names = gpu::listDevices();
                for (size_t i = 0; i < names.size(); ++i) std::printf("%zu: %s\n", i, names[i].c_str());
                return int(tool::kOk);
            }
            int code = render(o, written);
            if (code != tool::kOk)
                for (const std::string& f : written) removeFile(f);
            return code;
        },
        [&] {
            for (const std::string& f : written) removeFile(f);
        });
}
