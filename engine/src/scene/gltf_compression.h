// dao: compressed glTF geometry (internal to the glTF parser, gltf_accessors.cpp).
//
// Two extensions store geometry compressed; both are decoded right after parsing, into plain
// buffers, buffer views and accessors, so that every later read goes through the same checked
// accessor readers as uncompressed data:
// - EXT_meshopt_compression (gltfpack -c): a buffer view's bytes are a meshoptimizer stream
//   (vertex codec, index codec or index sequence, then an optional filter), decoded with
//   libmeshoptimizer. Any data works this way: geometry, skins, animations.
// - KHR_draco_mesh_compression: a primitive's attributes and indices are one Draco mesh, decoded
//   with libdraco.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "gltf_accessors.h"

namespace dao::gltf {

/// The most bytes the decoders of one model may produce together: a forged count in a stream of a
/// few bytes must not allocate gigabytes.
constexpr size_t kMaxDecodedBytes = size_t(1) << 29;

/// tinygltf refuses two things the compression extensions allow: a buffer without a URI that is
/// not the GLB's BIN chunk (EXT_meshopt_compression's "fallback" buffer, which a decoder never
/// reads), and an indices accessor without a buffer view (Draco's, filled by the decoder). For a
/// document that has either, returns a copy of the file (`binary`: a GLB laid out as `glb` says)
/// whose JSON gives each such fallback buffer one byte of data and each such accessor the Draco
/// buffer view of its primitive. Empty when the document needs no change, or when its JSON does not
/// parse (tinygltf then says why).
std::vector<unsigned char> acceptCompressed(const unsigned char* data, size_t size, bool binary,
                                            const GlbLayout& glb, const std::string& file);

/// Decodes, in place, every buffer view with EXT_meshopt_compression and every primitive with
/// KHR_draco_mesh_compression of a parsed model, and removes those extensions from them. Decoded
/// data goes into new buffers; Draco primitives get new accessors (their declared ones keep their
/// type, component type and count, which the decoded data must match). Throws InputError naming
/// the buffer view or primitive: a stream out of its buffer, a decoder failure, counts that do not
/// match, a mode, filter or stride the extension does not allow, more than kMaxDecodedBytes.
void decompress(tinygltf::Model& model, const std::string& file);

}  // namespace dao::gltf
