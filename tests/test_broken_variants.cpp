// dao-render on generated broken variants of one small, real skinned glTF (a capped cylinder on a
// chain of three joints, bent by one animation): truncated and byte-flipped copies of its GLB,
// and one variant per structural defect (forged counts and offsets, broken indices, joints,
// skins, node graphs, weights, topology, primitive modes, scenes, animations). Each variant
// declares its outcome and is checked against it:
//   Reject: exit 1, one stderr line "error: ..." containing the declared text, no output left;
//   Render: exit 0 (a documented repair), the PNG and the PLY written;
//   Either: (random byte flips only) one of the two.
// Never a signal, a hang (timeout's 124), another exit code or a huge allocation.
// docs/reliability_variants.md lists the families and their outcomes.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/scene.h"
#include "dao/prepared_scene.h"
#include "arm_model.h"
#include "compressed_arm.h"
#include "gltf_builder.h"
#include "test_support.h"

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

using namespace dao::test::arm;

// ---------------------------------------------------------------------------------------------
// Variants and their runs through dao-render

enum class Expect { Render, Reject, Either };

struct Variant {
    std::string name;
    Expect expect = Expect::Reject;
    std::string message;  // Reject: a part of the error line saying what is wrong
    std::vector<char> file;
    std::string extension = ".glb";
    int subdiv = 1;
};

Variant fromArm(std::string name, Expect expect, std::string message, const std::function<void(Arm&)>& edit,
                int subdiv = 1) {
    Arm a = baseArm();
    edit(a);
    return {std::move(name), expect, std::move(message), serialise(a).glb(), ".glb", subdiv};
}

Variant fromDoc(std::string name, Expect expect, std::string message, const std::function<void(Gltf&)>& edit) {
    Gltf g = serialise(baseArm());
    edit(g);
    return {std::move(name), expect, std::move(message), g.glb()};
}

// Runs every variant through dao-render in a fresh folder and checks it; prints the summary.
class Runner {
public:
    explicit Runner(const std::string& label) : label_(label) {
        dir_ = fs::path(testing::TempDir()) / ("dao_broken_" + label + "_" + std::to_string(getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    ~Runner() {
        std::printf("[          ] %s: %zu variants, %zu rendered, %zu refused; largest run %.0f MiB (%s)\n",
                    label_.c_str(), variants_, rendered_, refused_, double(maxRssKb_) / 1024.0, maxRssName_.c_str());
        fs::remove_all(dir_);
    }

    void check(const Variant& v) {
        ++variants_;
        const fs::path model = dir_ / ("model" + v.extension), png = dir_ / "out.png", ply = dir_ / "out.ply",
                       err = dir_ / "stderr.txt";
        fs::remove(png);
        fs::remove(ply);
        {
            std::ofstream f(model, std::ios::binary);
            f.write(v.file.data(), std::streamsize(v.file.size()));
        }
        // --time 0.5 poses the elbow halfway through the swing; the rest is the cheapest render.
        const std::string cmd = "timeout 60 " + std::string(DAO_RENDER_EXE) + " '" + model.string() +
                                "' --validate --time 0.5 --size 32x32 --subdiv " + std::to_string(v.subdiv) +
                                " --threshold 1 --dark-threshold 0 --near-field 0 --bins 0 --out '" + png.string() + "' --export-ply '" +
                                ply.string() + "' >/dev/null 2>'" + err.string() + "'";
        // fork + wait4 rather than std::system: wait4 reports the peak memory of this run alone
        // (sh's, timeout's and dao-render's, the largest of them).
        const pid_t pid = fork();
        if (pid == 0) {
            execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
        ASSERT_GT(pid, 0) << "fork failed";
        int status = 0;
        rusage usage{};
        ASSERT_EQ(wait4(pid, &status, 0, &usage), pid);
        if (usage.ru_maxrss > maxRssKb_) {
            maxRssKb_ = usage.ru_maxrss;
            maxRssName_ = v.name;
        }
        ASSERT_TRUE(WIFEXITED(status)) << "the shell was killed by signal " << WTERMSIG(status);
        const int code = WEXITSTATUS(status);
        std::ifstream in(err);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const bool wrote = fs::exists(png) && fs::exists(ply), leftNothing = !fs::exists(png) && !fs::exists(ply);
        rendered_ += code == 0;
        refused_ += code == 1;
        if (std::getenv("DAO_VARIANTS_VERBOSE"))
            std::printf("[          ] %-60s exit %d %s", v.name.c_str(), code, text.empty() ? "\n" : text.c_str());

        std::vector<std::string> problems;
        const bool oneErrorLine = text.rfind("error: ", 0) == 0 && text.find('\n') == text.size() - 1;
        if (code == 124)
            problems.push_back("timed out (a hang?)");
        else if (code >= 128)
            problems.push_back("killed by signal " + std::to_string(code - 128));
        else if (code == 0 && v.expect == Expect::Reject)
            problems.push_back("rendered, expected a refusal saying '" + v.message + "'");
        else if (code == 0 && !wrote)
            problems.push_back("exit 0 without both output files");
        else if (code == 1 && v.expect == Expect::Render)
            problems.push_back("refused, expected it to render");
        else if (code == 1 && !oneErrorLine)
            problems.push_back("stderr is not one line starting with 'error: '");
        else if (code == 1 && !leftNothing)
            problems.push_back("a refused run left an output file");
        else if (code == 1 && v.expect == Expect::Reject && text.find(v.message) == std::string::npos)
            problems.push_back("the message does not say '" + v.message + "'");
        else if (code != 0 && code != 1)
            problems.push_back("exit code " + std::to_string(code));
        if (usage.ru_maxrss >= kMaxRssKb)
            problems.push_back("peak memory " + std::to_string(usage.ru_maxrss / 1024) + " MiB");
        for (const std::string& p : problems) ADD_FAILURE() << v.name << ": " << p << "; stderr: " << text;
    }

private:
    // A run that renders peaks at about 115 MiB (lavapipe and the validation layers), the largest
    // refusal (2^22 positions without a buffer view) at 200 MiB; a forged count that reached an
    // allocation would take gigabytes.
    static constexpr long kMaxRssKb = 1024 * 1024;

    std::string label_;
    fs::path dir_;
    size_t variants_ = 0, rendered_ = 0, refused_ = 0;
    long maxRssKb_ = 0;
    std::string maxRssName_;
};

// ---------------------------------------------------------------------------------------------
// The structured variants, family by family

std::vector<Variant> bufferVariants() {
    using E = Expect;
    std::vector<Variant> v;
    const auto count = [](Gltf& g, int accessor, uint64_t n) { g.accessor(accessor)["count"] = n; };
    v.push_back(fromDoc("POSITION count one past its view", E::Reject,
                        "accessor 0 (POSITION of mesh 0 primitive 0) reads past the end of buffer view 0",
                        [&](Gltf& g) { count(g, kPosition, 63); }));
    v.push_back(fromDoc("POSITION byteOffset 4 inside a tight view", E::Reject,
                        "accessor 0 (POSITION of mesh 0 primitive 0) reads past the end of buffer view 0",
                        [](Gltf& g) { g.accessor(kPosition)["byteOffset"] = 4; }));
    v.push_back(fromDoc("accessor byteOffset 2^53", E::Reject,
                        "accessor 2 (WEIGHTS_0 of mesh 0 primitive 0) reads past the end of buffer view 2",
                        [](Gltf& g) { g.accessor(kWeights)["byteOffset"] = uint64_t(1) << 53; }));
    for (const uint64_t n : {uint64_t(1) << 31, (uint64_t(1) << 32) - 1, uint64_t(1) << 53})
        v.push_back(fromDoc("POSITION count " + std::to_string(n), E::Reject,
                            "accessor 0 (POSITION of mesh 0 primitive 0) claims an absurd count",
                            [&](Gltf& g) { count(g, kPosition, n); }));
    v.push_back(fromDoc("indices count 2^32-1", E::Reject,
                        "accessor 3 (indices of mesh 0 primitive 0) claims an absurd count",
                        [&](Gltf& g) { count(g, kIndices, 0xFFFFFFFFu); }));
    v.push_back(fromDoc("inverseBindMatrices count 2^31", E::Reject,
                        "accessor 4 (inverseBindMatrices of skin 0) claims",
                        [&](Gltf& g) { count(g, kInverseBind, uint64_t(1) << 31); }));
    v.push_back(fromDoc("POSITION count 0", E::Reject, "accessor 0 (POSITION of mesh 0 primitive 0) has no elements",
                        [&](Gltf& g) { count(g, kPosition, 0); }));
    v.push_back(fromDoc("animation input count 0", E::Reject,
                        "accessor 5 (animation input of animation 0 sampler 0) has no elements",
                        [&](Gltf& g) { count(g, kKeyTimes, 0); }));
    // Without a buffer view an accessor reads as zeros; the loader caps such counts at 2^22.
    v.push_back(fromDoc("POSITION without buffer view, count 2^22+1", E::Reject,
                        "accessor 0 (POSITION of mesh 0 primitive 0) has no buffer view and an absurd count",
                        [&](Gltf& g) {
                            g.accessor(kPosition).erase("bufferView");
                            count(g, kPosition, (1u << 22) + 1);
                        }));
    v.push_back(fromDoc("POSITION without buffer view, count 2^22", E::Reject,
                        "JOINTS_0 has a different count than POSITION", [&](Gltf& g) {
                            g.accessor(kPosition).erase("bufferView");
                            count(g, kPosition, 1u << 22);
                        }));
    v.push_back(
        fromDoc("sparse count 1000 on 62 positions", E::Reject,
                "accessor 0 (POSITION of mesh 0 primitive 0) has a sparse count of 1000 for 62 elements", [](Gltf& g) {
                    g.accessor(kPosition)["sparse"] = {{"count", 1000},
                                                       {"indices", {{"bufferView", kIndices}, {"componentType", 5123}}},
                                                       {"values", {{"bufferView", kPosition}}}};
                }));
    v.push_back(fromDoc("buffer view past its buffer", E::Reject,
                        "buffer view 1 (offset 2948, length 248) lies outside buffer 0 (2956 bytes)",
                        [](Gltf& g) { g.view(kJoints)["byteOffset"] = g.bin.size() - 8; }));
    v.push_back(fromDoc("buffer view byteLength 2^53", E::Reject,
                        "buffer view 0 (offset 0, length 9007199254740992) lies outside buffer 0",
                        [](Gltf& g) { g.view(kPosition)["byteLength"] = uint64_t(1) << 53; }));
    v.push_back(fromDoc("buffer view byteOffset 2^64-16", E::Reject,
                        "buffer view 2 (offset 18446744073709551600, length 992) lies outside buffer 0",
                        [](Gltf& g) { g.view(kWeights)["byteOffset"] = uint64_t(-16); }));
    v.push_back(fromDoc("buffer view byteStride 256", E::Reject, "buffer view 0 has byteStride 256",
                        [](Gltf& g) { g.view(kPosition)["byteStride"] = 256; }));
    v.push_back(fromDoc("buffer view byteStride 4 for VEC3 floats", E::Reject,
                        "accessor 0 (POSITION of mesh 0 primitive 0) has byte stride 4 for 12-byte elements",
                        [](Gltf& g) { g.view(kPosition)["byteStride"] = 4; }));
    v.push_back(fromDoc("accessor in buffer view 99", E::Reject,
                        "accessor 2 (WEIGHTS_0 of mesh 0 primitive 0) refers to buffer view 99, but there are 7",
                        [](Gltf& g) { g.accessor(kWeights)["bufferView"] = 99; }));
    v.push_back(fromDoc("buffer view of buffer 7", E::Reject, "buffer view 2 refers to buffer 7, but there are 1",
                        [](Gltf& g) { g.view(kWeights)["buffer"] = 7; }));
    v.push_back(fromDoc("buffer byteLength past the BIN chunk", E::Reject,
                        "buffer 0 declares byteLength 2960, but the GLB's BIN chunk holds 2956 bytes",
                        [](Gltf& g) { g.doc["buffers"][0]["byteLength"] = g.bin.size() + 4; }));
    v.push_back(fromDoc("buffer byteLength 2^53", E::Reject, "buffer 0 declares byteLength 9007199254740992",
                        [](Gltf& g) { g.doc["buffers"][0]["byteLength"] = uint64_t(1) << 53; }));
    v.push_back(fromDoc("buffer with a missing external file", E::Reject, "File not found : missing_buffer.bin",
                        [](Gltf& g) { g.doc["buffers"][0]["uri"] = "missing_buffer.bin"; }));
    // External files outside the model's folder (docs/RELIABILITY.md, "Threat model").
    for (const auto& [uri, why] : std::vector<std::pair<std::string, std::string>>{
             {"../../../../../../../../etc/passwd", "leaves the model's folder"},
             {"%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "leaves the model's folder"},
             {"/etc/passwd", "is an absolute path"},
             {"/dev/zero", "is an absolute path"},
             {"file:///etc/passwd", "uses the scheme \"file:\""},
             {"https://example.com/arm.bin", "uses the scheme \"https:\""},
             {"arm%zz.bin", "is not a valid percent-encoded URI"}}) {
        const std::string u = uri;
        v.push_back(fromDoc("buffer uri " + uri, E::Reject, "buffer 0 uri \"" + uri + "\" " + why,
                            [u](Gltf& g) { g.doc["buffers"][0]["uri"] = u; }));
    }
    v.push_back(fromDoc("image uri out of the folder", E::Reject, "image 0 uri \"../../etc/passwd\" leaves the model's folder",
                        [](Gltf& g) { g.doc["images"] = nlohmann::json::array({{{"uri", "../../etc/passwd"}}}); }));
    // The same document as .gltf, its buffer a base64 data: URI: intact, then with invalid base64.
    Gltf embedded = serialise(baseArm());
    embedded.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + dao::test::base64(embedded.bin);
    const std::string text = embedded.doc.dump();
    v.push_back({".gltf with a data: URI buffer", E::Render, "", {text.begin(), text.end()}, ".gltf"});
    embedded.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,!!not*base64!!";
    const std::string bad = embedded.doc.dump();
    v.push_back({".gltf with a data: URI that is not base64",
                 E::Reject,
                 "buffer 0 has a data: URI whose payload is not valid base64",
                 {bad.begin(), bad.end()},
                 ".gltf"});
    embedded.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAAA";
    const std::string small = embedded.doc.dump();
    v.push_back({".gltf with a data: URI shorter than byteLength",
                 E::Reject,
                 "buffer 0 has a data: URI of 3 bytes, but declares byteLength 2956",
                 {small.begin(), small.end()},
                 ".gltf"});
    v.push_back(fromDoc("accessor without type", E::Reject, "accessor 2 has no \"type\"",
                        [](Gltf& g) { g.accessor(kWeights).erase("type"); }));
    v.push_back(fromDoc("indices accessor 99", E::Reject, "mesh 0 primitive 0 refers to indices accessor 99",
                        [](Gltf& g) { g.primitive()["indices"] = 99; }));
    v.push_back(fromDoc("indices accessor without buffer view", E::Reject,
                        "accessor 3 (indices of mesh 0 primitive 0) has no buffer view",
                        [](Gltf& g) { g.accessor(kIndices).erase("bufferView"); }));
    return v;
}

// Edits of the GLB container's header fields.
std::vector<Variant> containerVariants() {
    using E = Expect;
    std::vector<Variant> v;
    const auto edit = [](std::vector<char> glb, size_t at, uint32_t value) {
        std::memcpy(glb.data() + at, &value, 4);
        return glb;
    };
    const std::vector<char> glb = baseGlb();
    const size_t binHeader = jsonEnd(glb);
    uint32_t binLength;
    std::memcpy(&binLength, glb.data() + binHeader, 4);
    v.push_back({"GLB version 1", E::Reject, "GLB version 1, but dao reads only version 2", edit(glb, 4, 1)});
    v.push_back({"GLB length field 4 bytes past the file", E::Reject,
                 "truncated GLB: the header declares 4420 bytes, the file has 4416",
                 edit(glb, 8, uint32_t(glb.size() + 4))});
    v.push_back({"JSON chunk length past the file", E::Reject,
                 "the GLB's JSON chunk (4416 bytes at offset 20) runs past", edit(glb, 12, uint32_t(glb.size()))});
    v.push_back({"first chunk not JSON", E::Reject, "the first GLB chunk has type 0x4E4F534B, not JSON",
                 edit(glb, 16, 0x4E4F534B)});
    // A BIN chunk claiming the 8 bytes its own header takes, with buffer 0 claiming them too: a
    // reader that forgets the chunk header reads 8 bytes past the end of the file.
    Gltf g = serialise(baseArm());
    g.doc["buffers"][0]["byteLength"] = g.bin.size() + 8;
    std::vector<char> forged = g.glb();
    v.push_back({"BIN chunk and buffer 8 bytes past the file", E::Reject,
                 "BIN chunk (2964 bytes at offset 1460) runs 8 bytes past the end",
                 edit(forged, jsonEnd(forged), uint32_t(g.bin.size() + 8))});
    v.push_back({"BIN chunk length 0", E::Reject, "the GLB's BIN chunk is empty", edit(glb, binHeader, 0)});
    return v;
}

// Edits of the JSON text itself.
std::vector<Variant> jsonVariants() {
    using E = Expect;
    std::vector<Variant> v;
    // "extras" nested `depth` arrays deep, spliced into the text (nlohmann::json recurses too).
    const auto nested = [](size_t depth) {
        Gltf g = serialise(baseArm());
        g.doc["extras"] = "@";
        std::string json = g.doc.dump();
        json.replace(json.find("\"@\""), 3, std::string(depth, '[') + std::string(depth, ']'));
        return dao::test::makeGlb(json, g.bin);
    };
    v.push_back({"extras nested 100 deep", E::Render, "", nested(100)});
    v.push_back({"extras nested 100000 deep", E::Reject, "the JSON nests arrays and objects more than 512 deep",
                 nested(100000)});
    const std::vector<uint8_t> bin = serialise(baseArm()).bin;
    v.push_back({"JSON is an array", E::Reject, "the JSON document is not an object", dao::test::makeGlb("[]", bin)});
    v.push_back({"JSON cut short", E::Reject, "invalid JSON: parse error at line 1, column 101",
                 dao::test::makeGlb(serialise(baseArm()).doc.dump().substr(0, 100), bin)});
    return v;
}

std::vector<Variant> indexVariants() {
    using E = Expect;
    std::vector<Variant> v;
    v.push_back(fromArm("indices as FLOAT", E::Reject,
                        "accessor 3 (indices of mesh 0 primitive 0) has component type FLOAT",
                        [](Arm& a) { a.indexType = 5126; }));
    v.push_back(fromArm("indices as UNSIGNED_INT", E::Render, "", [](Arm& a) { a.indexType = 5125; }));
    v.push_back(fromArm("index 999 of 62 vertices", E::Reject, "index 999 (at 7) is not below the vertex count 62",
                        [](Arm& a) { a.indices[7] = 999; }));
    v.push_back(fromArm("359 triangle indices", E::Reject, "359 triangle indices, not a multiple of 3",
                        [](Arm& a) { a.indices.pop_back(); }));
    return v;
}

std::vector<Variant> skinVariants() {
    using E = Expect;
    std::vector<Variant> v;
    v.push_back(fromArm("joint 5 under a nonzero weight", E::Reject, "uses joint 5, but it is drawn with a skin of 3",
                        [](Arm& a) { a.joints[20].y = 5; }));
    v.push_back(fromArm("joint 200 under a zero weight (reset to 0)", E::Render, "", [](Arm& a) {
        a.joints[20].z = 200;
        a.joints[21].w = 200;
    }));
    v.push_back(fromArm("JOINTS_0 as UNSIGNED_SHORT", E::Render, "", [](Arm& a) { a.shortJoints = true; }));
    v.push_back(fromArm("UNSIGNED_SHORT joint 300 under a nonzero weight", E::Reject, "uses joint 300", [](Arm& a) {
        a.shortJoints = true;
        a.joints[30].x = 300;
    }));
    v.push_back(fromDoc("skin joint node 99", E::Reject, "skin 0 refers to joint node 99",
                        [](Gltf& g) { g.skin()["joints"][1] = 99; }));
    v.push_back(fromDoc("skin with an empty joint list", E::Reject, "skin 0 has no joints",
                        [](Gltf& g) { g.skin()["joints"] = Json::array(); }));
    v.push_back(fromDoc("skin without joints", E::Reject, "skin 0 has no \"joints\"",
                        [](Gltf& g) { g.skin().erase("joints"); }));
    v.push_back(fromArm("2 inverse bind matrices for 3 joints", E::Reject,
                        "skin 0 has fewer inverse bind matrices than its 3 joints",
                        [](Arm& a) { a.inverseBind.pop_back(); }));
    v.push_back(fromArm("NaN in an inverse bind matrix", E::Reject,
                        "accessor 4 (inverseBindMatrices of skin 0) holds a non-finite value in element 1",
                        [](Arm& a) { a.inverseBind[1][3][1] = NAN; }));
    v.push_back(fromDoc("skin without inverseBindMatrices (identity)", E::Render, "",
                        [](Gltf& g) { g.skin().erase("inverseBindMatrices"); }));
    v.push_back(fromDoc("JOINTS_0 without WEIGHTS_0", E::Reject, "has only one of JOINTS_0 and WEIGHTS_0",
                        [](Gltf& g) { g.primitive()["attributes"].erase("WEIGHTS_0"); }));
    v.push_back(fromDoc("skinned primitive without JOINTS_0/WEIGHTS_0 (rigid on joint 0)", E::Render, "", [](Gltf& g) {
        g.primitive()["attributes"].erase("WEIGHTS_0");
        g.primitive()["attributes"].erase("JOINTS_0");
    }));
    return v;
}

std::vector<Variant> weightVariants() {
    using E = Expect;
    std::vector<Variant> v;
    v.push_back(fromArm("NaN weight", E::Reject,
                        "accessor 2 (WEIGHTS_0 of mesh 0 primitive 0) holds a non-finite value in element 13",
                        [](Arm& a) { a.weights[13].x = NAN; }));
    v.push_back(fromArm("infinite weight", E::Reject,
                        "accessor 2 (WEIGHTS_0 of mesh 0 primitive 0) holds a non-finite value in element 13",
                        [](Arm& a) { a.weights[13].y = INFINITY; }));
    v.push_back(fromArm("weight -0.5", E::Reject, "mesh 0 primitive 0: vertex 13 has a negative weight",
                        [](Arm& a) { a.weights[13] = glm::vec4(1.5f, -0.5f, 0, 0); }));
    v.push_back(fromArm("weight -1e-5 (rounding, clamped to 0)", E::Render, "",
                        [](Arm& a) { a.weights[13] = glm::vec4(1.0f, -1e-5f, 0, 0); }));
    v.push_back(fromArm("all weights zero (rigid on joint 0)", E::Render, "",
                        [](Arm& a) { std::fill(a.weights.begin(), a.weights.end(), glm::vec4(0.0f)); }));
    v.push_back(fromArm("weights summing to 3 (renormalised)", E::Render, "", [](Arm& a) {
        for (glm::vec4& w : a.weights) w *= 3.0f;
    }));
    return v;
}

std::vector<Variant> nodeVariants() {
    using E = Expect;
    std::vector<Variant> v;
    v.push_back(fromDoc("scene lists node 99", E::Reject, "scene 0 refers to node 99",
                        [](Gltf& g) { g.doc["scenes"][0]["nodes"].push_back(99); }));
    v.push_back(
        fromDoc("node mesh 99", E::Reject, "node 0 refers to mesh 99", [](Gltf& g) { g.node(kArmNode)["mesh"] = 99; }));
    v.push_back(
        fromDoc("node skin 99", E::Reject, "node 0 refers to skin 99", [](Gltf& g) { g.node(kArmNode)["skin"] = 99; }));
    v.push_back(fromDoc("node child 99", E::Reject, "node 3 refers to child node 99",
                        [](Gltf& g) { g.node(kWristJoint)["children"] = {99}; }));
    v.push_back(fromDoc("2-cycle outside the scene", E::Reject, "node 4 is part of a cycle", [](Gltf& g) {
        const int a = g.addNodes({Json::object(), Json::object()});
        g.node(a)["children"] = {a + 1};
        g.node(a + 1)["children"] = {a};
    }));
    v.push_back(fromDoc("joint chain closed into a cycle", E::Reject, "node 1 is part of a cycle",
                        [](Gltf& g) { g.node(kWristJoint)["children"] = {kRootJoint}; }));
    v.push_back(fromDoc("node is its own child", E::Reject, "node 3 is its own child",
                        [](Gltf& g) { g.node(kWristJoint)["children"] = {kWristJoint}; }));
    v.push_back(fromDoc("1000-node cycle", E::Reject, "node 4 is part of a cycle", [](Gltf& g) {
        const int first = int(g.doc["nodes"].size());
        for (int i = 0; i < 1000; ++i) g.addNodes({{{"children", {first + (i + 1) % 1000}}}});
    }));
    v.push_back(fromDoc("node with two parents", E::Reject, "node 3 has two parents (nodes 2 and 4)", [](Gltf& g) {
        g.addNodes({{{"children", {kWristJoint}}}});
    }));
    // 1e39 is a finite double but an infinite float.
    v.push_back(fromDoc("joint translation 1e39", E::Reject, "node 2 has an invalid translation, rotation or scale",
                        [](Gltf& g) {
                            g.node(kElbowJoint)["translation"] = {0, 1e39, 0};
                        }));
    v.push_back(fromDoc("scene lists a child node", E::Reject, "scene 0 lists node 2, which has a parent",
                        [](Gltf& g) { g.doc["scenes"][0]["nodes"].push_back(kElbowJoint); }));
    v.push_back(fromDoc("scene lists a node twice", E::Reject, "scene 0 lists node 1 twice",
                        [](Gltf& g) { g.doc["scenes"][0]["nodes"].push_back(kRootJoint); }));
    // The mesh node at the bottom of a chain of 100000 nodes: the loader and posing walk the
    // graph iteratively, so this renders like the base.
    v.push_back(fromDoc("mesh node under a 100000-node chain", E::Render, "", [](Gltf& g) {
        const int first = int(g.doc["nodes"].size()), n = 100000;
        for (int i = 0; i + 1 < n; ++i) g.addNodes({{{"children", {first + i + 1}}}});
        g.addNodes({{{"mesh", 0}, {"skin", 0}}});
        g.doc["scenes"][0]["nodes"] = {kRootJoint, first};
        g.node(kArmNode).erase("mesh");
        g.node(kArmNode).erase("skin");
    }));
    return v;
}

std::vector<Variant> geometryVariants() {
    using E = Expect;
    std::vector<Variant> v;
    v.push_back(fromArm("NaN position", E::Reject,
                        "accessor 0 (POSITION of mesh 0 primitive 0) holds a non-finite value in element 17",
                        [](Arm& a) { a.positions[17].y = NAN; }));
    v.push_back(fromArm("infinite position", E::Reject,
                        "accessor 0 (POSITION of mesh 0 primitive 0) holds a non-finite value in element 17",
                        [](Arm& a) { a.positions[17].x = -INFINITY; }));
    v.push_back(fromArm("position 1e20", E::Reject, "mesh 0 primitive 0 has a POSITION beyond +-1e15",
                        [](Arm& a) { a.positions[17].z = 1e20f; }));
    // A repeated index, two corners at one position, three collinear corners: the first two are
    // dropped (at load, at welding); the zero-area one stays and refines to zero-area faces.
    v.push_back(fromArm("degenerate triangles among good ones", E::Render, "", [](Arm& a) {
        const uint32_t n = uint32_t(a.positions.size());
        a.positions.push_back(a.positions[0]);
        a.positions.push_back(0.5f * (a.positions[0] + a.positions[1]));
        a.joints.insert(a.joints.end(), {a.joints[0], a.joints[0]});
        a.weights.insert(a.weights.end(), {a.weights[0], a.weights[0]});
        a.indices.insert(a.indices.end(), {0, 0, 1, 0, n, 2, 0, n + 1, 1});
    }));
    v.push_back(fromArm("all triangles repeat an index", E::Reject,
                        "the scene contains no triangles: mesh 0 primitive 0 has only degenerate triangles",
                        [](Arm& a) {
                            for (size_t i = 0; i < a.indices.size(); i += 3) a.indices[i + 1] = a.indices[i];
                        }));
    v.push_back(fromArm("all positions equal", E::Reject, "the scene has no drawable triangles",
                        [](Arm& a) { std::fill(a.positions.begin(), a.positions.end(), glm::vec3(1, 2, 3)); }));
    return v;
}

// Non-manifold and inconsistent topology at --subdiv 2, where OpenSubdiv refines it.
std::vector<Variant> topologyVariants() {
    using E = Expect;
    std::vector<Variant> v;
    // Adds a vertex at `p` (skinned like vertex `like`) and returns its index.
    const auto vertex = [](Arm& a, glm::vec3 p, size_t like) {
        a.positions.push_back(p);
        a.joints.push_back(a.joints[like]);
        a.weights.push_back(a.weights[like]);
        return uint32_t(a.positions.size() - 1);
    };
    v.push_back(fromArm(
        "three triangles on one edge (a fin)", E::Render, "",
        [&](Arm& a) {
            const uint32_t f = vertex(a, glm::vec3(0.8f, 0.2f, 0.0f), 0);
            a.indices.insert(a.indices.end(), {0, 12, f});
        },
        2));
    v.push_back(fromArm(
        "bow-tie vertex", E::Render, "",
        [&](Arm& a) {
            const uint32_t p = vertex(a, glm::vec3(0.6f, 0.0f, -0.2f), 0),
                           q = vertex(a, glm::vec3(0.6f, 0.0f, 0.2f), 0);
            a.indices.insert(a.indices.end(), {0, p, q});
        },
        2));
    v.push_back(fromArm(
        "one triangle wound the other way", E::Render, "", [](Arm& a) { std::swap(a.indices[31], a.indices[32]); }, 2));
    v.push_back(fromArm(
        "a duplicated triangle", E::Render, "",
        [](Arm& a) {
            a.indices.insert(a.indices.end(), {a.indices[30], a.indices[31], a.indices[32]});
        },
        2));
    v.push_back(fromArm(
        "a duplicated triangle wound the other way", E::Render, "",
        [](Arm& a) {
            a.indices.insert(a.indices.end(), {a.indices[30], a.indices[32], a.indices[31]});
        },
        2));
    v.push_back(fromArm(
        "every triangle twice", E::Render, "",
        [](Arm& a) {
            const std::vector<uint32_t> copy = a.indices;
            a.indices.insert(a.indices.end(), copy.begin(), copy.end());
        },
        2));
    return v;
}

std::vector<Variant> primitiveVariants() {
    using E = Expect;
    std::vector<Variant> v;
    v.push_back(fromDoc("primitive without POSITION", E::Reject, "mesh 0 primitive 0 has no POSITION",
                        [](Gltf& g) { g.primitive()["attributes"].erase("POSITION"); }));
    for (int mode : {0, 1, 2, 3})
        v.push_back(fromDoc("mode " + std::to_string(mode) + " only", E::Reject,
                            std::string("the scene contains no triangles: mesh 0 primitive 0 draws ") +
                                (mode == 0 ? "points" : "lines") + " (mode " + std::to_string(mode) + ")",
                            [&](Gltf& g) { g.primitive()["mode"] = mode; }));
    v.push_back(fromDoc("unknown mode 7", E::Reject, "mesh 0 primitive 0 has unknown mode 7",
                        [](Gltf& g) { g.primitive()["mode"] = 7; }));
    v.push_back(fromDoc("lines and triangles in one mesh", E::Render, "", [](Gltf& g) {
        Json lines = g.primitive();
        lines["mode"] = 1;
        g.doc["meshes"][0]["primitives"].insert(g.doc["meshes"][0]["primitives"].begin(), lines);
    }));
    v.push_back(fromDoc("scene without nodes", E::Reject,
                        "the scene contains no triangles: none of its nodes has a mesh",
                        [](Gltf& g) { g.doc["scenes"][0]["nodes"] = Json::array(); }));
    v.push_back(fromDoc("nodes but no scenes (every root shown)", E::Render, "", [](Gltf& g) {
        g.doc.erase("scenes");
        g.doc.erase("scene");
    }));
    v.push_back(fromDoc("default scene 5", E::Reject, "the default scene refers to scene 5",
                        [](Gltf& g) { g.doc["scene"] = 5; }));
    v.push_back(fromDoc("no meshes at all", E::Reject, "the scene contains no triangles: none of its nodes has a mesh",
                        [](Gltf& g) {
                            g.doc.erase("meshes");
                            g.node(kArmNode).erase("mesh");
                        }));
    return v;
}

std::vector<Variant> animationVariants() {
    using E = Expect;
    std::vector<Variant> v;
    // Resource bounds (docs/RELIABILITY.md): an animation with 10^9 keys is refused by its size,
    // whether its data is there or not, before anything is allocated.
    v.push_back(fromDoc("10^9 animation keys", E::Reject,
                        "accessor 5 (animation input of animation 0 sampler 0) claims an absurd count of 1000000000",
                        [](Gltf& g) { g.accessor(5)["count"] = 1000000000; }));
    v.push_back(fromDoc("10^9 animation keys without a buffer view", E::Reject,
                        "claims an absurd count of 1000000000", [](Gltf& g) {
                            g.accessor(5)["count"] = 1000000000;
                            g.accessor(5).erase("bufferView");
                        }));
    v.push_back(fromArm("NaN key time", E::Reject,
                        "accessor 5 (animation input of animation 0 sampler 0) holds a non-finite value in element 1",
                        [](Arm& a) { a.keyTimes[1] = NAN; }));
    v.push_back(fromArm("decreasing key times", E::Reject, "animation 0 sampler 0 has decreasing key times at key 2",
                        [](Arm& a) { a.keyTimes[2] = 0.25f; }));
    v.push_back(fromArm("3 key times, 2 rotations", E::Reject, "has 2 output values for 3 keys",
                        [](Arm& a) { a.keyRotations.pop_back(); }));
    v.push_back(fromArm("zero rotation quaternion", E::Reject, "has a zero or huge rotation at key 1",
                        [](Arm& a) { a.keyRotations[1] = glm::vec4(0.0f); }));
    v.push_back(fromDoc("channel on node 99", E::Reject, "animation 0 channel 0 refers to node 99",
                        [](Gltf& g) { g.animation()["channels"][0]["target"]["node"] = 99; }));
    v.push_back(fromDoc("channel on sampler 5", E::Reject, "animation 0 channel 0 refers to sampler 5",
                        [](Gltf& g) { g.animation()["channels"][0]["sampler"] = 5; }));
    // A string from the file inside a message: the newline must not break the one-line contract.
    v.push_back(fromDoc("interpolation name with a newline", E::Reject,
                        "animation 0 sampler 0 has unknown interpolation 'LINEAR\\x0Aand more'",
                        [](Gltf& g) { g.animation()["samplers"][0]["interpolation"] = "LINEAR\nand more"; }));
    v.push_back(fromDoc("no animations", E::Render, "", [](Gltf& g) { g.doc.erase("animations"); }));
    return v;
}


// The base colour: a material with a texture (a 2 x 2 PNG in a data: URI) read through TEXCOORD_0,
// and its defects. A texture without its TEXCOORD set is drawn untextured (a documented repair).
Gltf texturedArm(bool withTexcoords = true) {
    Gltf g = serialise(baseArm());
    const size_t count = g.accessor(kPosition)["count"].get<size_t>();
    std::vector<float> uv;
    for (size_t i = 0; i < count; ++i) uv.insert(uv.end(), {float(i % 7) / 7.0f, float(i % 5) / 5.0f});
    const size_t offset = dao::test::appendValues<float>(g.bin, uv);
    g.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", g.bin.size() - offset}});
    g.doc["buffers"][0]["byteLength"] = g.bin.size();
    g.doc["accessors"].push_back({{"bufferView", g.doc["bufferViews"].size() - 1}, {"componentType", 5126},
                                  {"count", count}, {"type", "VEC2"}});
    if (withTexcoords) g.primitive()["attributes"]["TEXCOORD_0"] = g.doc["accessors"].size() - 1;
    g.primitive()["material"] = 0;
    const std::vector<uint8_t> png =
        dao::test::pngBytes(2, 2, {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255});
    g.doc["materials"] = Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    g.doc["samplers"] = Json::array({{{"magFilter", 9728}, {"minFilter", 9987}}});
    g.doc["textures"] = Json::array({{{"sampler", 0}, {"source", 0}}});
    g.doc["images"] = Json::array({{{"uri", "data:image/png;base64," + dao::test::base64(png)}}});
    return g;
}

Variant fromTextured(std::string name, Expect expect, std::string message, const std::function<void(Gltf&)>& edit) {
    Gltf g = texturedArm();
    edit(g);
    return {std::move(name), expect, std::move(message), g.glb()};
}

std::vector<Variant> materialVariants() {
    using E = Expect;
    std::vector<Variant> v;
    v.push_back(fromTextured("textured", E::Render, "", [](Gltf&) {}));
    v.push_back({"texture without its TEXCOORD set", E::Render, "", texturedArm(false).glb()});
    v.push_back(fromTextured("material 7", E::Reject, "mesh 0 primitive 0 refers to material 7, but there are 1",
                             [](Gltf& g) { g.primitive()["material"] = 7; }));
    v.push_back(fromTextured("texture 5", E::Reject, "material 0 refers to texture 5, but there are 1",
                             [](Gltf& g) { g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] = 5; }));
    v.push_back(fromTextured("image 3", E::Reject, "texture 0 refers to image 3, but there are 1",
                             [](Gltf& g) { g.doc["textures"][0]["source"] = 3; }));
    v.push_back(fromTextured("magFilter 1234", E::Reject, "sampler 0 has an unknown magFilter 1234",
                             [](Gltf& g) { g.doc["samplers"][0]["magFilter"] = 1234; }));
    v.push_back(fromTextured("wrapS 77", E::Reject, "sampler 0 has an unknown wrap mode 77",
                             [](Gltf& g) { g.doc["samplers"][0]["wrapS"] = 77; }));
    v.push_back(fromTextured("image that is vertex data", E::Reject, "image 0 cannot be decoded", [](Gltf& g) {
        g.doc["images"][0] = {{"bufferView", 0}, {"mimeType", "image/png"}};
    }));
    v.push_back(fromTextured("image of 20000 x 1 pixels", E::Reject, "image 0 is 20000x1 pixels; dao decodes at most 16384",
                             [](Gltf& g) {
                                 const std::vector<uint8_t> png = dao::test::pngBytes(20000, 1, std::vector<uint8_t>(80000, 9));
                                 g.doc["images"][0]["uri"] = "data:image/png;base64," + dao::test::base64(png);
                             }));
    v.push_back(fromTextured("TEXCOORD_0 of 10 vertices", E::Reject, "TEXCOORD_0 has a different count than POSITION",
                             [](Gltf& g) { g.doc["accessors"].back()["count"] = 10; }));
    v.push_back(fromTextured("TEXCOORD_0 is VEC3", E::Reject, "TEXCOORD_0",
                             [](Gltf& g) { g.primitive()["attributes"]["TEXCOORD_0"] = int(kPosition); }));
    v.push_back(fromTextured("COLOR_0 is SCALAR", E::Reject, "COLOR_0",
                             [](Gltf& g) { g.primitive()["attributes"]["COLOR_0"] = int(kIndices); }));
    v.push_back(fromTextured("COLOR_0 from the weights", E::Render, "",
                             [](Gltf& g) { g.primitive()["attributes"]["COLOR_0"] = int(kWeights); }));
    return v;
}

// Compressed forms of the arm (compressed_arm.h) and their defects: streams cut short, overwritten
// or out of their buffer, counts that do not match, modes, strides and filters the extensions do not
// allow, and a forged count that would decode to gigabytes.
Variant fromMeshopt(std::string name, Expect expect, std::string message, const std::function<void(Gltf&)>& edit,
                    bool filters = false) {
    Gltf g = filters ? meshoptCompress(armWithNormals(), true) : meshoptCompress(serialise(baseArm()), false);
    edit(g);
    return {std::move(name), expect, std::move(message), g.glb()};
}

Variant fromDraco(std::string name, Expect expect, std::string message, const std::function<void(Gltf&)>& edit) {
    Gltf g = dracoArm();
    edit(g);
    return {std::move(name), expect, std::move(message), g.glb()};
}

std::vector<Variant> compressionVariants() {
    using E = Expect;
    std::vector<Variant> v;
    const auto meshopt = [](Gltf& g, int view) -> Json& { return g.view(view)["extensions"]["EXT_meshopt_compression"]; };
    v.push_back(fromMeshopt("meshopt", E::Render, "", [](Gltf&) {}));
    v.push_back(fromMeshopt("meshopt with filters", E::Render, "", [](Gltf&) {}, true));
    v.push_back(fromMeshopt("meshopt POSITION stream cut short", E::Reject, "meshoptimizer cannot decode its",
                            [&](Gltf& g) { meshopt(g, kPosition)["byteLength"] = meshopt(g, kPosition)["byteLength"].get<int>() - 8; }));
    v.push_back(fromMeshopt("meshopt index stream cut short", E::Reject, "meshoptimizer cannot decode its",
                            [&](Gltf& g) { meshopt(g, kIndices)["byteLength"] = meshopt(g, kIndices)["byteLength"].get<int>() / 2; }));
    v.push_back(fromMeshopt("meshopt POSITION stream header overwritten", E::Reject, "meshoptimizer cannot decode its",
                            [&](Gltf& g) { g.bin[meshopt(g, kPosition)["byteOffset"].get<size_t>()] = 0x17; }));
    // The vertex codec cannot tell: it decodes 63 elements from a stream of 62 (garbage, but finite).
    v.push_back(fromMeshopt("meshopt POSITION count one more", E::Either, "", [&](Gltf& g) {
        meshopt(g, kPosition)["count"] = 63;
        g.view(kPosition)["byteLength"] = 63 * 12;
    }));
    v.push_back(fromMeshopt("meshopt count larger than its view", E::Reject, "decodes 100 elements of 12 bytes, but the view has 744 bytes",
                            [&](Gltf& g) { meshopt(g, kPosition)["count"] = 100; }));
    v.push_back(fromMeshopt("meshopt view byteStride 16 for 12", E::Reject, "has byteStride 12, but the view's is 16",
                            [&](Gltf& g) { g.view(kPosition)["byteStride"] = 16; }));
    v.push_back(fromMeshopt("meshopt fallback without its flag", E::Render, "",
                            [&](Gltf& g) { g.doc["buffers"][1].erase("extensions"); }));
    v.push_back(fromMeshopt("meshopt stream outside its buffer", E::Reject, "reads bytes 1000000 to",
                            [&](Gltf& g) { meshopt(g, kPosition)["byteOffset"] = 1000000; }));
    v.push_back(fromMeshopt("meshopt buffer 9", E::Reject, "refers to buffer 9, but there are 2",
                            [&](Gltf& g) { meshopt(g, kPosition)["buffer"] = 9; }));
    v.push_back(fromMeshopt("meshopt mode POINTS", E::Reject, "has unknown mode 'POINTS'",
                            [&](Gltf& g) { meshopt(g, kPosition)["mode"] = "POINTS"; }));
    v.push_back(fromMeshopt("meshopt without byteStride", E::Reject, "has no byteStride",
                            [&](Gltf& g) { meshopt(g, kPosition).erase("byteStride"); }));
    v.push_back(fromMeshopt("meshopt ATTRIBUTES byteStride 6", E::Reject, "ATTRIBUTES needs a multiple of 4 up to 256",
                            [&](Gltf& g) { meshopt(g, kPosition)["byteStride"] = 6; }));
    v.push_back(fromMeshopt("meshopt TRIANGLES byteStride 8", E::Reject, "TRIANGLES needs 2 or 4",
                            [&](Gltf& g) { meshopt(g, kIndices)["byteStride"] = 8; }));
    v.push_back(fromMeshopt("meshopt TRIANGLES count 359", E::Reject, "not a multiple of 3",
                            [&](Gltf& g) { meshopt(g, kIndices)["count"] = 359; }));
    v.push_back(fromMeshopt("meshopt filter on indices", E::Reject, "only ATTRIBUTES may be filtered",
                            [&](Gltf& g) { meshopt(g, kIndices)["filter"] = "OCTAHEDRAL"; }));
    v.push_back(fromMeshopt("meshopt QUATERNION at byteStride 16", E::Reject, "filter QUATERNION with byteStride 16",
                            [&](Gltf& g) { meshopt(g, kWeights)["filter"] = "QUATERNION"; }));
    v.push_back(fromMeshopt("meshopt filter unknown", E::Reject, "has unknown filter 'ZIGZAG'",
                            [&](Gltf& g) { meshopt(g, kWeights)["filter"] = "ZIGZAG"; }));
    v.push_back(fromMeshopt("meshopt extension is a number", E::Reject, "an EXT_meshopt_compression fallback without data, but has no valid",
                            [&](Gltf& g) { g.view(kPosition)["extensions"]["EXT_meshopt_compression"] = 5; }));
    v.push_back(fromMeshopt("meshopt count 2^23 of 256 bytes", E::Reject, "beyond dao's limit of 536870912 decoded bytes",
                            [&](Gltf& g) {
                                meshopt(g, kPosition)["count"] = 1 << 23;
                                meshopt(g, kPosition)["byteStride"] = 256;
                                g.view(kPosition)["byteLength"] = uint64_t(1) << 31;
                            }));
    v.push_back(fromMeshopt("meshopt count 2^40", E::Reject, "(EXT_meshopt_compression) has an invalid count 1099511627776",
                            [&](Gltf& g) { meshopt(g, kPosition)["count"] = uint64_t(1) << 40; }));

    const auto draco = [](Gltf& g) -> Json& { return g.primitive()["extensions"]["KHR_draco_mesh_compression"]; };
    const auto dracoView = [&](Gltf& g) -> Json& { return g.view(draco(g)["bufferView"].get<int>()); };
    v.push_back(fromDraco("draco", E::Render, "", [](Gltf&) {}));
    v.push_back(fromDraco("draco stream cut in half", E::Reject, "Draco cannot decode it",
                          [&](Gltf& g) { dracoView(g)["byteLength"] = dracoView(g)["byteLength"].get<int>() / 2; }));
    v.push_back(fromDraco("draco magic overwritten", E::Reject, "Draco cannot decode it",
                          [&](Gltf& g) { g.bin[dracoView(g)["byteOffset"].get<size_t>()] = 'X'; }));
    v.push_back(fromDraco("draco indices count 357", E::Reject, "has count 357, but the Draco mesh has 120 triangles",
                          [&](Gltf& g) { g.accessor(kIndices)["count"] = 357; }));
    v.push_back(fromDraco("draco POSITION count 61", E::Reject, "has count 61, but the Draco mesh has",
                          [&](Gltf& g) { g.accessor(kPosition)["count"] = 61; }));
    v.push_back(fromDraco("draco POSITION as VEC2", E::Reject, "POSITION has 3 components in Draco, but its accessor 0 has 2",
                          [&](Gltf& g) { g.accessor(kPosition)["type"] = "VEC2"; }));
    v.push_back(fromDraco("draco JOINTS_0 as FLOAT", E::Reject, "has component type FLOAT, which JOINTS_0 does not allow", [&](Gltf& g) { g.accessor(kJoints)["componentType"] = 5126; }));
    v.push_back(fromDraco("draco attribute 9", E::Reject, "the Draco mesh has no attribute 9",
                          [&](Gltf& g) { draco(g)["attributes"]["POSITION"] = 9; }));
    v.push_back(fromDraco("draco attribute the primitive lacks", E::Reject, "compresses TEXCOORD_0, which the primitive does not have",
                          [&](Gltf& g) { draco(g)["attributes"]["TEXCOORD_0"] = 0; }));
    v.push_back(fromDraco("draco triangle strip", E::Reject, "dao decodes Draco triangle meshes only",
                          [](Gltf& g) { g.primitive()["mode"] = 5; }));
    v.push_back(fromDraco("draco bufferView 99", E::Reject, "(KHR_draco_mesh_compression) has no valid bufferView (there are 8)",
                          [&](Gltf& g) { draco(g)["bufferView"] = 99; }));
    v.push_back(fromDraco("draco without indices", E::Reject, "(KHR_draco_mesh_compression) has no indices accessor",
                          [](Gltf& g) { g.primitive().erase("indices"); }));
    v.push_back(fromDraco("draco 8-bit indices", E::Render, "", [](Gltf& g) { g.accessor(kIndices)["componentType"] = 5121; }));
    return v;
}
}  // namespace

TEST(BrokenVariants, BaseLoadsAndRenders) {
    DAO_REQUIRE_DEVICE();
    const std::vector<char> glb = baseGlb();
    const dao::Scene s = dao::loadGltfFromMemory(glb.data(), glb.size(), "arm.glb");
    ASSERT_EQ(s.meshes.size(), 1u);
    const dao::Primitive& p = s.meshes[0].primitives.at(0);
    EXPECT_EQ(p.positions.size(), 62u);
    EXPECT_EQ(p.faceVertexCounts.size(), 120u);
    ASSERT_EQ(s.skins.size(), 1u);
    EXPECT_EQ(s.skins[0].joints.size(), 3u);
    ASSERT_EQ(s.animations.size(), 1u);
    EXPECT_EQ(s.animations[0].end, 1.0f);
    // Closed and wound outward: the signed volume is that of the 12-sided prism.
    double volume = 0.0;
    for (size_t f = 0; f < p.faceVertexCounts.size(); ++f) {
        const uint32_t* t = &p.faceVertexIndices[3 * f];
        volume += glm::dot(glm::dvec3(p.positions[t[0]]),
                           glm::cross(glm::dvec3(p.positions[t[1]]), glm::dvec3(p.positions[t[2]]))) /
                  6.0;
    }
    const double prism = 0.5 * kSegments * kRadius * kRadius * std::sin(2.0 * M_PI / kSegments) * kLength;
    EXPECT_NEAR(volume, prism, 1e-5);
    // At t = 0.5 the elbow has turned the wrist end away from the axis.
    const auto world = dao::poseNodes(s, 0, 0.5f);
    EXPECT_GT(std::abs(world[kWristJoint][3].x), 0.2f);

    Runner runner("base");
    runner.check({"base", Expect::Render, "", glb});
}

TEST(BrokenVariants, TruncatedGlbIsRefused) {
    DAO_REQUIRE_DEVICE();
    const std::vector<char> glb = baseGlb();
    const size_t json = jsonEnd(glb), bin = json + 8;
    std::set<size_t> lengths;
    for (size_t n = 0; n <= 28; ++n) lengths.insert(n);              // header, JSON chunk header, JSON start
    for (size_t n = json - 4; n <= bin + 4; ++n) lengths.insert(n);  // JSON end, BIN chunk header
    for (size_t k = 1; k < 8; ++k) lengths.insert(20 + (json - 20) * k / 8);
    for (size_t k = 1; k < 12; ++k) lengths.insert(bin + (glb.size() - bin) * k / 12);
    lengths.insert(glb.size() - 1);
    Runner runner("truncated");
    for (size_t n : lengths)
        runner.check({"truncated to " + std::to_string(n) + " of " + std::to_string(glb.size()) + " bytes",
                      Expect::Reject, n == 0 ? "the file is empty" : "truncated GLB",
                      std::vector<char>(glb.begin(), glb.begin() + std::ptrdiff_t(n))});
}

TEST(BrokenVariants, FlippedBytesRenderOrAreRefused) {
    DAO_REQUIRE_DEVICE();
    const std::vector<char> glb = baseGlb();
    const size_t json = jsonEnd(glb), bin = json + 8;
    std::mt19937 random(20240531);
    Runner runner("flipped");
    for (int k = 0; k < 80; ++k) {
        const bool inJson = k < 40;
        const size_t at = inJson ? std::uniform_int_distribution<size_t>(20, json - 1)(random)
                                 : std::uniform_int_distribution<size_t>(bin, glb.size() - 1)(random);
        const int mask = std::uniform_int_distribution<int>(1, 255)(random);
        std::vector<char> file = glb;
        file[at] = char(file[at] ^ mask);
        runner.check(
            {std::string(inJson ? "JSON" : "BIN") + " byte " + std::to_string(at) + " ^ " + std::to_string(mask),
             Expect::Either, "", file});
    }
}

TEST(BrokenVariants, StructuralDefectsAreRefusedOrRepaired) {
    DAO_REQUIRE_DEVICE();
    Runner runner("structural");
    for (const auto& family :
         {bufferVariants, containerVariants, jsonVariants, indexVariants, skinVariants, weightVariants, nodeVariants,
          geometryVariants, topologyVariants, primitiveVariants, animationVariants, materialVariants,
          compressionVariants})
        for (const Variant& v : family()) runner.check(v);
}

// The CPU half of the same pipeline in this process (loader, cage, OpenSubdiv, hierarchy), so the
// leak check of the ASan suite (tests/test_main.cpp: GPU-free test processes) covers the loader's refusals and repairs too.
TEST(BrokenVariants, CpuPipelineRefusesOrRepairsEveryVariantInProcess) {
    std::vector<Variant> all;
    for (const auto& family :
         {bufferVariants, containerVariants, jsonVariants, indexVariants, skinVariants, weightVariants, nodeVariants,
          geometryVariants, topologyVariants, primitiveVariants, animationVariants, materialVariants,
          compressionVariants})
        for (Variant& v : family()) all.push_back(std::move(v));
    const std::vector<char> glb = baseGlb();
    for (size_t n = 24; n < glb.size(); n += 97)  // past the magic: recognisably a GLB
        all.push_back({"truncated to " + std::to_string(n), Expect::Reject, "truncated GLB",
                       std::vector<char>(glb.begin(), glb.begin() + std::ptrdiff_t(n))});
    size_t refused = 0;
    for (const Variant& v : all) {
        std::string error;
        try {
            const dao::Scene scene = dao::loadGltfFromMemory(v.file.data(), v.file.size(), "model" + v.extension);
            const dao::PreparedScene prepared(scene, dao::SceneOptions{v.subdiv, "", {}, false});
        } catch (const dao::InputError& e) {
            error = e.what();
        }
        refused += !error.empty();
        if (v.expect == Expect::Reject && v.message.find("File not found") == 0) continue;  // a path beside the file
        const bool fileUri = v.message.find(" uri \"") != std::string::npos && v.message.find("scheme") == std::string::npos &&
                             v.message.find("percent") == std::string::npos;
        if (v.expect == Expect::Reject && fileUri) {  // from memory no file is read at all
            EXPECT_NE(error.find("a model read from memory has no folder"), std::string::npos) << v.name << ": " << error;
        } else if (v.expect == Expect::Reject) {
            EXPECT_NE(error.find(v.message), std::string::npos) << v.name << ": " << error;
        } else if (v.expect == Expect::Render) {
            EXPECT_EQ(error, "") << v.name;
        }
        EXPECT_EQ(error.find('\n'), std::string::npos) << v.name << ": " << error;
    }
    std::printf("[          ] in process: %zu variants, %zu refused\n", all.size(), refused);
}
