// dao: the glTF materials, textures and images dao draws (internal to gltf_import.cpp).
//
// Only the base colour of the metallic-roughness model is used: baseColorFactor, baseColorTexture
// with its sampler and texCoord set, and COLOR_0. Images are decoded with stb_image only when a
// material's base colour texture uses them, after checking their size from the header.
#pragma once

#include <string>

#include "dao/scene.h"

namespace tinygltf {
struct Image;
class Model;
struct Primitive;
}

namespace dao::gltf {

/// Most pixels along either side of a decoded image, and in all of a model's images together.
constexpr uint32_t kMaxImageSide = 16384;
constexpr uint64_t kMaxImagePixels = uint64_t(1) << 28;

/// tinygltf's image callback: keeps the encoded bytes of an image given by URI (tinygltf owns and
/// has bounds-checked them) for decodeImage; images in buffer views are read there instead.
bool keepEncodedImage(tinygltf::Image* image, int index, std::string* err, std::string* warn, int width, int height,
                      const unsigned char* bytes, int size, void* user);

/// Fills scene.materials, scene.textures and scene.images (decoding the images that some
/// material's base colour texture uses). Throws InputError on an index out of range, an unknown
/// sampler mode, or an image that is missing, cannot be decoded or is larger than the limits.
void importMaterials(const tinygltf::Model& model, const std::string& file, Scene& scene);

/// The primitive's material, and the vertex data its base colour reads: TEXCOORD_<texCoord> (when
/// the material has a texture and the primitive that set) and COLOR_0. `vertexCount` is the
/// POSITION count every attribute must match.
void importSurface(const tinygltf::Model& model, const tinygltf::Primitive& primitive, const Scene& scene,
                   size_t vertexCount, bool quantized, const std::string& who, const std::string& file,
                   Primitive& out);

}  // namespace dao::gltf
