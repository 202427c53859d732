// dao: the GLB container check, and messages for the documents tinygltf refuses without naming
// what is wrong. See gltf_accessors.h.
#include <cctype>
#include <cstdio>
#include <cstring>
#include <functional>

#include <nlohmann/json.hpp>

#include "gltf_accessors.h"

namespace dao::gltf {

namespace {

std::string str(uint64_t v) { return std::to_string(v); }

std::string hex32(uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08X", v);
    return buf;
}

// Length of the UTF-8 sequence starting at s[i], 0 when it is not one (or is a control character).
size_t utf8Length(const std::string& s, size_t i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) return c < 0x20 || c == 0x7F ? 0 : 1;
    const size_t n = (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size()) return 0;
    for (size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return 0;
    const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);
    // C1 controls (U+0080-U+009F: NEL, CSI, ...) and the line/paragraph separators U+2028/U+2029
    // move a terminal's cursor like control characters do.
    if (n == 2 && c == 0xC2 && c1 < 0xA0) return 0;
    if (n == 3 && c == 0xE2 && c1 == 0x80 && (static_cast<unsigned char>(s[i + 2]) & 0xFE) == 0xA8) return 0;
    return n;
}

using Json = nlohmann::json;

enum class Kind { Unsigned, Integer, String, Array, Object };

bool is(const Json& v, Kind kind) {
    switch (kind) {
        case Kind::Unsigned: return v.is_number_unsigned();
        case Kind::Integer: return v.is_number_integer();
        case Kind::String: return v.is_string();
        case Kind::Array: return v.is_array();
        case Kind::Object: return v.is_object();
    }
    return false;
}

struct Property {
    const char* name;
    Kind kind;
};

// `who` lacks one of `required`: its description, else "".
std::string missing(const Json& object, const std::string& who, std::initializer_list<Property> required) {
    if (!object.is_object()) return who + " is not a JSON object";
    for (const Property& p : required) {
        const auto it = object.find(p.name);
        if (it == object.end()) return who + " has no \"" + p.name + "\"";
        if (!is(*it, p.kind)) return who + " has an invalid \"" + p.name + "\"";
    }
    return "";
}

const Json& member(const Json& object, const char* name) {
    static const Json none;
    if (!object.is_object()) return none;
    const auto it = object.find(name);
    return it == object.end() ? none : *it;
}

// The decoded size of a base64 payload, or -1 when it is not base64 (tinygltf's decoder
// silently stops at the first character outside the alphabet).
int64_t base64Size(const std::string& payload) {
    size_t n = payload.size();
    while (n > 0 && payload[n - 1] == '=' && payload.size() - n < 2) --n;
    for (size_t i = 0; i < n; ++i) {
        const char c = payload[i];
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '/') return -1;
    }
    if (n % 4 == 1) return -1;
    return int64_t(n / 4 * 3 + (n % 4 == 0 ? 0 : n % 4 - 1));
}

std::string checkBuffers(const Json& buffers, bool binary, size_t binLength) {
    for (size_t k = 0; k < buffers.size(); ++k) {
        const Json& b = buffers[k];
        const std::string who = "buffer " + str(k);
        const uint64_t length = b["byteLength"].get<uint64_t>();
        const Json& uri = member(b, "uri");
        if (uri.is_null()) {
            if (!binary) return who + " has no uri";
            if (binLength == 0) return who + " has no uri and the GLB has no BIN chunk";
            if (length > binLength)
                return who + " declares byteLength " + str(length) + ", but the GLB's BIN chunk holds " +
                       str(binLength) + " bytes";
            continue;
        }
        if (!uri.is_string()) return who + " has an invalid \"uri\"";
        const std::string& u = uri.get_ref<const std::string&>();
        if (u.rfind("data:", 0) != 0) continue;
        const size_t comma = u.find(";base64,");
        if (comma == std::string::npos) return who + " has a data: URI that is not base64";
        const int64_t size = base64Size(u.substr(comma + 8));
        if (size < 0) return who + " has a data: URI whose payload is not valid base64";
        if (uint64_t(size) != length)
            return who + " has a data: URI of " + str(uint64_t(size)) + " bytes, but declares byteLength " +
                   str(length);
    }
    return "";
}

}  // namespace

std::string printable(const std::string& text, size_t limit) {
    std::string out;
    size_t i = 0;
    while (i < text.size() && out.size() < limit) {
        const size_t n = utf8Length(text, i);
        if (n > 0) {
            out.append(text, i, n);
            i += n;
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned char>(text[i]));
            out += buf;
            ++i;
        }
    }
    if (i < text.size()) out += "...";
    return out;
}

GlbLayout checkGlb(const unsigned char* data, size_t size, const std::string& file) {
    const auto u32 = [&](uint64_t at) {
        uint32_t v;
        std::memcpy(&v, data + at, 4);
        return v;
    };
    if (size < 12) fail(file, "truncated GLB: " + str(size) + " bytes, fewer than the 12-byte header");
    if (std::memcmp(data, "glTF", 4) != 0) fail(file, "not a GLB file (it does not start with \"glTF\")");
    if (u32(4) != 2) fail(file, "GLB version " + str(u32(4)) + ", but dao reads only version 2");
    const uint64_t length = u32(8);
    if (length > size)
        fail(file, "truncated GLB: the header declares " + str(length) + " bytes, the file has " + str(size));
    if (length < 20) fail(file, "the GLB header declares " + str(length) + " bytes, too few for a JSON chunk");
    const uint64_t json = u32(12);
    if (u32(16) != 0x4E4F534A) fail(file, "the first GLB chunk has type " + hex32(u32(16)) + ", not JSON");
    if (json == 0) fail(file, "the GLB's JSON chunk is empty");
    if (json > length - 20)
        fail(file, "the GLB's JSON chunk (" + str(json) + " bytes at offset 20) runs past the end of the GLB (" +
                       str(length) + " bytes)");
    GlbLayout layout{size_t(length), size_t(json), 0};
    const uint64_t rest = length - 20 - json;
    if (rest == 0) return layout;
    if (rest < 8) fail(file, "the GLB has " + str(rest) + " bytes after its JSON chunk, too few for a chunk header");
    const uint64_t bin = u32(20 + json), binType = u32(24 + json);
    if (bin == 0) fail(file, "the GLB's BIN chunk is empty");
    // Each chunk is its 8-byte header, then its data: the data must fit in what follows the header.
    if (bin > rest - 8)
        fail(file, "the GLB's BIN chunk (" + str(bin) + " bytes at offset " + str(28 + json) + ") runs " +
                       str(bin - (rest - 8)) + " bytes past the end of the GLB (" + str(length) + " bytes)");
    if (binType != 0x004E4942) fail(file, "the second GLB chunk has type " + hex32(uint32_t(binType)) + ", not BIN");
    layout.binLength = size_t(bin);
    return layout;
}

void checkJsonDepth(const char* json, size_t size, const std::string& file) {
    constexpr size_t kMaxDepth = 512;
    size_t depth = 0;
    bool inString = false;
    for (size_t i = 0; i < size; ++i) {
        const char c = json[i];
        if (inString) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxDepth)
                fail(file, "the JSON nests arrays and objects more than " + str(kMaxDepth) + " deep (at byte " +
                               str(i) + " of the JSON)");
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
}

std::string diagnoseRefusal(const std::string& text, bool binary, size_t binLength) {
    Json parsed;
    try {
        parsed = Json::parse(text);
    } catch (const Json::exception& e) {
        // "[json.exception.parse_error.101] parse error at line 1, column 7: ..." without the tag.
        const std::string what = e.what();
        const size_t tag = what.find("] ");
        return "invalid JSON: " + (tag == std::string::npos ? what : what.substr(tag + 2));
    }
    const Json& doc = parsed;
    if (!doc.is_object()) return "the JSON document is not an object";

    // Required properties (glTF 2.0 schema) of the objects tinygltf reports without an index or
    // at all, in the order tinygltf parses them.
    const auto each = [&](const char* array, const char* noun,
                          const std::function<std::string(const Json&, const std::string&)>& check) {
        const Json& a = member(doc, array);
        if (a.is_null()) return std::string();
        if (!a.is_array()) return std::string("\"") + array + "\" is not an array";
        for (size_t k = 0; k < a.size(); ++k) {
            const std::string why = check(a[k], std::string(noun) + " " + str(k));
            if (!why.empty()) return why;
        }
        return std::string();
    };
    std::string why = each("buffers", "buffer", [](const Json& o, const std::string& who) {
        return missing(o, who, {{"byteLength", Kind::Unsigned}});
    });
    if (why.empty())
        why = each("bufferViews", "buffer view", [](const Json& o, const std::string& who) {
            std::string w = missing(o, who, {{"buffer", Kind::Integer}, {"byteLength", Kind::Unsigned}});
            const Json& stride = member(o, "byteStride");
            if (w.empty() && !stride.is_null() &&
                (!stride.is_number_unsigned() || stride.get<uint64_t>() < 4 || stride.get<uint64_t>() > 252 ||
                 stride.get<uint64_t>() % 4 != 0))
                w = who + " has byteStride " + stride.dump() + "; glTF allows multiples of 4 from 4 to 252";
            return w;
        });
    if (why.empty())
        why = each("accessors", "accessor", [](const Json& o, const std::string& who) {
            return missing(o, who,
                           {{"componentType", Kind::Unsigned}, {"count", Kind::Unsigned}, {"type", Kind::String}});
        });
    const size_t accessors = member(doc, "accessors").is_array() ? member(doc, "accessors").size() : 0;
    if (why.empty())
        why = each("meshes", "mesh", [&](const Json& o, const std::string& who) {
            std::string w = missing(o, who, {{"primitives", Kind::Array}});
            for (size_t p = 0; w.empty() && p < o["primitives"].size(); ++p) {
                const Json& prim = o["primitives"][p];
                const std::string pwho = who + " primitive " + str(p);
                w = missing(prim, pwho, {{"attributes", Kind::Object}});
                const Json& indices = member(prim, "indices");
                if (!w.empty() || !indices.is_number_integer()) continue;
                const int64_t i = indices.get<int64_t>();
                if (i < 0 || uint64_t(i) >= accessors)
                    w = pwho + " refers to indices accessor " + std::to_string(i) + ", but there are " + str(accessors);
                else if (member(doc["accessors"][size_t(i)], "bufferView").is_null())
                    w = "accessor " + std::to_string(i) + " (indices of " + pwho + ") has no buffer view";
            }
            return w;
        });
    if (why.empty())
        why = each("animations", "animation", [](const Json& o, const std::string& who) {
            std::string w = missing(o, who, {{"channels", Kind::Array}, {"samplers", Kind::Array}});
            for (size_t c = 0; w.empty() && c < o["channels"].size(); ++c) {
                const std::string cwho = who + " channel " + str(c);
                w = missing(o["channels"][c], cwho, {{"sampler", Kind::Integer}, {"target", Kind::Object}});
                if (w.empty()) w = missing(o["channels"][c]["target"], cwho + " target", {{"path", Kind::String}});
            }
            for (size_t s = 0; w.empty() && s < o["samplers"].size(); ++s)
                w = missing(o["samplers"][s], who + " sampler " + str(s),
                            {{"input", Kind::Integer}, {"output", Kind::Integer}});
            return w;
        });
    if (why.empty())
        why = each("skins", "skin", [](const Json& o, const std::string& who) {
            return missing(o, who, {{"joints", Kind::Array}});
        });
    if (why.empty() && member(doc, "buffers").is_array()) why = checkBuffers(doc["buffers"], binary, binLength);
    return why;
}

}  // namespace dao::gltf
