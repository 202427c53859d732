// glTF documents built in memory for the import tests: binary buffers, base64 data URIs, GLB
// containers, and GltfDoc, a document assembled from JSON array texts.
#pragma once

#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <stb_image_write.h>

namespace dao::test {

/// A PNG file in memory (RGBA8 rows top to bottom), written with stb_image_write.
inline std::vector<uint8_t> pngBytes(int width, int height, const std::vector<uint8_t>& rgba) {
    std::vector<uint8_t> out;
    stbi_write_png_to_func(
        [](void* context, void* data, int size) {
            auto* bytes = static_cast<std::vector<uint8_t>*>(context);
            bytes->insert(bytes->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
        },
        &out, width, height, 4, rgba.data(), width * 4);
    return out;
}

/// Standard base64 with '=' padding (RFC 4648), as data: URIs use it.
inline std::string base64(const std::vector<uint8_t>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
        const uint32_t b = uint32_t(data[i]) << 16 | (i + 1 < data.size() ? uint32_t(data[i + 1]) << 8 : 0) |
                           (i + 2 < data.size() ? uint32_t(data[i + 2]) : 0);
        out += table[b >> 18 & 63];
        out += table[b >> 12 & 63];
        out += i + 1 < data.size() ? table[b >> 6 & 63] : '=';
        out += i + 2 < data.size() ? table[b & 63] : '=';
    }
    return out;
}

/// Appends the bytes of `values` (host = glTF little-endian order) to `bin`, then pads `bin` to a
/// multiple of 4 bytes (glTF aligns every accessor's start to its component size). Returns the
/// offset of the first value.
template <typename T, typename Range>
size_t appendValues(std::vector<uint8_t>& bin, const Range& values) {
    const size_t offset = bin.size();
    for (const T& v : values) {
        uint8_t bytes[sizeof(T)];
        std::memcpy(bytes, &v, sizeof(T));
        bin.insert(bin.end(), bytes, bytes + sizeof(T));
    }
    while (bin.size() % 4) bin.push_back(0);
    return offset;
}

/// Wraps a glTF JSON (whose buffer 0 has no uri: it is the BIN chunk) into a GLB container:
/// 12-byte header, JSON chunk padded with spaces, BIN chunk padded with zeros.
inline std::vector<char> makeGlb(std::string json, const std::vector<uint8_t>& bin) {
    while (json.size() % 4) json += ' ';
    std::vector<uint8_t> b = bin;
    while (b.size() % 4) b.push_back(0);
    std::vector<char> out{'g', 'l', 'T', 'F'};
    const auto u32 = [&](uint32_t v) {
        char bytes[4];
        std::memcpy(bytes, &v, 4);
        out.insert(out.end(), bytes, bytes + 4);
    };
    u32(2);
    u32(uint32_t(12 + 8 + json.size() + 8 + b.size()));
    u32(uint32_t(json.size()));
    u32(0x4E4F534A);  // JSON
    out.insert(out.end(), json.begin(), json.end());
    u32(uint32_t(b.size()));
    u32(0x004E4942);  // BIN
    out.insert(out.end(), b.begin(), b.end());
    return out;
}

/// A small glTF document: a binary buffer (embedded as a base64 data URI) and the JSON arrays as
/// texts, which tests replace wholesale.
struct GltfDoc {
    std::vector<uint8_t> bin;
    std::string bufferViews, accessors, meshes, nodes, scenes = R"([{"nodes":[0]}])", extra;

    template <typename T>
    size_t append(std::initializer_list<T> values) {
        return appendValues<T>(bin, values);
    }

    std::string json() const {
        std::string j = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":)" + std::to_string(bin.size()) +
                        R"(,"uri":"data:application/octet-stream;base64,)" + base64(bin) + R"("}])";
        for (auto [key, value] : {std::pair<const char*, const std::string&>{"bufferViews", bufferViews},
                                  {"accessors", accessors},
                                  {"meshes", meshes},
                                  {"nodes", nodes},
                                  {"scenes", scenes}})
            if (!value.empty()) j += std::string(",\"") + key + "\":" + value;
        return j + extra + "}";
    }
};

}  // namespace dao::test
