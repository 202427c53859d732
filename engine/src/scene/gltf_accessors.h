// dao: checked reading of glTF accessors (internal to the glTF importer).
//
// tinygltf parses the JSON and loads the buffers but checks almost nothing about how accessors,
// buffer views and buffers fit together. Everything that reads binary data goes through these
// helpers, which check every index and every byte range (in overflow-safe arithmetic) before the
// first byte is touched, so a hostile file can only ever produce an InputError.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace dao::gltf {

/// Throws InputError("<file>: <what>").
[[noreturn]] void fail(const std::string& file, const std::string& what);

/// Component types an accessor may use (bit mask).
enum ComponentBits : unsigned {
    kFloat = 1u << 0,
    kUnsignedByte = 1u << 1,
    kUnsignedShort = 1u << 2,
    kUnsignedInt = 1u << 3,
    kByte = 1u << 4,
    kShort = 1u << 5,
};

/// What a use of an accessor requires of it.
struct AccessorRule {
    const char* usage;  ///< for messages, e.g. "POSITION", "indices", "animation output"
    int type;           ///< TINYGLTF_TYPE_SCALAR, _VEC3, _VEC4, _MAT4
    unsigned components;  ///< allowed component types (ComponentBits)
    /// For readFloats: integer components must carry normalized = true (they then map to [0, 1] or
    /// [-1, 1]). False allows plain integers converted to float (KHR_mesh_quantization positions).
    bool normalizedIntegers = true;
};

/// Number of elements of accessor `index` (checked to be a valid index).
size_t accessorCount(const tinygltf::Model& model, int index, const AccessorRule& rule,
                     const std::string& file);

/// Reads accessor `index` as count * N floats (N components per element, matrices column-major),
/// applying sparse substitution. Every value is checked to be finite.
std::vector<float> readFloats(const tinygltf::Model& model, int index, const AccessorRule& rule,
                              const std::string& file);

/// Reads accessor `index` as count * N unsigned integers (unsigned component types only).
std::vector<uint32_t> readUints(const tinygltf::Model& model, int index, const AccessorRule& rule,
                                const std::string& file);

}  // namespace dao::gltf
