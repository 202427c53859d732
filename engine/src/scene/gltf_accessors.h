// dao: parsing, checked reading of glTF accessors, and the geometry repairs of the glTF importer
// (all internal to engine/src/scene/gltf_import.cpp).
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

#include "dao/scene.h"

#include <filesystem>

namespace tinygltf {
class Model;
class TinyGLTF;
}

namespace dao::gltf {

/// Throws InputError("<file>: <what>"), made printable(): file names and strings from the file
/// can hold newlines and bytes that are not text, and the message must stay one line.
[[noreturn]] void fail(const std::string& file, const std::string& what);

/// `text` as one printable line: control characters and bytes outside UTF-8 sequences become
/// \xNN; beyond `limit` bytes it is cut and ends in "...".
std::string printable(const std::string& text, size_t limit = 1000);

/// Parses a .gltf or .glb file (chosen by extension, case-insensitive) with tinygltf into `model`,
/// buffers loaded, images left encoded (gltf_materials.h decodes those drawn). Any failure: InputError saying what is wrong (see
/// diagnoseRefusal), else tinygltf's last error line. External files: see checkExternalFiles.
void parseFile(const std::string& path, tinygltf::Model& model, bool allowExternalFiles);
/// The same from bytes in memory (binary when they start with the GLB magic "glTF"): they have no
/// folder, so any external buffer or image URI is refused.
void parseMemory(const unsigned char* data, size_t size, const std::string& name, tinygltf::Model& model);

/// The files a model may make dao read (gltf_files.cpp): those in `folder` (absolute, symbolic
/// links resolved; empty for a model in memory), or with allowExternalFiles any regular file.
struct FileAccess {
    std::filesystem::path folder;
    bool allowExternalFiles = false;
};
FileAccess fileAccessFor(const std::string& modelPath, bool allowExternalFiles);
/// Refuses (InputError naming the object and its URI) any buffer or image URI of the glTF JSON
/// that is neither a data: URI nor, after percent-decoding and following symbolic links, a
/// regular file in access.folder: other schemes, absolute paths, paths that climb out, links that
/// point out, devices, FIFOs, sockets and folders. allowExternalFiles lifts the folder (and
/// absolute paths), not the rest.
void checkExternalFiles(const char* json, size_t length, const FileAccess& access, const std::string& name);
/// Makes `loader` read files only as `access` allows (tinygltf would also look in the working
/// directory), with no path expansion and no writes. `access` must outlive the loader's use.
void restrictFiles(tinygltf::TinyGLTF& loader, FileAccess& access);
/// Percent-decoding as tinygltf decodes a URI ("+" is a space); false on a malformed escape.
bool percentDecode(const std::string& uri, std::string& out);

/// Byte counts of a checked GLB container: JSON data at [20, 20 + jsonLength), BIN data (when
/// binLength > 0) at [28 + jsonLength, 28 + jsonLength + binLength).
struct GlbLayout {
    size_t length = 0;  ///< the header's total length (<= the bytes given; any rest is ignored)
    size_t jsonLength = 0;
    size_t binLength = 0;
};

/// Checks a GLB container (glTF 2.0 "Binary glTF Layout") before tinygltf reads it: the 12-byte
/// header (magic, version 2, a length within `size`), the JSON chunk and the optional BIN chunk,
/// each inside that length. tinygltf ignores the version, reports the rest only as "Invalid glTF
/// binary.", and accepts a BIN chunk whose length also covers its own 8-byte header, then reads
/// past the end of the data. Throws InputError naming the field.
GlbLayout checkGlb(const unsigned char* data, size_t size, const std::string& file);

/// Throws InputError when arrays and objects in the JSON text nest more than 512 deep: tinygltf
/// converts "extras" recursively and overflows the stack on a deep enough nesting. Strings are
/// skipped; the text need not be valid JSON.
void checkJsonDepth(const char* json, size_t size, const std::string& file);

/// For a document tinygltf refused (`json`: its JSON text; `binLength`: the GLB's BIN chunk size,
/// 0 for none or for .gltf): the first problem among those tinygltf reports without saying where,
/// or not at all: invalid JSON, a missing or mistyped required property, a byteStride outside
/// 4..252, an indices accessor out of range, a buffer larger than the BIN chunk, a data: URI that
/// is not base64 or not byteLength bytes. "" when none of these is found.
std::string diagnoseRefusal(const std::string& json, bool binary, size_t binLength);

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
    const char* usage;    ///< for messages, e.g. "POSITION", "indices", "animation output"
    int type;             ///< TINYGLTF_TYPE_SCALAR, _VEC3, _VEC4, _MAT4
    unsigned components;  ///< allowed component types (ComponentBits)
    /// For readFloats: integer components must carry normalized = true (they then map to [0, 1] or
    /// [-1, 1]). False allows plain integers converted to float (KHR_mesh_quantization positions).
    bool normalizedIntegers = true;
};

// In the three readers, `owner` names what uses the accessor, for messages: with the rule's usage
// it makes "accessor 3 (POSITION of mesh 0 primitive 1)".

/// Number of elements of accessor `index` (checked to be a valid index).
size_t accessorCount(const tinygltf::Model& model, int index, const AccessorRule& rule, const std::string& owner,
                     const std::string& file);

/// Reads accessor `index` as count * N floats (N components per element, matrices column-major),
/// applying sparse substitution. Every value is checked to be finite.
std::vector<float> readFloats(const tinygltf::Model& model, int index, const AccessorRule& rule,
                              const std::string& owner, const std::string& file);

/// Reads accessor `index` as count * N unsigned integers (unsigned component types only).
std::vector<uint32_t> readUints(const tinygltf::Model& model, int index, const AccessorRule& rule,
                                const std::string& owner, const std::string& file);

// ---- primitive repairs ----

/// Appends the triangles of `indices` (all < the vertex count, checked by the caller) drawn in
/// `mode` (TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN) to out's faces, dropping degenerate ones
/// (a repeated index: no area and no orientation). A trailing incomplete triangle is ignored.
void appendTriangles(int mode, const std::vector<uint32_t>& indices, Primitive& out);

/// Sets p.normals[v], for each v flagged in `needed`, to the normalised sum of the area-weighted
/// normals of the faces (triangles) around v; +Y (glTF's up) where that sum is zero.
void computeNormals(Primitive& p, const std::vector<bool>& needed);

/// Makes one vertex's influences valid, over all its sets (JOINTS_n/WEIGHTS_n, four each): weights
/// above -1e-4 but below 0 (exporter rounding) become 0; unless they already sum to 1 (within
/// 1e-5) they are divided by their sum; joints under a zero weight become 0; all-zero weights
/// become joint 0 with weight 1. Returns false for a clearly negative weight.
bool repairWeights(const std::vector<glm::uvec4*>& joints, const std::vector<glm::vec4*>& weights);

}  // namespace dao::gltf
