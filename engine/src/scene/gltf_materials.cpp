// dao: glTF materials, textures, samplers and images (base colour only). See gltf_materials.h.
#include "gltf_materials.h"

#include <stb_image.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "gltf_accessors.h"

namespace dao::gltf {

namespace {

constexpr unsigned kAnyInt16 = kByte | kUnsignedByte | kShort | kUnsignedShort;

// glTF 2.0, "Meshes": TEXCOORD_n is float or normalized unsigned byte/short, COLOR_0 too;
// KHR_mesh_quantization admits signed and non-normalized integer texture coordinates.
const AccessorRule kTexcoordRule{"TEXCOORD", TINYGLTF_TYPE_VEC2, kFloat | kUnsignedByte | kUnsignedShort};
const AccessorRule kQuantizedTexcoordRule{"TEXCOORD", TINYGLTF_TYPE_VEC2, kFloat | kAnyInt16, false};
const AccessorRule kColor3Rule{"COLOR_0", TINYGLTF_TYPE_VEC3, kFloat | kUnsignedByte | kUnsignedShort};
const AccessorRule kColor4Rule{"COLOR_0", TINYGLTF_TYPE_VEC4, kFloat | kUnsignedByte | kUnsignedShort};

std::string str(size_t v) { return std::to_string(v); }

void checkIndex(int index, size_t size, const std::string& who, const char* what, const std::string& file) {
    if (index < 0 || size_t(index) >= size)
        fail(file, who + " refers to " + what + " " + std::to_string(index) + ", but there are " + str(size));
}

TextureFilter filterOf(int glFilter, bool& mipmaps, TextureFilter& mipFilter, const std::string& who,
                       const std::string& file) {
    switch (glFilter) {
        case TINYGLTF_TEXTURE_FILTER_NEAREST: mipmaps = false; return TextureFilter::Nearest;
        case TINYGLTF_TEXTURE_FILTER_LINEAR: mipmaps = false; return TextureFilter::Linear;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST: mipFilter = TextureFilter::Nearest; return TextureFilter::Nearest;
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST: mipFilter = TextureFilter::Nearest; return TextureFilter::Linear;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR: mipFilter = TextureFilter::Linear; return TextureFilter::Nearest;
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR: mipFilter = TextureFilter::Linear; return TextureFilter::Linear;
        default: fail(file, who + " has an unknown filter " + std::to_string(glFilter));
    }
}

TextureWrap wrapOf(int glWrap, const std::string& who, const std::string& file) {
    switch (glWrap) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT: return TextureWrap::Repeat;
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return TextureWrap::ClampToEdge;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return TextureWrap::MirroredRepeat;
        default: fail(file, who + " has an unknown wrap mode " + std::to_string(glWrap));
    }
}

// The sampler of glTF sampler `index` (-1: glTF's defaults, with a linear mip chain as viewers use).
TextureSampler samplerOf(const tinygltf::Model& m, int index, const std::string& file) {
    TextureSampler s;
    if (index < 0) return s;
    const tinygltf::Sampler& src = m.samplers[size_t(index)];
    const std::string who = "sampler " + str(size_t(index));
    bool unused = false;
    TextureFilter unusedMip = TextureFilter::Linear;
    if (src.magFilter != -1) {
        if (src.magFilter != TINYGLTF_TEXTURE_FILTER_NEAREST && src.magFilter != TINYGLTF_TEXTURE_FILTER_LINEAR)
            fail(file, who + " has an unknown magFilter " + std::to_string(src.magFilter));
        s.magFilter = filterOf(src.magFilter, unused, unusedMip, who, file);
    }
    if (src.minFilter != -1) s.minFilter = filterOf(src.minFilter, s.mipmaps, s.mipFilter, who, file);
    s.wrapS = wrapOf(src.wrapS, who, file);
    s.wrapT = wrapOf(src.wrapT, who, file);
    return s;
}

// The encoded bytes of image `index`: kept by keepEncodedImage (URI), or its buffer view.
std::vector<unsigned char> encodedBytes(const tinygltf::Model& m, size_t index, const std::string& file) {
    const tinygltf::Image& img = m.images[index];
    const std::string who = "image " + str(index);
    if (img.bufferView < 0) return img.image;
    checkIndex(img.bufferView, m.bufferViews.size(), who, "buffer view", file);
    const tinygltf::BufferView& view = m.bufferViews[size_t(img.bufferView)];
    checkIndex(view.buffer, m.buffers.size(), "buffer view " + std::to_string(img.bufferView), "buffer", file);
    const std::vector<unsigned char>& data = m.buffers[size_t(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
        fail(file, who + ": buffer view " + std::to_string(img.bufferView) + " reads past the end of buffer " +
                       std::to_string(view.buffer));
    return std::vector<unsigned char>(data.begin() + std::ptrdiff_t(view.byteOffset),
                                      data.begin() + std::ptrdiff_t(view.byteOffset + view.byteLength));
}

// Decodes image `index` to RGBA8; `pixels` counts the pixels of the model's images so far.
Image decodeImage(const tinygltf::Model& m, size_t index, uint64_t& pixels, const std::string& file) {
    const std::string who = "image " + str(index);
    const std::vector<unsigned char> bytes = encodedBytes(m, index, file);
    if (bytes.empty()) fail(file, who + " has no data (a missing file, or an empty buffer view)");
    if (bytes.size() > size_t(std::numeric_limits<int>::max())) fail(file, who + " is larger than 2 GiB");
    // glTF images are PNG or JPEG; stb_image's other decoders (GIF, PSD, HDR, ...) are not offered
    // a model's bytes.
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    const bool isPng = bytes.size() >= 8 && std::equal(png, png + 8, bytes.begin());
    const bool isJpeg = bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
    if (!isPng && !isJpeg) fail(file, who + " cannot be decoded (neither PNG nor JPEG, the formats of glTF)");
    int w = 0, h = 0, channels = 0;
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &channels))
        fail(file, who + " cannot be decoded (" + std::string(stbi_failure_reason()) + ")");
    if (w <= 0 || h <= 0 || uint32_t(w) > kMaxImageSide || uint32_t(h) > kMaxImageSide)
        fail(file, who + " is " + std::to_string(w) + "x" + std::to_string(h) + " pixels; dao decodes at most " +
                       std::to_string(kMaxImageSide) + " along a side");
    pixels += uint64_t(w) * uint64_t(h);
    if (pixels > kMaxImagePixels)
        fail(file, who + ": the model's images hold more than " + std::to_string(kMaxImagePixels) + " pixels");
    int dw = 0, dh = 0;
    stbi_uc* rgba = stbi_load_from_memory(bytes.data(), int(bytes.size()), &dw, &dh, &channels, 4);
    if (!rgba) fail(file, who + " cannot be decoded (" + std::string(stbi_failure_reason()) + ")");
    Image out;
    out.name = m.images[index].name;
    out.width = uint32_t(dw);
    out.height = uint32_t(dh);
    out.rgba.assign(rgba, rgba + size_t(dw) * size_t(dh) * 4);
    stbi_image_free(rgba);
    if (dw != w || dh != h) fail(file, who + " decodes to another size than its header says");
    return out;
}

// A JSON number of KHR_texture_transform, finite in float.
float transformNumber(const tinygltf::Value& v, const std::string& who, const std::string& file) {
    if (!v.IsNumber() || !std::isfinite(float(v.GetNumberAsDouble())))
        fail(file, who + ": KHR_texture_transform holds a value that is not a finite number");
    return float(v.GetNumberAsDouble());
}

glm::vec2 transformPair(const tinygltf::Value& ext, const char* key, glm::vec2 fallback, const std::string& who,
                        const std::string& file) {
    if (!ext.Has(key)) return fallback;
    const tinygltf::Value& a = ext.Get(key);
    if (!a.IsArray() || a.ArrayLen() != 2)
        fail(file, who + ": KHR_texture_transform's " + key + " is not an array of two numbers");
    return {transformNumber(a.Get(0), who, file), transformNumber(a.Get(1), who, file)};
}

void readTextureTransform(const tinygltf::Value& ext, const std::string& who, const std::string& file, Material& m,
                          int& texCoord) {
    if (!ext.IsObject()) fail(file, who + ": KHR_texture_transform is not an object");
    m.uvOffset = transformPair(ext, "offset", glm::vec2(0.0f), who, file);
    m.uvScale = transformPair(ext, "scale", glm::vec2(1.0f), who, file);
    if (ext.Has("rotation")) m.uvRotation = transformNumber(ext.Get("rotation"), who, file);
    if (ext.Has("texCoord")) {
        const tinygltf::Value& t = ext.Get("texCoord");
        if (!t.IsInt()) fail(file, who + ": KHR_texture_transform's texCoord is not an integer");
        texCoord = t.GetNumberAsInt();
    }
}

}  // namespace

bool keepEncodedImage(tinygltf::Image* image, int, std::string*, std::string*, int, int, const unsigned char* bytes,
                      int size, void*) {
    if (image->bufferView < 0 && bytes && size > 0) {
        image->image.assign(bytes, bytes + size);
        image->as_is = true;
    }
    return true;
}

void importMaterials(const tinygltf::Model& m, const std::string& file, Scene& scene) {
    std::vector<bool> used(m.images.size(), false);
    for (size_t t = 0; t < m.textures.size(); ++t) {
        const tinygltf::Texture& src = m.textures[t];
        const std::string who = "texture " + str(t);
        Texture dst;
        if (src.sampler != -1) checkIndex(src.sampler, m.samplers.size(), who, "sampler", file);
        dst.sampler = samplerOf(m, src.sampler, file);
        // A texture whose only source is in an extension (KHR_texture_basisu, EXT_texture_webp)
        // has none here and is drawn as no texture.
        if (src.source != -1) {
            checkIndex(src.source, m.images.size(), who, "image", file);
            dst.image = src.source;
        }
        scene.textures.push_back(dst);
    }
    for (size_t i = 0; i < m.materials.size(); ++i) {
        const tinygltf::Material& src = m.materials[i];
        const std::string who = "material " + str(i);
        Material dst;
        dst.name = src.name;
        const std::vector<double>& c = src.pbrMetallicRoughness.baseColorFactor;
        if (c.size() != 4 || !std::all_of(c.begin(), c.end(), [](double x) { return std::isfinite(float(x)); }))
            fail(file, who + " has an invalid baseColorFactor");
        dst.baseColorFactor = glm::vec4(c[0], c[1], c[2], c[3]);
        const tinygltf::TextureInfo& info = src.pbrMetallicRoughness.baseColorTexture;
        const auto transform = info.extensions.find("KHR_texture_transform");
        int texCoord = info.texCoord;
        if (transform != info.extensions.end()) readTextureTransform(transform->second, who, file, dst, texCoord);
        if (info.index != -1) {
            checkIndex(info.index, scene.textures.size(), who, "texture", file);
            if (texCoord < 0 || texCoord > 31)
                fail(file, who + " has an invalid texCoord " + std::to_string(texCoord));
            const int image = scene.textures[size_t(info.index)].image;
            if (image >= 0) {
                dst.baseColorTexture = info.index;
                dst.texCoord = texCoord;
                used[size_t(image)] = true;
            }
        }
        scene.materials.push_back(dst);
    }
    scene.images.resize(m.images.size());
    uint64_t pixels = 0;
    for (size_t i = 0; i < m.images.size(); ++i)
        if (used[i]) scene.images[i] = decodeImage(m, i, pixels, file);
}

void importSurface(const tinygltf::Model& m, const tinygltf::Primitive& src, const Scene& scene, size_t n,
                   bool quantized, const std::string& who, const std::string& file, Primitive& out) {
    const auto attribute = [&](const std::string& name) {
        const auto it = src.attributes.find(name);
        return it == src.attributes.end() ? -1 : it->second;
    };
    const auto sameCount = [&](int accessor, const AccessorRule& rule) {
        if (accessorCount(m, accessor, rule, who, file) != n)
            fail(file, who + ": " + rule.usage + " has a different count than POSITION (" + str(n) + ")");
    };
    if (src.material != -1) {
        checkIndex(src.material, scene.materials.size(), who, "material", file);
        const Material& material = scene.materials[size_t(src.material)];
        out.material = src.material;
        out.baseColor = material.baseColorFactor;
        // A texture without its TEXCOORD set (invalid glTF, but written by exporters) is not drawn.
        const int texcoord = material.baseColorTexture >= 0 ? attribute("TEXCOORD_" + std::to_string(material.texCoord)) : -1;
        if (texcoord >= 0) {
            AccessorRule rule = quantized ? kQuantizedTexcoordRule : kTexcoordRule;
            const std::string usage = "TEXCOORD_" + std::to_string(material.texCoord);
            rule.usage = usage.c_str();
            sameCount(texcoord, rule);
            const std::vector<float> f = readFloats(m, texcoord, rule, who, file);
            // KHR_texture_transform is affine, so applying it before subdivision is exact.
            const float c = std::cos(material.uvRotation), s = std::sin(material.uvRotation);
            out.texcoords.resize(n);
            for (size_t v = 0; v < n; ++v) {
                const glm::vec2 uv = material.uvScale * glm::vec2(f[2 * v], f[2 * v + 1]);
                out.texcoords[v] = material.uvOffset + glm::vec2(c * uv.x + s * uv.y, -s * uv.x + c * uv.y);
            }
        }
    }
    const int color = attribute("COLOR_0");
    if (color >= 0) {
        const bool rgb = color < int(m.accessors.size()) && m.accessors[size_t(color)].type == TINYGLTF_TYPE_VEC3;
        const AccessorRule& rule = rgb ? kColor3Rule : kColor4Rule;
        sameCount(color, rule);
        const std::vector<float> f = readFloats(m, color, rule, who, file);
        const size_t k = rgb ? 3 : 4;
        out.colors.resize(n);
        for (size_t v = 0; v < n; ++v)
            out.colors[v] = glm::vec4(f[k * v], f[k * v + 1], f[k * v + 2], rgb ? 1.0f : f[k * v + 3]);
    }
}

}  // namespace dao::gltf
