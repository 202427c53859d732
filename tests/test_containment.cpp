// A model reads no file outside its own folder (loadGltf, docs/RELIABILITY.md "Threat model"):
// every way out a buffer or image URI can take is refused with a message naming the object and the
// URI, and --allow-external-files (LoadOptions) lifts the folder rule only.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "dao/error.h"
#include "dao/scene.h"
#include "gltf_builder.h"

namespace fs = std::filesystem;

namespace {

// base/model holds the models and quad.bin (also in sub/), base/outside another quad.bin; the
// buffer is a unit quad (4 positions, 6 indices: 60 bytes).
struct Folders {
    fs::path base, model, outside;
    dao::test::GltfDoc doc;

    Folders() {
        base = fs::path(testing::TempDir()) / ("dao_containment_" + std::to_string(getpid()));
        model = base / "model";
        outside = base / "outside";
        fs::remove_all(base);
        fs::create_directories(model / "sub");
        fs::create_directories(outside);
        doc.append<float>({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
        doc.append<uint16_t>({0, 1, 2, 0, 2, 3});
        doc.bufferViews = R"([{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}])";
        doc.accessors = R"([{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},)"
                        R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}])";
        doc.meshes = R"([{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}])";
        doc.nodes = R"([{"mesh":0}])";
        for (const fs::path& p : {model / "quad.bin", model / "sub" / "quad.bin", outside / "quad.bin"}) {
            std::ofstream f(p, std::ios::binary);
            f.write(reinterpret_cast<const char*>(doc.bin.data()), std::streamsize(doc.bin.size()));
        }
    }
    ~Folders() { fs::remove_all(base); }

    // The document with buffer 0 at `uri` (JSON-escaped by the caller) and `extra` members.
    std::string json(const std::string& uri, const std::string& extra = "") const {
        std::string j = doc.json();
        const size_t begin = j.find("data:application");
        j.replace(begin, j.find('"', begin) - begin, uri);
        return j.substr(0, j.size() - 1) + extra + "}";
    }
    fs::path write(const std::string& name, const std::string& uri, const std::string& extra = "") const {
        const fs::path p = model / name;
        std::ofstream(p) << json(uri, extra);
        return p;
    }
};

// "" when the model loads, else the error.
std::string loadError(const fs::path& path, bool allowExternalFiles = false) {
    try {
        dao::loadGltf(path.string(), dao::LoadOptions{allowExternalFiles});
    } catch (const dao::InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Containment, FilesInTheModelsFolderLoad) {
    Folders f;
    for (const char* uri : {"quad.bin", "sub/quad.bin", "sub/../quad.bin", "./sub/quad.bin", "%71uad.bin", "sub%2fquad.bin"})
        EXPECT_EQ(loadError(f.write("in.gltf", uri)), "") << uri;
    fs::create_symlink("sub/quad.bin", f.model / "inner_link.bin");  // a link that stays inside
    EXPECT_EQ(loadError(f.write("in.gltf", "inner_link.bin")), "");
    fs::copy_file(f.model / "quad.bin", f.model / "a b.bin");  // "+" is a space, as tinygltf reads it
    EXPECT_EQ(loadError(f.write("in.gltf", "a+b.bin")), "");
    EXPECT_EQ(loadError(f.write("in.gltf", "a%20b.bin")), "");
}

TEST(Containment, EveryWayOutIsRefusedWithTheObjectAndItsUri) {
    Folders f;
    const std::string outside = (f.outside / "quad.bin").string();
    fs::create_symlink(f.outside / "quad.bin", f.model / "link.bin");
    fs::create_symlink(f.outside, f.model / "linked_folder");
    ASSERT_EQ(mkfifo((f.model / "fifo.bin").c_str(), 0600), 0);
    fs::create_directories(f.model / "folder.bin");
    fs::create_directories(f.model / "data:");
    fs::create_directories(f.model / "data:x");
    const struct {
        std::string uri, why;
    } cases[] = {
        {"../outside/quad.bin", "leaves the model's folder"},
        {"sub/../../outside/quad.bin", "leaves the model's folder"},
        {"%2e%2e%2foutside%2fquad.bin", "leaves the model's folder"},
        {"%2E%2E/outside/quad.bin", "leaves the model's folder"},
        {"link.bin", "leaves the model's folder"},
        {"linked_folder/quad.bin", "leaves the model's folder"},
        {"../../../../../../../../etc/passwd", "leaves the model's folder"},
        {outside, "is an absolute path"},
        {"/dev/zero", "is an absolute path"},
        {"file://" + outside, "uses the scheme \"file:\""},
        {"http://example.com/quad.bin", "uses the scheme \"http:\""},
        {"fifo.bin", "is not a regular file"},
        {"folder.bin", "is not a regular file"},
        {"quad%zz.bin", "is not a valid percent-encoded URI"},
        {"quad.bin%00", "holds a NUL byte"},
        // Not a data: URI tinygltf decodes, so a file name: held to the same rules.
        {"data:/../../outside/quad.bin", "leaves the model's folder"},
        {"data:x/../../outside/quad.bin", "leaves the model's folder"},
    };
    for (const auto& c : cases) {
        const std::string e = loadError(f.write("out.gltf", c.uri));
        EXPECT_NE(e.find("buffer 0 uri \"" + c.uri + "\" " + c.why), std::string::npos) << c.uri << ": " << e;
    }
    // Images are held to the same rule (dao reads their files even though it draws no texture yet).
    const std::string image = R"(,"images":[{"uri":"data:image/png;base64,AA=="},{"uri":"../outside/quad.bin"}])";
    const std::string e = loadError(f.write("image.gltf", "quad.bin", image));
    EXPECT_NE(e.find("image 1 uri \"../outside/quad.bin\" leaves the model's folder"), std::string::npos) << e;
}

TEST(Containment, TheWorkingDirectoryIsNotSearched) {
    // tinygltf also looks for a relative URI in the working directory; dao must not.
    Folders f;
    fs::create_directories(f.base / "elsewhere");
    const fs::path model = f.base / "elsewhere" / "model.gltf";
    std::ofstream(model) << f.json("quad.bin");
    const fs::path before = fs::current_path();
    fs::current_path(f.model);  // where a quad.bin lies
    const std::string e = loadError(model);
    fs::current_path(before);
    EXPECT_NE(e.find("quad.bin"), std::string::npos) << e;
}

TEST(Containment, AllowExternalFilesLiftsTheFolderOnly) {
    Folders f;
    const std::string outside = (f.outside / "quad.bin").string();
    fs::create_symlink(f.outside / "quad.bin", f.model / "link.bin");
    ASSERT_EQ(mkfifo((f.model / "fifo.bin").c_str(), 0600), 0);
    for (const std::string& uri : {std::string("../outside/quad.bin"), outside, std::string("link.bin")})
        EXPECT_EQ(loadError(f.write("out.gltf", uri), true), "") << uri;
    // Still refused: what is not a regular file (a FIFO would block the read forever, /dev/zero
    // never end it) and other schemes.
    EXPECT_NE(loadError(f.write("out.gltf", "fifo.bin"), true).find("is not a regular file"), std::string::npos);
    EXPECT_NE(loadError(f.write("out.gltf", "/dev/zero"), true).find("is not a regular file"), std::string::npos);
    EXPECT_NE(loadError(f.write("out.gltf", "file://" + outside), true).find("uses the scheme"), std::string::npos);
}

TEST(Containment, AModelInMemoryReadsNoFile) {
    Folders f;
    const std::string json = f.json("quad.bin");
    try {
        dao::loadGltfFromMemory(json.data(), json.size(), "memory.gltf");
        ADD_FAILURE() << "a model in memory read a file";
    } catch (const dao::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("buffer 0 uri \"quad.bin\" names a file, but a model read from memory"),
                  std::string::npos)
            << e.what();
    }
}

TEST(ResourceBounds, AModelFileOver4GiBIsRefusedBeforeItIsRead) {
    // A sparse file: 4 GiB + 1 byte of size, no disk space, and dao must not try to read it.
    const fs::path path = fs::path(testing::TempDir()) / ("dao_huge_" + std::to_string(getpid()) + ".glb");
    {
        std::ofstream f(path, std::ios::binary);
    }
    fs::resize_file(path, (uintmax_t(1) << 32) + 1);
    const std::string e = loadError(path);
    fs::remove(path);
    EXPECT_NE(e.find("larger than 4 GiB"), std::string::npos) << e;
}
