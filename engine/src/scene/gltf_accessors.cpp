// dao: parsing glTF files, checked reading of accessors, primitive repairs. See gltf_accessors.h.
#include "gltf_accessors.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dao/error.h"
#include "gltf_compression.h"
#include "gltf_materials.h"

// glTF stores little-endian data and the decoders below memcpy it straight into host integers.
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the glTF accessor reader assumes a little-endian host"
#endif

namespace dao::gltf {

// A long path must not push the reason out of the message: each gets its own share.
void fail(const std::string& file, const std::string& what) {
    throw InputError(printable(file, 300) + ": " + printable(what, 700));
}

namespace {

// An accessor without a buffer view reads as zeros (then sparse substitution); nothing in the
// file's data bounds its count, so this limit keeps a forged count from allocating gigabytes.
constexpr uint64_t kMaxUnbackedElements = uint64_t(1) << 22;
// Any accessor: keeps element indices far inside uint32_t (data-backed counts are also bounded by
// the bytes actually present, which the range check enforces before anything is allocated).
constexpr uint64_t kMaxElements = uint64_t(1) << 28;

std::string str(uint64_t v) { return std::to_string(v); }

bool endsWithNoCase(const std::string& s, const std::string& suffix) {
    if (s.size() < suffix.size()) return false;
    return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(), [](char a, char b) {
        return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
    });
}

unsigned componentBit(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return kFloat;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return kUnsignedByte;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return kUnsignedShort;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return kUnsignedInt;
        case TINYGLTF_COMPONENT_TYPE_BYTE: return kByte;
        case TINYGLTF_COMPONENT_TYPE_SHORT: return kShort;
        default: return 0;
    }
}

size_t componentSize(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        case TINYGLTF_COMPONENT_TYPE_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        case TINYGLTF_COMPONENT_TYPE_SHORT: return 2;
        default: return 4;  // float, unsigned int (others never get past componentBit)
    }
}

const char* componentName(int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
        case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
        default: return "an unknown component type";
    }
}

// Components per element. Only the types that AccessorRule can ask for need to be exact: MAT2 and
// MAT3 of 1- and 2-byte components have column padding, and no rule accepts them.
int componentCount(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4: return 4;
        case TINYGLTF_TYPE_MAT2: return 4;
        case TINYGLTF_TYPE_MAT3: return 9;
        case TINYGLTF_TYPE_MAT4: return 16;
        default: return 0;
    }
}

const char* typeName(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return "SCALAR";
        case TINYGLTF_TYPE_VEC2: return "VEC2";
        case TINYGLTF_TYPE_VEC3: return "VEC3";
        case TINYGLTF_TYPE_VEC4: return "VEC4";
        case TINYGLTF_TYPE_MAT2: return "MAT2";
        case TINYGLTF_TYPE_MAT3: return "MAT3";
        case TINYGLTF_TYPE_MAT4: return "MAT4";
        default: return "an unknown type";
    }
}

// Checks that `count` (>= 1) elements of `elementSize` bytes, `stride` bytes apart, starting
// `offset` bytes into buffer view `view`, lie inside the view, and the view inside its buffer.
// Returns a pointer to the first element. `who` names the reader in messages.
const uint8_t* checkedRange(const tinygltf::Model& model, int view, uint64_t offset, uint64_t stride,
                            uint64_t elementSize, uint64_t count, const std::string& who,
                            const std::string& file) {
    if (view < 0 || size_t(view) >= model.bufferViews.size())
        fail(file, who + " refers to buffer view " + std::to_string(view) + ", but there are " +
                       str(model.bufferViews.size()));
    const tinygltf::BufferView& bv = model.bufferViews[size_t(view)];
    const std::string viewName = "buffer view " + std::to_string(view);
    if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
        fail(file, viewName + " refers to buffer " + std::to_string(bv.buffer) + ", but there are " +
                       str(model.buffers.size()));
    const std::vector<unsigned char>& data = model.buffers[size_t(bv.buffer)].data;
    const uint64_t size = data.size();
    if (uint64_t(bv.byteLength) > size || uint64_t(bv.byteOffset) > size - bv.byteLength)
        fail(file, viewName + " (offset " + str(bv.byteOffset) + ", length " + str(bv.byteLength) +
                       ") lies outside buffer " + std::to_string(bv.buffer) + " (" + str(size) + " bytes)");
    // offset + stride * (count - 1) + elementSize <= length, written so that nothing can overflow.
    const uint64_t length = bv.byteLength;
    if (elementSize > length || offset > length - elementSize ||
        (count > 1 && count - 1 > (length - elementSize - offset) / stride))
        fail(file, who + " reads past the end of " + viewName);
    return data.data() + bv.byteOffset + offset;
}

// Where the elements of a checked accessor are.
struct Layout {
    const tinygltf::Accessor* accessor = nullptr;
    std::string who;                // "accessor 3 (POSITION)"
    const uint8_t* data = nullptr;  // null: no buffer view, elements are zero before sparse
    uint64_t stride = 0;
    uint64_t count = 0;
    int components = 0;
    size_t componentBytes = 0;
};

Layout checkAccessor(const tinygltf::Model& model, int index, const AccessorRule& rule, const std::string& owner,
                     const std::string& file) {
    const std::string usage = std::string(rule.usage) + " of " + owner;  // "POSITION of mesh 0 primitive 1"
    if (index < 0 || size_t(index) >= model.accessors.size())
        fail(file, usage + " refers to accessor " + std::to_string(index) + ", but there are " +
                       str(model.accessors.size()));
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    Layout l;
    l.accessor = &a;
    l.who = "accessor " + std::to_string(index) + " (" + usage + ")";
    if (a.type != rule.type)
        fail(file, l.who + " has type " + typeName(a.type) + ", expected " + typeName(rule.type));
    if ((componentBit(a.componentType) & rule.components) == 0)
        fail(file, l.who + " has component type " + componentName(a.componentType) + ", which " + rule.usage +
                       " does not allow");
    if (a.count == 0) fail(file, l.who + " has no elements");
    if (uint64_t(a.count) > kMaxElements)
        fail(file, l.who + " claims an absurd count of " + str(a.count) + " elements");
    l.count = a.count;
    l.components = componentCount(a.type);
    l.componentBytes = componentSize(a.componentType);
    const uint64_t elementSize = uint64_t(l.components) * l.componentBytes;
    if (a.bufferView >= 0) {
        if (size_t(a.bufferView) >= model.bufferViews.size())
            fail(file, l.who + " refers to buffer view " + std::to_string(a.bufferView) + ", but there are " +
                           str(model.bufferViews.size()));
        const uint64_t viewStride = model.bufferViews[size_t(a.bufferView)].byteStride;
        l.stride = viewStride == 0 ? elementSize : viewStride;
        if (l.stride < elementSize || l.stride > 252)
            fail(file,
                 l.who + " has byte stride " + str(l.stride) + " for " + str(elementSize) + "-byte elements");
        l.data = checkedRange(model, a.bufferView, a.byteOffset, l.stride, elementSize, l.count, l.who, file);
    } else if (a.bufferView != -1) {
        fail(file, l.who + " refers to buffer view " + std::to_string(a.bufferView));
    } else if (l.count > kMaxUnbackedElements) {
        fail(file, l.who + " has no buffer view and an absurd count of " + str(l.count));
    }
    return l;
}

float decodeFloat(const uint8_t* p, int componentType, bool normalized) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? float(p[0]) / 255.0f : float(p[0]);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? float(v) / 65535.0f : float(v);
        }
        // Signed normalized values: c / max, and the most negative code also maps to -1 (glTF 2.0
        // "Animations", the same rule as Vulkan's SNORM).
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
        }
        default: {  // UNSIGNED_INT
            uint32_t v;
            std::memcpy(&v, p, 4);
            return normalized ? float(double(v) / 4294967295.0) : float(v);
        }
    }
}

uint32_t decodeUint(const uint8_t* p, int componentType, bool /*normalized*/) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        default: {  // UNSIGNED_INT; the rules admit no signed or float types for integer reads
            uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
    }
}

template <typename T>
std::vector<T> readAccessor(const tinygltf::Model& model, int index, const AccessorRule& rule,
                            const std::string& owner, const std::string& file,
                            T (*decode)(const uint8_t*, int, bool)) {
    const Layout l = checkAccessor(model, index, rule, owner, file);
    const tinygltf::Accessor& a = *l.accessor;
    const size_t n = size_t(l.count) * size_t(l.components);
    std::vector<T> out(n, T(0));
    if (l.data) {
        for (uint64_t i = 0; i < l.count; ++i) {
            const uint8_t* element = l.data + i * l.stride;
            for (int c = 0; c < l.components; ++c)
                out[size_t(i) * size_t(l.components) + size_t(c)] =
                    decode(element + size_t(c) * l.componentBytes, a.componentType, a.normalized);
        }
    }
    if (!a.sparse.isSparse) return out;

    // Sparse substitution: `count` (index, value) pairs, indices strictly increasing, both arrays
    // tightly packed in their own buffer views.
    const auto& s = a.sparse;
    if (s.count < 1 || uint64_t(s.count) > l.count)
        fail(file, l.who + " has a sparse count of " + std::to_string(s.count) + " for " + str(l.count) +
                       " elements");
    const unsigned indexBit = componentBit(s.indices.componentType);
    if ((indexBit & (kUnsignedByte | kUnsignedShort | kUnsignedInt)) == 0)
        fail(file, l.who + " has sparse indices of component type " + componentName(s.indices.componentType));
    if (s.indices.byteOffset < 0 || s.values.byteOffset < 0)
        fail(file, l.who + " has a negative sparse byte offset");
    const size_t indexBytes = componentSize(s.indices.componentType);
    const uint64_t elementSize = uint64_t(l.components) * l.componentBytes;
    const uint8_t* indices =
        checkedRange(model, s.indices.bufferView, uint64_t(s.indices.byteOffset), indexBytes, indexBytes,
                     uint64_t(s.count), l.who + " sparse indices", file);
    const uint8_t* values =
        checkedRange(model, s.values.bufferView, uint64_t(s.values.byteOffset), elementSize, elementSize,
                     uint64_t(s.count), l.who + " sparse values", file);
    int64_t previous = -1;
    for (size_t k = 0; k < size_t(s.count); ++k) {
        const uint32_t target = decodeUint(indices + k * indexBytes, s.indices.componentType, false);
        if (int64_t(target) <= previous)
            fail(file, l.who + " has sparse indices that are not strictly increasing");
        if (target >= l.count)
            fail(file, l.who + " has sparse index " + str(target) + " >= its count " + str(l.count));
        previous = target;
        for (int c = 0; c < l.components; ++c)
            out[size_t(target) * size_t(l.components) + size_t(c)] = decode(
                values + k * elementSize + size_t(c) * l.componentBytes, a.componentType, a.normalized);
    }
    return out;
}

// The last non-empty line of tinygltf's errors: it appends the fatal one last, after notes it
// also writes on success (e.g. "'inverseBindMatrices' property is missing in Skin.").
std::string lastLine(const std::string& err) {
    std::istringstream in(err);
    std::string line, last;
    while (std::getline(in, line)) {
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
        if (!line.empty()) last = line;
    }
    return printable(last, 300);
}

// Parses a whole .glb (binary) or .gltf file held in memory; external files resolve against the
// folder of `access`, and only as it allows.
void parseBytes(const unsigned char* data, size_t size, bool binary, FileAccess access, const std::string& name,
                tinygltf::Model& model) {
    if (size > 0xFFFFFFFFu) fail(name, "larger than 4 GiB");
    GlbLayout glb;
    if (binary) {
        glb = checkGlb(data, size, name);
        size = glb.length;
    }
    const char* json = reinterpret_cast<const char*>(data) + (binary ? 20 : 0);
    const size_t jsonLength = binary ? glb.jsonLength : size;
    checkJsonDepth(json, jsonLength, name);
    try {
        checkExternalFiles(json, jsonLength, access, name);
    } catch (const std::bad_alloc&) {
        fail(name, "too large to check its URIs");
    }
    // What tinygltf reads: the file itself, or the copy that lets it accept compressed geometry.
    const std::vector<unsigned char> accepted = acceptCompressed(data, size, binary, glb, name);
    const unsigned char* parsed = accepted.empty() ? data : accepted.data();
    const size_t parsedSize = accepted.empty() ? size : accepted.size();
    const std::string baseDir = access.folder.string();
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keepEncodedImage, nullptr);  // decoded later, if used
    restrictFiles(loader, access);
    std::string err, warn;
    bool ok = false;
    try {
        ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, parsed, static_cast<unsigned int>(parsedSize),
                                                  baseDir)
                    : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(parsed),
                                                 static_cast<unsigned int>(parsedSize), baseDir);
    } catch (const std::exception& e) {
        fail(name, std::string("the glTF parser failed: ") + e.what());
    }
    if (ok) {
        decompress(model, name);
        return;
    }
    // Diagnose what tinygltf read: the accepted copy, when there is one.
    std::string parsedJson(json, jsonLength);
    if (!accepted.empty()) {
        uint32_t length = 0;
        if (binary) std::memcpy(&length, accepted.data() + 12, 4);
        parsedJson = binary ? std::string(reinterpret_cast<const char*>(accepted.data()) + 20, length)
                            : std::string(accepted.begin(), accepted.end());
    }
    std::string why = diagnoseRefusal(parsedJson, binary, glb.binLength);
    if (why.empty()) why = lastLine(err);
    fail(name, why.empty() ? std::string("not a valid glTF file") : why);
}

}  // namespace

void parseFile(const std::string& path, tinygltf::Model& model, bool allowExternalFiles) {
    const bool binary = endsWithNoCase(path, ".glb");
    if (!binary && !endsWithNoCase(path, ".gltf"))
        fail(path, "not a glTF file (expected the extension .gltf or .glb)");
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) fail(path, "cannot read the file (" + ec.message() + ")");
    if (size == 0) fail(path, "the file is empty");
    if (size > 0xFFFFFFFFu) fail(path, "larger than 4 GiB");
    std::vector<unsigned char> bytes(static_cast<size_t>(size));
    std::ifstream in(path, std::ios::binary);
    if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size))) fail(path, "cannot read the file");
    parseBytes(bytes.data(), bytes.size(), binary, fileAccessFor(path, allowExternalFiles), path, model);
}

void parseMemory(const unsigned char* data, size_t size, const std::string& name, tinygltf::Model& model) {
    if (size == 0) fail(name, "no data");
    parseBytes(data, size, size >= 4 && std::memcmp(data, "glTF", 4) == 0, FileAccess{}, name, model);
}

size_t accessorCount(const tinygltf::Model& model, int index, const AccessorRule& rule, const std::string& owner,
                     const std::string& file) {
    return size_t(checkAccessor(model, index, rule, owner, file).count);
}

std::vector<float> readFloats(const tinygltf::Model& model, int index, const AccessorRule& rule,
                              const std::string& owner, const std::string& file) {
    const Layout l = checkAccessor(model, index, rule, owner, file);
    if (l.accessor->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && rule.normalizedIntegers &&
        !l.accessor->normalized)
        fail(file, l.who + " holds integers that are not marked normalized");
    std::vector<float> values = readAccessor<float>(model, index, rule, owner, file, decodeFloat);
    for (size_t i = 0; i < values.size(); ++i)
        if (!std::isfinite(values[i]))
            fail(file, l.who + " holds a non-finite value in element " + str(i / size_t(l.components)));
    return values;
}

std::vector<uint32_t> readUints(const tinygltf::Model& model, int index, const AccessorRule& rule,
                                const std::string& owner, const std::string& file) {
    // decodeUint knows only the unsigned types; a rule admitting others is a bug in the caller.
    if ((rule.components & ~unsigned(kUnsignedByte | kUnsignedShort | kUnsignedInt)) != 0)
        throw std::logic_error("readUints: rule for " + std::string(rule.usage) +
                               " admits non-integer components");
    return readAccessor<uint32_t>(model, index, rule, owner, file, decodeUint);
}

void appendTriangles(int mode, const std::vector<uint32_t>& idx, Primitive& out) {
    const auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
        if (a == b || b == c || a == c) return;
        out.faceVertexCounts.push_back(3);
        out.faceVertexIndices.insert(out.faceVertexIndices.end(), {a, b, c});
    };
    const size_t count = idx.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < count; i += 3) emit(idx[i], idx[i + 1], idx[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // glTF 2.0 "Meshes": triangle i is (p_i, p_{i+1+i%2}, p_{i+2-i%2}); swapping the two later
        // corners of every odd triangle keeps the whole strip's winding.
        for (size_t i = 0; i + 2 < count; ++i) emit(idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {  // triangle i is (p_{i+1}, p_{i+2}, p_0)
        for (size_t i = 0; i + 2 < count; ++i) emit(idx[i + 1], idx[i + 2], idx[0]);
    }
}

void computeNormals(Primitive& p, const std::vector<bool>& needed) {
    // The unnormalised cross product of two edges is twice the triangle's area times its unit
    // normal, so summing it weights each face by its area.
    std::vector<glm::vec3> sum(p.positions.size(), glm::vec3(0.0f));
    for (size_t f = 0; f < p.faceVertexCounts.size(); ++f) {
        const uint32_t* t = &p.faceVertexIndices[3 * f];
        const glm::vec3 c =
            glm::cross(p.positions[t[1]] - p.positions[t[0]], p.positions[t[2]] - p.positions[t[0]]);
        for (int k = 0; k < 3; ++k) sum[t[k]] += c;
    }
    p.normals.resize(p.positions.size(), glm::vec3(0.0f));
    for (size_t v = 0; v < p.positions.size(); ++v) {
        if (!needed[v]) continue;
        const float len = glm::length(sum[v]);
        p.normals[v] = len > 0.0f && std::isfinite(len) ? sum[v] / len : glm::vec3(0, 1, 0);
    }
}

bool repairWeights(const std::vector<glm::uvec4*>& joints, const std::vector<glm::vec4*>& weights) {
    constexpr float kTolerance = 1e-4f;
    float sum = 0.0f;
    for (glm::vec4* w : weights)
        for (int c = 0; c < 4; ++c) {
            if ((*w)[c] < -kTolerance) return false;
            (*w)[c] = std::max((*w)[c], 0.0f);
            sum += (*w)[c];
        }
    if (!(sum > 0.0f)) {
        for (size_t s = 0; s < joints.size(); ++s) {
            *joints[s] = glm::uvec4(0);
            *weights[s] = s == 0 ? glm::vec4(1, 0, 0, 0) : glm::vec4(0.0f);
        }
        return true;
    }
    // Weights that already sum to 1 are kept exactly; others are scaled to sum 1.
    if (std::abs(sum - 1.0f) > 1e-5f)
        for (glm::vec4* w : weights) *w /= sum;
    for (size_t s = 0; s < joints.size(); ++s)
        for (int c = 0; c < 4; ++c)
            if ((*weights[s])[c] == 0.0f) (*joints[s])[c] = 0;
    return true;
}

}  // namespace dao::gltf
