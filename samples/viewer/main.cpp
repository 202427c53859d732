// dao-viewer: the animated viewer. A GLFW window shows the renderer's frame with a Dear ImGui
// panel (model facts, live settings, per-pass times with a history graph). Orbit camera: left drag
// rotates, right/middle drag pans, wheel zooms, F frames the scene; space plays/pauses; drop a
// .glb/.gltf on the window to open it. --frames N and --screenshot PATH for scripted use.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <tuple>
#include <utility>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <CLI/CLI.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "dao/error.h"
#include "dao/io.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "presenter.h"
#include "command_line.h"

using namespace dao;

namespace {

struct Options {
    std::string model, scene, screenshot, device, size = "1280x720", anim, method = "disks", walk = "auto";
    std::string coverage = tool::coverageModeName(OcclusionSettings{}.coverage), clusterNormals = tool::clusterNormalsName(OcclusionSettings{}.clusterNormals);
    int subdiv = 1, frames = 0;
    uint32_t directions = OcclusionSettings{}.directions, indirect = 0;
    bool validate = false, noVsync = false, exerciseWindow = false, exerciseFailures = false, allowExternalFiles = false;
};

// Everything that depends on the loaded scene and the structural settings; rebuilt on change.
struct Loaded {
    std::string name;
    Scene source;      ///< as loaded
    std::string anim;  ///< the clip (a name or index, for findAnimation)
    std::unique_ptr<PreparedScene> prepared;  ///< with the optional ground plane
    std::unique_ptr<Renderer> renderer;
    const PreparedScene& p() const { return *prepared; }
};

struct Orbit {
    glm::vec3 target{0.0f};
    float distance = 3.0f, yaw = 0.42f, pitch = 0.35f;
    void frame(glm::vec3 lo, glm::vec3 hi) {
        target = 0.5f * (lo + hi);
        distance = std::max(0.5f * glm::length(hi - lo), 1e-3f) / std::sin(glm::radians(20.0f)) * 1.05f;
        yaw = 0.42f;
        pitch = 0.35f;
    }
    Camera camera(float aspect) const {
        Camera c;
        const glm::vec3 dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
        c.position = target + distance * dir;
        c.view = glm::lookAt(c.position, target, glm::vec3(0, 1, 0));
        c.projection = glm::perspectiveRH_ZO(glm::radians(40.0f), aspect, distance * 0.01f, distance * 10.0f);
        c.projection[1][1] *= -1.0f;
        return c;
    }
};

std::string droppedPath;
double scrolled = 0.0;

void onDrop(GLFWwindow*, int count, const char** paths) {
    if (count > 0) droppedPath = paths[0];
}

void onScroll(GLFWwindow* window, double x, double y) {
    ImGui_ImplGlfw_ScrollCallback(window, x, y);
    if (!ImGui::GetIO().WantCaptureMouse) scrolled += y;
}

void checkVk(VkResult r) {
    if (r != VK_SUCCESS) throw DeviceError(std::string("Dear ImGui's Vulkan backend: ") + gpu::resultName(r));
}

// allowExternalFiles: the model on the command line with --allow-external-files; a dropped file is
// always held to its folder.
void load(Loaded& l, const std::string& model, const std::string& sceneName, const std::string& anim,
          bool allowExternalFiles = false) {
    l.name = model.empty() ? "builtin:" + (sceneName.empty() ? builtinSceneNames().front() : sceneName) : model;
    l.source = model.empty() ? builtinScene(sceneName.empty() ? builtinSceneNames().front() : sceneName)
                             : loadGltf(model, LoadOptions{allowExternalFiles});
    findAnimation(l.source, anim);  // an unknown clip is refused now, not at the first rebuild
    l.anim = anim;
}

// Rebuilds the structures of `l` for the settings. All or nothing: on failure (a level too large
// for the host or the device, a bad model) it throws and `l` keeps its previous scene and renderer.
void rebuild(Loaded& l, gpu::Context& context, int subdiv, bool ground, uint32_t width, uint32_t height) {
    Loaded next;
    next.name = l.name;
    next.source = l.source;
    next.anim = l.anim;
    SceneOptions so;
    so.subdiv = subdiv;
    so.animation = l.anim;
    so.ground = ground;
    next.prepared = std::make_unique<PreparedScene>(l.source, so);
    vkDeviceWaitIdle(context.device);
    next.renderer = std::make_unique<Renderer>(context, next.p(), width, height);
    l = std::move(next);
}

int run(const Options& o) {
    uint32_t width = 0, height = 0;
    tool::parseSize(o.size, width, height);
    if (!glfwInit()) throw DeviceError("cannot open a window (no display? run under Xvfb: xvfb-run -a dao-viewer)");
    struct GlfwGuard {
        ~GlfwGuard() { glfwTerminate(); }
    } glfwGuard;
    if (!glfwVulkanSupported()) throw DeviceError("GLFW finds no Vulkan loader");
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    GLFWwindow* window = glfwCreateWindow(int(width), int(height), "dao-viewer", nullptr, nullptr);
    if (!window) throw DeviceError("cannot create the window");

    uint32_t extensionCount = 0;
    const char** extensions = glfwGetRequiredInstanceExtensions(&extensionCount);
    gpu::ContextOptions co;
    co.device = o.device;
    co.validate = o.validate;
    co.instanceExtensions.assign(extensions, extensions + extensionCount);
    co.deviceExtensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
    gpu::Context context(co);
    auto presenter = std::make_unique<viewer::Presenter>(context, window, !o.noVsync);

    Loaded l;
    int subdiv = o.subdiv;
    bool ground = false;
    load(l, o.model, o.scene, o.anim, o.allowExternalFiles);
    rebuild(l, context, subdiv, ground, width, height);
    Orbit orbit;
    orbit.frame(l.p().lo, l.p().hi);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForVulkan(window, true);
    glfwSetScrollCallback(window, onScroll);
    glfwSetDropCallback(window, onDrop);
    ImGui_ImplVulkan_InitInfo ii{};
    ii.Instance = context.instance;
    ii.PhysicalDevice = context.physicalDevice;
    ii.Device = context.device;
    ii.QueueFamily = context.queueFamily;
    ii.Queue = context.queue;
    ii.DescriptorPool = context.descriptorPool;
    ii.MinImageCount = 2;
    ii.ImageCount = std::max(2u, presenter->imageCount());
    ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    ii.CheckVkResultFn = checkVk;
    ImGui_ImplVulkan_Init(&ii, presenter->renderPass());
    context.submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    struct ImGuiGuard {
        ~ImGuiGuard() {
            ImGui_ImplVulkan_Shutdown();
            ImGui_ImplGlfw_Shutdown();
            ImGui::DestroyContext();
        }
    } imguiGuard;

    OcclusionSettings occlusion;
    occlusion.coverage = tool::parseCoverage(o.coverage);
    occlusion.clusterNormals = tool::parseClusterNormals(o.clusterNormals);
    occlusion.method = tool::parseMethod(o.method);
    tool::checkDepthMaps(o.directions, occlusion.depthMapResolution);
    occlusion.directions = o.directions;
    int mode = 0, clusterLevel = 2, kernel = 0, facing = 3;  // indices into the tables below
    const char* methodNames[] = {"disks", "depth maps"};
    const Method methods[] = {Method::Disks, Method::DepthMaps};
    int method = occlusion.method == Method::DepthMaps ? 1 : 0;
    int directions = int(o.directions);
    int indirect = int(o.indirect);  // bounces of indirect light
    const char* modeNames[] = {"shaded", "normals", "ao", "bent", "clusters", "albedo"};
    const uint32_t modes[] = {DAO_MODE_SHADED, DAO_MODE_NORMALS, DAO_MODE_AO, DAO_MODE_BENT, DAO_MODE_CLUSTERS, DAO_MODE_ALBEDO};
    bool textures = true;
    const char* kernelNames[] = {"formfactor", "bunnell"};
    const Kernel kernels[] = {Kernel::FormFactor, Kernel::Bunnell};
    const char* facingNames[] = {"front", "back", "both", "auto"};
    const Facing facings[] = {Facing::Front, Facing::Back, Facing::Both, Facing::Auto};
    const char* walkNames[] = {"auto", "receiver", "subgroup"};  // the order of enum class Walk
    int walk = int(tool::parseWalk(o.walk));
    const char* receiverNames[] = {"auto", "fine", "coarse"};
    const Receivers receiverModes[] = {Receivers::Auto, Receivers::Fine, Receivers::Coarse};
    int receivers = 0;
    struct LastGood {
        OcclusionSettings occlusion;
        int kernel, facing, receivers, method, directions, indirect, walk;
    } lastGood{occlusion, kernel, facing, 0, method, directions, indirect, walk};  // the settings of the last frame that rendered
    bool playing = true;
    float time = l.p().start(), speed = 1.0f;
    std::deque<float> history;
    std::string message;  // shown in the panel: what the last failed change said
    // A failed change becomes a message and the previous scene and settings keep running.
    auto say = [&](const std::string& text) {
        message = text;
        if (o.exerciseFailures) std::printf("viewer message: %s\n", text.c_str());
    };
    std::pair<int, bool> built{subdiv, ground};  // the subdivision and ground plane drawn now
    const Timing timing = tool::chooseTiming(context, "auto");
    double lastX = 0, lastY = 0;
    glfwGetCursorPos(window, &lastX, &lastY);
    auto last = std::chrono::steady_clock::now();
    int shown = 0, failureStep = 0;
    bool rebuildNeeded = false;

    while (!glfwWindowShouldClose(window) && (o.frames == 0 || shown < o.frames)) {
        if (o.exerciseWindow) {  // test hook: shrink, grow and iconify the window while running
            if (shown == 2) glfwSetWindowSize(window, int(width / 2), int(height / 3));
            if (shown == 3) glfwSetWindowSize(window, int(width + 64), int(height + 32));
            if (shown == 4) glfwIconifyWindow(window);
            if (shown == 4) glfwRestoreWindow(window);
            static bool surfaceReplaced = false;
            if (shown == 5 && !std::exchange(surfaceReplaced, true))
                presenter->recreateSurface();  // as after VK_ERROR_SURFACE_LOST_KHR
        }
        if (o.exerciseFailures && shown >= 2 && failureStep == shown - 2 && failureStep < 4) {
            // Test hook: one change the viewer must survive per frame, each as a user could make it.
            switch (failureStep++) {
                case 0: subdiv = 7, rebuildNeeded = true; break;  // beyond what refinement allows
                case 1: occlusion.iterationLimit = 20; break;     // every walk cut short
                case 2: occlusion.passes = 3; break;              // a value the renderer refuses
                default: droppedPath = "/no/such/model.glb"; break;
            }
        }
        glfwPollEvents();
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(window, &fw, &fh);
        if (fw == 0 || fh == 0) {  // minimised: nothing to draw until it comes back
            glfwWaitEventsTimeout(0.1);
            continue;
        }
        if (!droppedPath.empty()) {
            try {
                Loaded next;
                load(next, droppedPath, "", "");
                rebuild(next, context, subdiv, ground, width, height);
                l = std::move(next);
                orbit.frame(l.p().lo, l.p().hi);
                time = l.p().start();
                message.clear();
            } catch (const InputError& e) {
                say(e.what());
            } catch (const DeviceLimitError& e) {
                say(e.what());
            }
            droppedPath.clear();
        }
        if (rebuildNeeded) {
            try {
                rebuild(l, context, subdiv, ground, width, height);
                built = {subdiv, ground};
                message.clear();
            } catch (const InputError& e) {
                say(e.what());
            } catch (const DeviceLimitError& e) {
                say(e.what());
            }
            subdiv = built.first;  // what is drawn (the request when it worked)
            ground = built.second;
            rebuildNeeded = false;
        }
        const auto now = std::chrono::steady_clock::now();
        const float dt = std::chrono::duration<float>(now - last).count();
        last = now;
        if (l.p().animation >= 0) {
            const Animation& a = l.p().scene.animations[l.p().animation];
            if (playing) time += dt * speed;
            if (time > a.end) time = a.start + std::fmod(time - a.start, std::max(a.end - a.start, 1e-3f));
        }

        // Orbit camera (ignored while the mouse is over the panel).
        double x = 0, y = 0;
        glfwGetCursorPos(window, &x, &y);
        const ImGuiIO& io = ImGui::GetIO();
        if (!io.WantCaptureMouse) {
            const float mx = float(x - lastX), my = float(y - lastY);
            if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
                orbit.yaw -= 0.005f * mx;
                orbit.pitch = glm::clamp(orbit.pitch + 0.005f * my, -1.5f, 1.5f);
            }
            if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS) {
                const Camera c = orbit.camera(1.0f);
                const glm::vec3 right(c.view[0][0], c.view[1][0], c.view[2][0]);
                const glm::vec3 up(c.view[0][1], c.view[1][1], c.view[2][1]);
                orbit.target += orbit.distance * 0.0015f * (-mx * right + my * up);
            }
        }
        lastX = x;
        lastY = y;
        if (scrolled != 0.0) {
            orbit.distance *= std::pow(0.9f, float(scrolled));
            scrolled = 0.0;
        }
        if (!io.WantCaptureKeyboard) {
            static bool spaceDown = false, fDown = false;
            const bool space = glfwGetKey(window, GLFW_KEY_SPACE) == GLFW_PRESS;
            const bool f = glfwGetKey(window, GLFW_KEY_F) == GLFW_PRESS;
            if (space && !spaceDown) playing = !playing;
            if (f && !fDown) orbit.frame(l.p().lo, l.p().hi);
            spaceDown = space;
            fDown = f;
        }

        // A setting the renderer refuses (brute force above its limit, a walk the device cut
        // short) becomes a message, and the last settings that worked are restored.
        const auto inputs = [&]() {
            FrameInputs in;
            in.palette = l.p().paletteAt(time);
            in.morphWeights = l.p().morphWeightsAt(time);
            in.camera = orbit.camera(float(width) / float(height));
            in.mode = modes[mode];
            in.occlusion = occlusion;
            in.occlusion.method = methods[method];
            in.occlusion.directions = uint32_t(directions);
            in.occlusion.indirect = uint32_t(indirect);
            if (in.occlusion.method == Method::DepthMaps) in.boundingSphere = l.p().boundingSphereAt(time);
            in.occlusion.kernel = kernels[kernel];
            in.occlusion.facing = facings[facing];
            in.occlusion.walk = Walk(walk);
            in.occlusion.coarseReceivers = coarseReceiversFor(receiverModes[receivers], l.p().refinement);
            in.clusterLevel = uint32_t(clusterLevel);
            in.textures = textures;
            in.reuseOcclusion = true;  // paused or orbiting: only the shade pass runs
            return in;
        };
        const auto tryRender = [&]() {
            try {
                l.renderer->render(inputs(), timing);
                l.renderer->checkWalksComplete();
                return true;
            } catch (const InputError& e) {
                say(e.what());
            } catch (const DeviceLimitError& e) {
                say(e.what());
            } catch (const WalkCutShortError& e) {  // any other DeviceError (a lost device) ends the viewer
                say(e.what());
            }
            return false;
        };
        if (tryRender()) {
            lastGood = {occlusion, kernel, facing, receivers, method, directions, indirect, walk};
        } else {  // back to what worked; should even that fail at this pose, the message stays up
            std::tie(occlusion, kernel, facing, receivers, method, directions, indirect, walk) =
                std::tie(lastGood.occlusion, lastGood.kernel, lastGood.facing, lastGood.receivers, lastGood.method,
                         lastGood.directions, lastGood.indirect, lastGood.walk);
            tryRender();
        }
        double frameMs = 0.0;
        for (const auto& s : l.renderer->passTimes()) frameMs += s.milliseconds;
        history.push_back(float(frameMs));
        if (history.size() > 120) history.pop_front();

        ImGui_ImplVulkan_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
        ImGui::SetNextWindowSize(ImVec2(330, 0), ImGuiCond_FirstUseEver);
        ImGui::Begin("dao");
        ImGui::TextWrapped("%s", l.name.c_str());
        ImGui::Text("meshes %zu  instances %zu  parts %zu", l.p().scene.meshes.size(), l.p().cage.instances.size(), l.p().cage.parts.size());
        ImGui::Text("cage %zu  refined %u  disks %u", l.p().cage.vertices.size(), l.p().refinement.vertexCount(), l.p().hierarchy.leafCount());
        ImGui::Text("nodes %zu  levels %zu", l.p().hierarchy.nodes.size(), l.p().hierarchy.levels.size());
        if (!message.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", message.c_str());
        if (l.p().animation >= 0) {
            const Animation& a = l.p().scene.animations[l.p().animation];
            if (ImGui::BeginCombo("animation", a.name.empty() ? "(unnamed)" : a.name.c_str())) {
                for (size_t i = 0; i < l.p().scene.animations.size(); ++i)
                    if (ImGui::Selectable(l.p().scene.animations[i].name.c_str(), int(i) == l.p().animation)) {
                        l.prepared->animation = int(i);
                        l.anim = std::to_string(i);
                        time = l.p().scene.animations[i].start;
                    }
                ImGui::EndCombo();
            }
            ImGui::Checkbox("play (space)", &playing);
            ImGui::SliderFloat("time", &time, a.start, a.end, "%.2f s");
            ImGui::SliderFloat("speed", &speed, 0.0f, 3.0f);
        }
        if (ImGui::SliderInt("subdivision", &subdiv, 0, 4)) rebuildNeeded = true;
        if (ImGui::Checkbox("ground plane", &ground)) rebuildNeeded = true;
        ImGui::Combo("mode", &mode, modeNames, 6);
        ImGui::Checkbox("textures", &textures);
        if (ImGui::CollapsingHeader("materials")) {
            if (l.p().scene.materials.empty()) ImGui::TextUnformatted("(none: the default white)");
            for (size_t i = 0; i < l.p().scene.materials.size(); ++i) {
                const Material& m = l.p().scene.materials[i];
                const glm::vec4& f = m.baseColorFactor;
                ImGui::ColorButton(("##factor" + std::to_string(i)).c_str(), ImVec4(f.r, f.g, f.b, 1.0f),
                                   ImGuiColorEditFlags_NoTooltip | ImGuiColorEditFlags_NoPicker, ImVec2(12, 12));
                ImGui::SameLine();
                const Image* image = m.baseColorTexture >= 0 ? &l.p().scene.images[size_t(l.p().scene.textures[size_t(m.baseColorTexture)].image)] : nullptr;
                if (image)
                    ImGui::Text("%s: texture %ux%u (TEXCOORD_%d)", m.name.empty() ? "(unnamed)" : m.name.c_str(), image->width,
                                image->height, m.texCoord);
                else
                    ImGui::Text("%s: factor only", m.name.empty() ? "(unnamed)" : m.name.c_str());
            }
        }
        if (modes[mode] == DAO_MODE_CLUSTERS) ImGui::SliderInt("cluster level", &clusterLevel, 0, int(l.p().hierarchy.levels.size()) - 1);
        ImGui::Combo("method", &method, methodNames, 2);
        ImGui::SliderInt("indirect bounces", &indirect, 0, 2);  // colour bleeding from the disks
        if (methods[method] == Method::DepthMaps) {  // the outside-in baseline: none of the disks' settings apply
            ImGui::SliderInt("directions", &directions, 1, 2048, "%d", ImGuiSliderFlags_Logarithmic);
            ImGui::Text("depth maps of %u x %u texels", occlusion.depthMapResolution, occlusion.depthMapResolution);
        } else {
            ImGui::SliderInt("passes", &occlusion.passes, 1, 2);
            if (occlusion.passes == 2) ImGui::SliderFloat("blend", &occlusion.blend, 0.0f, 1.0f);
            ImGui::Combo("kernel", &kernel, kernelNames, 2);
            ImGui::Combo("facing", &facing, facingNames, 4);
            ImGui::SliderFloat("tau", &occlusion.threshold, 1.0f, 64.0f, "%.1f", ImGuiSliderFlags_Logarithmic);
            ImGui::SliderFloat("horizon scale", &occlusion.horizonScale, 0.0f, 1.0f);
            ImGui::SliderFloat("edge scale", &occlusion.edgeScale, 0.0f, 1.0f);
            // A tau per receiver from its darkness over the clip (on by default; taken once per
            // model, before its first frame that needs it: a pause of up to a few seconds on a large model).
            bool perReceiver = occlusion.darkThreshold > 0.0f;
            if (ImGui::Checkbox("tau per receiver (dark tau)", &perReceiver))
                occlusion.darkThreshold = perReceiver ? 2.0f * occlusion.threshold : 0.0f;
            if (perReceiver) {
                ImGui::SliderFloat("dark tau", &occlusion.darkThreshold, 1.0f, 64.0f, "%.1f", ImGuiSliderFlags_Logarithmic);
                ImGui::DragFloatRange2("darkness ramp", &occlusion.darkFrom, &occlusion.darkTo, 0.005f, 0.0f, 1.0f, "%.2f");
            }
            ImGui::SliderFloat("near field", &occlusion.nearField, 0.0f, 32.0f);
            ImGui::Checkbox("clamp per bin or cell", &occlusion.directional);
            const char* coverageNames[] = {"auto", "bins", "cells"};  // the order of enum class Coverage
            int coverage = int(occlusion.coverage);
            if (ImGui::Combo("coverage", &coverage, coverageNames, 3)) occlusion.coverage = Coverage(coverage);
            // The least footprint: auto (by the scene: cellFootprintFor) or the slider's.
            bool autoFootprint = occlusion.cellFootprint == kCellFootprintAuto;
            if (ImGui::Checkbox("auto footprint", &autoFootprint))
                occlusion.cellFootprint = autoFootprint ? kCellFootprintAuto : cellFootprintFor(occlusion, l.p().hierarchy.layered());
            if (!autoFootprint) ImGui::SliderFloat("cell footprint", &occlusion.cellFootprint, 0.0f, 0.5f);
            const char* clusterNormalsNames[] = {"mean", "limit", "shadow"};  // the order of enum class ClusterNormals
            int clusterNormals = int(occlusion.clusterNormals);
            if (ImGui::Combo("cluster normals", &clusterNormals, clusterNormalsNames, 3))
                occlusion.clusterNormals = ClusterNormals(clusterNormals);
            ImGui::Checkbox("horizon culling", &occlusion.horizonCull);
            ImGui::Combo("walk", &walk, walkNames, 3);
            ImGui::SliderFloat("LOD band", &occlusion.lodBand, 0.0f, 0.5f);
            ImGui::Combo("receivers", &receivers, receiverNames, 3);
            ImGui::Checkbox("brute force", &occlusion.brute);
        }
        ImGui::Separator();
        ImGui::Text("%s timing", timing == Timing::Isolated ? "isolated (CPU device)" : "GPU timestamps");
        for (const auto& s : l.renderer->passTimes()) ImGui::Text("%-11s %8.2f ms", s.name.c_str(), s.milliseconds);
        std::vector<float> values(history.begin(), history.end());
        ImGui::PlotLines("frame ms", values.data(), int(values.size()), 0, nullptr, 0.0f, FLT_MAX, ImVec2(0, 60));
        ImGui::End();
        ImGui::Render();

        const VkExtent2D extent{l.renderer->target().width(), l.renderer->target().height()};
        if (presenter->present(l.renderer->target().colorImage(), extent,
                               [](VkCommandBuffer cmd) { ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd); }))
            ++shown;
    }
    vkDeviceWaitIdle(context.device);
    if (!o.screenshot.empty()) writePng(o.screenshot, width, height, l.renderer->pixels());
    presenter.reset();
    l.renderer.reset();
    if (o.validate && context.validationMessageCount() > 0) {
        std::fprintf(stderr, "error: %u Vulkan validation message(s) reported\n", context.validationMessageCount());
        return tool::kValidation;
    }
    return tool::kOk;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"dao-viewer: animated viewer with dynamic ambient occlusion.\n"
                 "Left drag rotates, right/middle drag pans, wheel zooms, F frames, space plays/pauses;\n"
                 "drop a .glb/.gltf on the window to open it. Without MODEL it shows a built-in scene."};
    app.add_option("model", o.model, "glTF 2.0 model (.gltf or .glb)");
    app.add_option("--scene", o.scene, "built-in scene when no MODEL (tube, sphere-plane, merged-sphere-plane, open-tube, ball-bowl, hand, bleeding)");
    app.add_option("--anim", o.anim, "animation by name or index");
    app.add_option("--subdiv", o.subdiv, "refinement level")->capture_default_str();
    app.add_option("--size", o.size, "window and render size WxH")->capture_default_str();
    app.add_option("--frames", o.frames, "exit after N shown frames (0 = run until closed)");
    app.add_option("--screenshot", o.screenshot, "write the last frame as PNG on exit");
    app.add_flag("--no-vsync", o.noVsync, "present without waiting for vertical sync");
    app.add_flag("--exercise-window", o.exerciseWindow, "test hook: resize and iconify the window and replace its surface during the run");
    app.add_flag("--exercise-failures", o.exerciseFailures,
                 "test hook: from frame 2, ask for a subdivision too large, walks cut short, 3 passes and a missing dropped "
                 "file, one per frame, and print each message the panel shows");
    app.add_option("--method", o.method, "disks | depthmaps (the outside-in baseline; also a choice in the panel)")
        ->capture_default_str();
    app.add_option("--directions", o.directions, "depth maps per frame with --method depthmaps")->capture_default_str();
    app.add_option("--walk", o.walk, std::string(tool::kWalkHelp) + "; also a choice in the panel")->capture_default_str();
    app.add_option("--coverage", o.coverage, std::string(tool::kCoverageHelp) + "; also a choice in the panel")
        ->capture_default_str();
    app.add_option("--cluster-normals", o.clusterNormals, std::string(tool::kClusterNormalsHelp) + "; also a choice in the panel")
        ->capture_default_str();
    app.add_option("--indirect", o.indirect, "bounces of indirect light (0, 1 or 2; also in the panel)")
        ->capture_default_str()
        ->check(CLI::Range(0, 2));
    app.add_option("--device", o.device, "Vulkan device: index or name substring");
    app.add_flag("--validate", o.validate, "Khronos validation + synchronization validation; any message fails (exit 4)");
    tool::addAllowExternalFiles(app, o.allowExternalFiles);
    if (const std::optional<int> done = tool::parseCommandLine(app, argc, argv)) return *done;
    return tool::run([&] { return run(o); }, [&] {
        if (!o.screenshot.empty()) removeFile(o.screenshot);
    });
}
