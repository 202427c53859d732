// dao: decoding EXT_meshopt_compression and KHR_draco_mesh_compression. See gltf_compression.h.
#include "gltf_compression.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <draco/compression/decode.h>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

namespace dao::gltf {

namespace {

using Json = nlohmann::json;

std::string str(uint64_t v) { return std::to_string(v); }

const Json& member(const Json& o, const char* key) {
    static const Json none;
    if (!o.is_object()) return none;
    const auto it = o.find(key);
    return it == o.end() ? none : *it;
}

// One byte of data for a fallback buffer, which no reader uses once the views are decoded.
constexpr const char* kPlaceholderUri = "data:application/octet-stream;base64,AA==";

// tinygltf keeps the numbers of an extension as int, so a larger one would arrive cut to 32 bits.
void checkIntegers(const Json& ext, const std::string& who, const std::string& file) {
    for (const auto& [key, value] : ext.items())
        if (value.is_number() && !(value.is_number_unsigned() && value.get<uint64_t>() <= 0x7FFFFFFFu))
            fail(file, who + " has an invalid " + printable(key, 40) + " " + printable(value.dump(), 40));
}

// The edits acceptCompressed describes; true when the document changed.
bool acceptCompressedJson(Json& doc, bool binary, const std::string& file) {
    bool changed = false;
    const Json& views = member(doc, "bufferViews");
    for (size_t v = 0; views.is_array() && v < views.size(); ++v) {
        const Json& ext = member(member(views[v], "extensions"), "EXT_meshopt_compression");
        if (ext.is_object()) checkIntegers(ext, "buffer view " + str(v) + " (EXT_meshopt_compression)", file);
    }
    // A document that uses EXT_meshopt_compression may give any buffer other than the BIN chunk no
    // data (its "fallback" flag is optional): a view in it that is not compressed is refused later.
    const Json& used = member(doc, "extensionsUsed");
    const bool meshopt = used.is_array() && std::find(used.begin(), used.end(), "EXT_meshopt_compression") != used.end();
    const auto buffers = doc.find("buffers");
    for (size_t b = 0; meshopt && buffers != doc.end() && buffers->is_array() && b < buffers->size(); ++b) {
        Json& buffer = (*buffers)[b];
        if ((binary && b == 0) || !buffer.is_object() || buffer.contains("uri")) continue;
        buffer["byteLength"] = 1;
        buffer["uri"] = kPlaceholderUri;
        changed = true;
    }
    const auto found = doc.find("accessors");
    static Json none;
    Json& accessors = found == doc.end() ? none : *found;
    const Json& meshes = member(doc, "meshes");
    for (size_t m = 0; meshes.is_array() && m < meshes.size(); ++m) {
        const Json& primitives = member(meshes[m], "primitives");
        for (size_t p = 0; primitives.is_array() && p < primitives.size(); ++p) {
            const Json& draco = member(member(primitives[p], "extensions"), "KHR_draco_mesh_compression");
            const std::string who = "mesh " + str(m) + " primitive " + str(p) + " (KHR_draco_mesh_compression)";
            if (draco.is_object()) {
                checkIntegers(draco, who, file);
                checkIntegers(member(draco, "attributes"), who + " attributes", file);
            }
            const Json& indices = member(primitives[p], "indices");
            if (!draco.is_object() || !indices.is_number_unsigned() || !accessors.is_array() ||
                indices.get<uint64_t>() >= accessors.size())
                continue;
            Json& accessor = accessors[indices.get<size_t>()];
            if (!accessor.is_object() || accessor.contains("bufferView")) continue;
            const Json& view = member(draco, "bufferView");
            const size_t viewCount = views.is_array() ? views.size() : 0;
            if (!view.is_number_unsigned() || view.get<uint64_t>() >= viewCount)
                fail(file, who + " has no valid bufferView (there are " + str(viewCount) + ")");
            accessor["bufferView"] = view;
            changed = true;
        }
    }
    return changed;
}

void appendU32(std::vector<unsigned char>& out, uint32_t v) {
    unsigned char bytes[4];
    std::memcpy(bytes, &v, 4);
    out.insert(out.end(), bytes, bytes + 4);
}

// ---- reading the extension objects (tinygltf::Value) ----

struct ExtensionReader {
    const tinygltf::Value& ext;
    std::string who;
    const std::string& file;

    bool has(const char* key) const { return ext.Has(key); }
    // A non-negative integer property; absent: `fallback`, or an error when there is none.
    uint64_t integer(const char* key, int64_t fallback = -1) const {
        if (!ext.Has(key)) {
            if (fallback < 0) fail(file, who + " has no " + key);
            return uint64_t(fallback);
        }
        const tinygltf::Value& v = ext.Get(key);
        const double d = v.IsNumber() ? v.GetNumberAsDouble() : -1.0;
        if (!(d >= 0.0 && d <= 9007199254740992.0 && d == std::floor(d)))
            fail(file, who + " has an invalid " + key);
        return uint64_t(d);
    }
    std::string string(const char* key, const char* fallback) const {
        if (!ext.Has(key)) {
            if (!fallback) fail(file, who + " has no " + key);
            return fallback;
        }
        const tinygltf::Value& v = ext.Get(key);
        if (!v.IsString()) fail(file, who + " has an invalid " + key);
        return v.Get<std::string>();
    }
};

// Bytes [offset, offset + length) of buffer `buffer`, checked to exist.
const unsigned char* sourceBytes(const tinygltf::Model& model, uint64_t buffer, uint64_t offset, uint64_t length,
                                 const std::string& who, const std::string& file) {
    if (buffer >= model.buffers.size())
        fail(file, who + " refers to buffer " + str(buffer) + ", but there are " + str(model.buffers.size()));
    const uint64_t size = model.buffers[size_t(buffer)].data.size();
    if (length > size || offset > size - length)
        fail(file, who + " reads bytes " + str(offset) + " to " + str(offset) + " + " + str(length) +
                       " of buffer " + str(buffer) + ", which has " + str(size));
    return model.buffers[size_t(buffer)].data.data() + offset;
}

class Decoder {
public:
    Decoder(tinygltf::Model& model, const std::string& file) : m_(model), file_(file) {}

    void run() {
        for (size_t v = 0; v < m_.bufferViews.size(); ++v) {
            auto& extensions = m_.bufferViews[v].extensions;
            const auto it = extensions.find("EXT_meshopt_compression");
            if (it == extensions.end()) continue;
            decodeMeshoptView(v, it->second);
            m_.bufferViews[v].extensions.erase("EXT_meshopt_compression");
        }
        // tinygltf drops an extension that is not an object, and a view of a fallback buffer
        // would then read its placeholder byte.
        for (size_t v = 0; v < m_.bufferViews.size(); ++v) {
            const int b = m_.bufferViews[v].buffer;
            if (b >= 0 && size_t(b) < m_.buffers.size() && m_.buffers[size_t(b)].uri == kPlaceholderUri)
                error("buffer view " + str(v) + " is in buffer " + str(uint64_t(b)) +
                      ", an EXT_meshopt_compression fallback without data, but has no valid EXT_meshopt_compression itself");
        }
        for (size_t m = 0; m < m_.meshes.size(); ++m)
            for (size_t p = 0; p < m_.meshes[m].primitives.size(); ++p) {
                auto& extensions = m_.meshes[m].primitives[p].extensions;
                const auto it = extensions.find("KHR_draco_mesh_compression");
                if (it == extensions.end()) continue;
                const tinygltf::Value ext = it->second;
                extensions.erase(it);
                decodeDracoPrimitive(m, p, ext);
            }
    }

private:
    [[noreturn]] void error(const std::string& what) const { fail(file_, what); }

    void reserve(uint64_t bytes, const std::string& who) {
        if (bytes > kMaxDecodedBytes - decoded_)
            error(who + " decompresses to " + str(bytes) + " bytes, beyond dao's limit of " + str(kMaxDecodedBytes) +
                  " decoded bytes per model");
        decoded_ += bytes;
    }

    // A new buffer holding `bytes`, and a view of all of it; returns the view.
    int addView(std::vector<unsigned char> bytes) {
        tinygltf::Buffer buffer;
        buffer.data = std::move(bytes);
        tinygltf::BufferView view;
        view.buffer = int(m_.buffers.size());
        view.byteOffset = 0;
        view.byteLength = buffer.data.size();
        m_.buffers.push_back(std::move(buffer));
        m_.bufferViews.push_back(view);
        return int(m_.bufferViews.size() - 1);
    }

    void decodeMeshoptView(size_t index, const tinygltf::Value& ext) {
        const std::string who = "buffer view " + str(index) + " (EXT_meshopt_compression)";
        if (!ext.IsObject()) error(who + " is not an object");
        const ExtensionReader r{ext, who, file_};
        const uint64_t offset = r.integer("byteOffset", 0), length = r.integer("byteLength");
        const uint64_t stride = r.integer("byteStride"), count = r.integer("count");
        const std::string mode = r.string("mode", nullptr), filter = r.string("filter", "NONE");
        const unsigned char* source = sourceBytes(m_, r.integer("buffer"), offset, length, who, file_);
        if (count == 0 || count > (uint64_t(1) << 28)) error(who + " has an invalid count " + str(count));
        if (mode == "ATTRIBUTES") {
            if (stride == 0 || stride > 256 || stride % 4)
                error(who + " has byteStride " + str(stride) + "; ATTRIBUTES needs a multiple of 4 up to 256");
        } else if (mode == "TRIANGLES" || mode == "INDICES") {
            if (stride != 2 && stride != 4) error(who + " has byteStride " + str(stride) + "; " + mode + " needs 2 or 4");
            if (mode == "TRIANGLES" && count % 3) error(who + " has count " + str(count) + ", not a multiple of 3");
            if (filter != "NONE") error(who + " has filter " + filter + "; only ATTRIBUTES may be filtered");
        } else {
            error(who + " has unknown mode '" + printable(mode, 40) + "'");
        }
        const bool filterFits = filter == "NONE" || (filter == "OCTAHEDRAL" && (stride == 4 || stride == 8)) ||
                                (filter == "QUATERNION" && stride == 8) || (filter == "EXPONENTIAL");
        if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" && filter != "EXPONENTIAL")
            error(who + " has unknown filter '" + printable(filter, 40) + "'");
        if (!filterFits) error(who + " has filter " + filter + " with byteStride " + str(stride) + ", which it does not allow");

        const uint64_t viewLength = m_.bufferViews[index].byteLength, viewStride = m_.bufferViews[index].byteStride;
        if (count * stride != viewLength)
            error(who + " decodes " + str(count) + " elements of " + str(stride) + " bytes, but the view has " +
                  str(viewLength) + " bytes");
        if (viewStride != 0 && viewStride != stride)
            error(who + " has byteStride " + str(stride) + ", but the view's is " + str(viewStride));
        reserve(viewLength, who);
        std::vector<unsigned char> out(size_t(viewLength), 0);
        const size_t n = size_t(count), size = size_t(stride);
        const int status = mode == "ATTRIBUTES"  ? meshopt_decodeVertexBuffer(out.data(), n, size, source, length)
                           : mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(out.data(), n, size, source, length)
                                                 : meshopt_decodeIndexSequence(out.data(), n, size, source, length);
        if (status != 0)
            error(who + ": meshoptimizer cannot decode its " + str(length) + " bytes as " + str(count) + " " + mode +
                  " elements of " + str(stride) + " bytes (error " + std::to_string(status) + ")");
        if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), n, size);
        if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), n, size);
        if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), n, size);
        // Readers keep the view's index and stride: only where its bytes live changes.
        m_.buffers.emplace_back();
        m_.buffers.back().data = std::move(out);
        m_.bufferViews[index].buffer = int(m_.buffers.size() - 1);
        m_.bufferViews[index].byteOffset = 0;
    }

    // The accessor a Draco primitive declares for one of its arrays, checked to exist.
    tinygltf::Accessor declared(int accessor, const std::string& who, const std::string& what) const {
        if (accessor < 0 || size_t(accessor) >= m_.accessors.size())
            error(who + ": its " + what + " refers to accessor " + std::to_string(accessor) + ", but there are " +
                  str(m_.accessors.size()));
        return m_.accessors[size_t(accessor)];
    }

    // A copy of `like` that reads `bytes` (its count and types unchanged); returns its index.
    int addAccessor(tinygltf::Accessor like, std::vector<unsigned char> bytes) {
        like.bufferView = addView(std::move(bytes));
        like.byteOffset = 0;
        like.sparse.isSparse = false;
        m_.accessors.push_back(like);
        return int(m_.accessors.size() - 1);
    }

    template <typename T>
    static bool convert(const draco::PointAttribute& att, size_t points, int components,
                        std::vector<unsigned char>& out) {
        std::vector<T> values(points * size_t(components));
        for (size_t i = 0; i < points; ++i)
            if (!att.ConvertValue<T>(att.mapped_index(draco::PointIndex(uint32_t(i))), int8_t(components),
                                     &values[i * size_t(components)]))
                return false;
        out.resize(values.size() * sizeof(T));
        std::memcpy(out.data(), values.data(), out.size());
        return true;
    }

    void decodeDracoPrimitive(size_t m, size_t p, const tinygltf::Value& ext) {
        tinygltf::Primitive& prim = m_.meshes[m].primitives[p];
        const std::string who = "mesh " + str(m) + " primitive " + str(p) + " (KHR_draco_mesh_compression)";
        if (!ext.IsObject()) error(who + " is not an object");
        const ExtensionReader r{ext, who, file_};
        const uint64_t viewIndex = r.integer("bufferView");
        if (viewIndex >= m_.bufferViews.size())
            error(who + " refers to buffer view " + str(viewIndex) + ", but there are " + str(m_.bufferViews.size()));
        const tinygltf::BufferView& view = m_.bufferViews[size_t(viewIndex)];
        if (view.buffer < 0) error(who + ": buffer view " + str(viewIndex) + " has no buffer");
        const unsigned char* source = sourceBytes(m_, uint64_t(view.buffer), view.byteOffset, view.byteLength,
                                                  "buffer view " + str(viewIndex), file_);
        if (prim.mode != TINYGLTF_MODE_TRIANGLES)
            error(who + " has mode " + std::to_string(prim.mode) + "; dao decodes Draco triangle meshes only");
        const tinygltf::Value& attributes = ext.Get("attributes");
        if (!attributes.IsObject()) error(who + " has no attributes object");

        draco::DecoderBuffer input;
        input.Init(reinterpret_cast<const char*>(source), size_t(view.byteLength));
        draco::Decoder decoder;
        auto result = decoder.DecodeMeshFromBuffer(&input);
        if (!result.ok()) error(who + ": Draco cannot decode it (" + printable(result.status().error_msg_string(), 200) + ")");
        const std::unique_ptr<draco::Mesh> mesh = std::move(result).value();
        const size_t points = mesh->num_points(), faces = mesh->num_faces();

        if (prim.indices < 0) error(who + " has no indices accessor");
        const tinygltf::Accessor indices = declared(prim.indices, who, "indices");
        const int indexSize = tinygltf::GetComponentSizeInBytes(uint32_t(indices.componentType));
        if (indices.type != TINYGLTF_TYPE_SCALAR ||
            (indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
             indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
             indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
            error(who + ": its indices accessor " + std::to_string(prim.indices) + " is not unsigned SCALAR");
        if (uint64_t(indices.count) != 3 * uint64_t(faces))
            error(who + ": its indices accessor " + std::to_string(prim.indices) + " has count " + str(indices.count) +
                  ", but the Draco mesh has " + str(faces) + " triangles");
        // (glTF reserves the largest value of 8- and 16-bit indices for primitive restart.)
        if (indexSize < 4 && points > (size_t(1) << (8 * indexSize)) - 1)
            error(who + ": its " + str(points) + " points do not fit " + str(8 * indexSize) + "-bit indices");
        reserve(3 * uint64_t(faces) * uint64_t(indexSize), who);
        std::vector<unsigned char> indexBytes(3 * faces * size_t(indexSize));
        for (size_t f = 0; f < faces; ++f)
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = mesh->face(draco::FaceIndex(uint32_t(f)))[k].value();
                std::memcpy(&indexBytes[(3 * f + size_t(k)) * size_t(indexSize)], &v, size_t(indexSize));
            }

        std::vector<std::pair<int*, std::vector<unsigned char>>> decoded;
        for (const std::string& name : attributes.Keys()) {
            const ExtensionReader ids{attributes, who + " attribute " + printable(name, 40), file_};
            const uint64_t id = ids.integer(name.c_str());
            const auto it = prim.attributes.find(name);
            if (it == prim.attributes.end())
                error(who + " compresses " + printable(name, 40) + ", which the primitive does not have");
            const tinygltf::Accessor like = declared(it->second, who, name);
            const draco::PointAttribute* att = id > 0xFFFFFFFFu ? nullptr : mesh->GetAttributeByUniqueId(uint32_t(id));
            if (!att) error(who + ": the Draco mesh has no attribute " + str(id) + " (" + printable(name, 40) + ")");
            const int components = tinygltf::GetNumComponentsInType(uint32_t(like.type));
            if (components < 1 || components > 4 || att->num_components() != components)
                error(who + ": " + printable(name, 40) + " has " + std::to_string(att->num_components()) +
                      " components in Draco, but its accessor " + std::to_string(it->second) + " has " +
                      std::to_string(components));
            if (uint64_t(like.count) != points)
                error(who + ": " + printable(name, 40) + "'s accessor " + std::to_string(it->second) + " has count " +
                      str(like.count) + ", but the Draco mesh has " + str(points) + " points");
            const int size = tinygltf::GetComponentSizeInBytes(uint32_t(like.componentType));
            if (size < 1) error(who + ": " + printable(name, 40) + "'s accessor has an unknown component type");
            reserve(uint64_t(points) * uint64_t(components) * uint64_t(size), who);
            std::vector<unsigned char> bytes;
            bool ok = false;
            switch (like.componentType) {
                case TINYGLTF_COMPONENT_TYPE_FLOAT: ok = convert<float>(*att, points, components, bytes); break;
                case TINYGLTF_COMPONENT_TYPE_BYTE: ok = convert<int8_t>(*att, points, components, bytes); break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: ok = convert<uint8_t>(*att, points, components, bytes); break;
                case TINYGLTF_COMPONENT_TYPE_SHORT: ok = convert<int16_t>(*att, points, components, bytes); break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: ok = convert<uint16_t>(*att, points, components, bytes); break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: ok = convert<uint32_t>(*att, points, components, bytes); break;
                default: break;
            }
            if (!ok) error(who + ": Draco cannot convert " + printable(name, 40) + " to its accessor's component type");
            decoded.emplace_back(&it->second, std::move(bytes));
        }
        prim.indices = addAccessor(indices, std::move(indexBytes));
        for (auto& [accessor, bytes] : decoded) *accessor = addAccessor(m_.accessors[size_t(*accessor)], std::move(bytes));
    }

    tinygltf::Model& m_;
    const std::string& file_;
    uint64_t decoded_ = 0;
};

}  // namespace

std::vector<unsigned char> acceptCompressed(const unsigned char* data, size_t size, bool binary,
                                            const GlbLayout& glb, const std::string& file) {
    const char* json = reinterpret_cast<const char*>(data) + (binary ? 20 : 0);
    const size_t jsonLength = binary ? glb.jsonLength : size;
    const std::string_view text(json, jsonLength);
    // (A name may be written with JSON escapes: then the document is always parsed.)
    if (text.find("EXT_meshopt_compression") == text.npos && text.find("KHR_draco_mesh_compression") == text.npos &&
        text.find("\\u") == text.npos)
        return {};
    Json doc = Json::parse(text.begin(), text.end(), nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !acceptCompressedJson(doc, binary, file)) return {};
    std::string edited = doc.dump();
    if (edited.size() + size - jsonLength + 32 > 0xFFFFFFFFu) fail(file, "larger than 4 GiB once its fallback buffers are accepted");
    if (!binary) return std::vector<unsigned char>(edited.begin(), edited.end());
    while (edited.size() % 4) edited += ' ';
    const size_t binStart = 20 + glb.jsonLength;  // the BIN chunk's header, if there is one
    const size_t rest = glb.length - binStart;
    std::vector<unsigned char> out;
    out.reserve(28 + edited.size() + rest);
    out.insert(out.end(), data, data + 8);  // magic, version
    appendU32(out, uint32_t(20 + edited.size() + rest));
    appendU32(out, uint32_t(edited.size()));
    appendU32(out, 0x4E4F534Au);  // JSON
    out.insert(out.end(), edited.begin(), edited.end());
    out.insert(out.end(), data + binStart, data + glb.length);
    return out;
}

void decompress(tinygltf::Model& model, const std::string& file) { Decoder(model, file).run(); }

}  // namespace dao::gltf
