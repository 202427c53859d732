// dao: which files a glTF model may make dao read (its external buffer and image URIs), and the
// tinygltf file callbacks that hold it to that. docs/RELIABILITY.md ("Threat model") says why.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "dao/error.h"
#include "gltf_accessors.h"

namespace dao::gltf {

namespace fs = std::filesystem;

namespace {

int hexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// "scheme:" at the start of a URI reference (RFC 3986: a letter, then letters, digits, + - .).
std::string schemeOf(const std::string& uri) {
    if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return "";
    for (size_t i = 1; i < uri.size(); ++i) {
        const char c = uri[i];
        if (c == ':') return uri.substr(0, i + 1);
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.') return "";
    }
    return "";
}

// True when `path` (absolute, normalised) is `folder` or lies below it.
bool isWithin(const fs::path& path, const fs::path& folder) {
    const fs::path rel = path.lexically_relative(folder);
    return !rel.empty() && *rel.begin() != "..";
}

// The file `uri` names: `folder / decoded uri`, every symbolic link followed (as far as it exists).
fs::path resolve(const fs::path& folder, const std::string& decoded) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(folder / fs::path(decoded), ec);
    return ec ? (folder / fs::path(decoded)).lexically_normal() : p;
}

// The refusal of one external URI, or "" when dao may read it.
std::string refusal(const std::string& uri, const FileAccess& access) {
    // A data: URI tinygltf decodes in memory; any other "data:..." it reads as a file name, so it
    // is held to the rules for files below.
    if (tinygltf::IsDataURI(uri)) return "";
    const std::string scheme = schemeOf(uri);
    if (!scheme.empty() && scheme != "data:")
        return "uses the scheme \"" + scheme + "\"; dao reads only data: URIs and files beside the model";
    std::string decoded;
    if (!percentDecode(uri, decoded)) return "is not a valid percent-encoded URI";
    if (decoded.find('\0') != std::string::npos) return "holds a NUL byte";
    if (access.folder.empty()) return "names a file, but a model read from memory has no folder to read it from";
    const bool absolute = fs::path(decoded).is_absolute() || decoded[0] == '/' || decoded[0] == '\\';
    if (absolute && !access.allowExternalFiles) return "is an absolute path; dao reads only files in the model's folder";
    const fs::path file = absolute ? fs::path(decoded).lexically_normal() : resolve(access.folder, decoded);
    if (!access.allowExternalFiles && !isWithin(file, access.folder)) return "leaves the model's folder";
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (!ec && fs::exists(st) && !fs::is_regular_file(st)) return "is not a regular file";
    return "";
}

bool fileExists(const std::string& path, void* user) {
    const FileAccess& access = *static_cast<const FileAccess*>(user);
    std::error_code ec;
    const fs::path file = fs::weakly_canonical(fs::path(path), ec);
    if (ec) return false;
    if (!access.allowExternalFiles && (access.folder.empty() || !isWithin(file, access.folder))) return false;
    return fs::is_regular_file(file, ec);
}

// Reads the file itself rather than through tinygltf: opened without blocking (a FIFO swapped in
// since the check cannot hang the read), then checked on the open descriptor: a regular file, at
// most 4 GiB, and (unless allowExternalFiles) really inside the folder, links resolved by the
// kernel, so that nothing changed between the check and the read can lead outside.
bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    const FileAccess& access = *static_cast<const FileAccess*>(user);
    const auto refuse = [&](const std::string& why) {
        if (err) *err += "File not found : " + path + " (" + why + ")\n";
        return false;
    };
    if (!fileExists(path, user)) return refuse("not a file dao may read");
    const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) return refuse("cannot open it");
    struct Closer {
        int fd;
        ~Closer() { close(fd); }
    } closer{fd};
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return refuse("not a regular file");
    if (uint64_t(st.st_size) > 0xFFFFFFFFu) return refuse("larger than 4 GiB");
    if (!access.allowExternalFiles) {
        char target[PATH_MAX + 1];
        const std::string link = "/proc/self/fd/" + std::to_string(fd);
        const ssize_t n = readlink(link.c_str(), target, PATH_MAX);
        if (n > 0) {
            if (!isWithin(fs::path(std::string(target, size_t(n))), access.folder))
                return refuse("outside the model's folder");
        } else {  // no /proc: the open file must be the one the check resolved inside the folder
            std::error_code ec;
            struct stat checked {};
            const fs::path resolved = fs::weakly_canonical(fs::path(path), ec);
            if (ec || !isWithin(resolved, access.folder) || stat(resolved.c_str(), &checked) != 0 ||
                checked.st_dev != st.st_dev || checked.st_ino != st.st_ino)
                return refuse("outside the model's folder");
        }
    }
    out->resize(size_t(st.st_size));
    size_t done = 0;
    while (done < out->size()) {
        const ssize_t n = read(fd, out->data() + done, out->size() - done);
        if (n <= 0) return refuse("cannot read it");
        done += size_t(n);
    }
    return true;
}

// No ~ or $VAR expansion. tinygltf joins the folder and the URI with "/", so an absolute URI
// (read only with allowExternalFiles) arrives as "<folder>//<path>": it means "/<path>".
std::string expandFilePath(const std::string& path, void* user) {
    const FileAccess& access = *static_cast<const FileAccess*>(user);
    const std::string folder = access.folder.string();
    if (access.allowExternalFiles && !folder.empty() && path.size() > folder.size() + 2 &&
        path.compare(0, folder.size() + 2, folder + "//") == 0)
        return path.substr(folder.size() + 1);
    return path;
}

bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "dao never writes through the glTF loader\n";
    return false;
}

}  // namespace

bool percentDecode(const std::string& uri, std::string& out) {
    out.clear();
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+') {  // as tinygltf decodes it (dlib's urldecode)
            out += ' ';
            continue;
        }
        if (uri[i] != '%') {
            out += uri[i];
            continue;
        }
        if (i + 2 >= uri.size() || hexValue(uri[i + 1]) < 0 || hexValue(uri[i + 2]) < 0) return false;
        out += char(hexValue(uri[i + 1]) * 16 + hexValue(uri[i + 2]));
        i += 2;
    }
    return true;
}

FileAccess fileAccessFor(const std::string& modelPath, bool allowExternalFiles) {
    FileAccess a;
    a.allowExternalFiles = allowExternalFiles;
    std::error_code ec;
    const fs::path folder = fs::absolute(fs::path(modelPath), ec).parent_path();
    a.folder = ec ? fs::path() : fs::weakly_canonical(folder, ec);
    if (ec) a.folder = folder.lexically_normal();
    return a;
}

void checkExternalFiles(const char* json, size_t length, const FileAccess& access, const std::string& name) {
    const nlohmann::json doc = nlohmann::json::parse(json, json + length, nullptr, false);
    if (!doc.is_object()) return;  // not JSON: the parser says so
    for (const char* kind : {"buffers", "images"}) {
        const auto list = doc.find(kind);
        if (list == doc.end() || !list->is_array()) continue;
        for (size_t i = 0; i < list->size(); ++i) {
            const nlohmann::json& item = (*list)[i];
            if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
            const std::string uri = item["uri"].get<std::string>();
            if (uri.empty()) continue;  // a GLB's buffer 0: its BIN chunk
            const std::string why = refusal(uri, access);
            if (why.empty()) continue;
            const std::string object = std::string(kind) == "buffers" ? "buffer" : "image";
            const std::string shown = uri.size() > 200 ? uri.substr(0, 200) + "..." : uri;
            const bool liftable = !access.allowExternalFiles && !access.folder.empty() &&
                                  (why == "leaves the model's folder" || why.rfind("is an absolute path", 0) == 0);
            const std::string what = object + " " + std::to_string(i) + " uri \"" + shown + "\" " + why;
            if (liftable) throw ExternalFileError(printable(name, 300) + ": " + printable(what, 700));
            fail(name, what);
        }
    }
}

void restrictFiles(tinygltf::TinyGLTF& loader, FileAccess& access) {
    tinygltf::FsCallbacks callbacks;
    callbacks.FileExists = fileExists;
    callbacks.ExpandFilePath = expandFilePath;
    callbacks.ReadWholeFile = readWholeFile;
    callbacks.WriteWholeFile = refuseWrite;
    callbacks.user_data = &access;
    loader.SetFsCallbacks(callbacks);
}

}  // namespace dao::gltf
