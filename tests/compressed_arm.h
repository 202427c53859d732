// The skinned arm of arm_model.h, compressed as glTF allows: every buffer view through
// EXT_meshopt_compression (encoded with libmeshoptimizer, optionally with its filters), or the
// primitive through KHR_draco_mesh_compression (encoded with libdraco). Used by
// tests/test_compression.cpp (decoded against the plain arm) and the broken variants.
#pragma once

#include <cmath>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <meshoptimizer.h>
#include <stdexcept>

#include "arm_model.h"

namespace dao::test::arm {

// Element size in bytes of an accessor of the document.
inline size_t elementSize(const Json& accessor) {
    const std::string type = accessor["type"];
    const size_t components = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : type == "VEC4" ? 4 : 16;
    const int c = accessor["componentType"];
    return components * (c == 5120 || c == 5121 ? 1 : c == 5122 || c == 5123 ? 2 : 4);
}

// Outward unit normals of the arm's vertices (radial on the rings, axial at the cap centres).
inline std::vector<glm::vec3> armNormals(const Arm& a) {
    std::vector<glm::vec3> n;
    for (size_t v = 0; v < a.positions.size(); ++v) {
        const glm::vec3 p = a.positions[v];
        const bool cap = v + 2 >= a.positions.size();
        n.push_back(cap ? glm::vec3(0, p.y > 0 ? 1 : -1, 0) : glm::normalize(glm::vec3(p.x, 0, p.z)));
    }
    return n;
}

// The arm with float normals in one more buffer view and accessor (the last of each).
inline Gltf armWithNormals() {
    Gltf g = serialise(baseArm());
    std::vector<float> values;
    for (const glm::vec3& n : armNormals(baseArm())) values.insert(values.end(), {n.x, n.y, n.z});
    const size_t offset = dao::test::appendValues<float>(g.bin, values);
    g.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", g.bin.size() - offset}});
    g.doc["accessors"].push_back({{"bufferView", g.doc["bufferViews"].size() - 1},
                                  {"componentType", 5126},
                                  {"count", values.size() / 3},
                                  {"type", "VEC3"}});
    g.primitive()["attributes"]["NORMAL"] = g.doc["accessors"].size() - 1;
    g.doc["buffers"][0]["byteLength"] = g.bin.size();
    return g;
}

inline void require(Gltf& g, const char* extension) {
    g.doc["extensionsUsed"].push_back(extension);
    g.doc["extensionsRequired"].push_back(extension);
}

// `plain` with each buffer view's bytes meshopt-encoded into a new buffer 0 (the BIN chunk); the
// views keep their place in buffer 1, the uncompressed fallback that has no data. The view of the
// indices is a TRIANGLES stream, the others ATTRIBUTES. With `filters`: (needs armWithNormals)
// positions EXPONENTIAL, normals OCTAHEDRAL as 8-bit VEC3 in 4-byte elements (KHR_mesh_quantization),
// key rotations QUATERNION as normalized 16-bit integers.
inline Gltf meshoptCompress(const Gltf& plain, bool filters) {
    Gltf g = plain;
    std::vector<uint8_t> packed;
    const int indexView = g.accessor(g.primitive()["indices"].get<int>())["bufferView"];
    const int normalAccessor = g.primitive()["attributes"].value("NORMAL", -1);
    for (size_t v = 0; v < g.doc["bufferViews"].size(); ++v) {
        Json& view = g.doc["bufferViews"][v];
        Json* accessor = nullptr;
        for (Json& a : g.doc["accessors"])
            if (a["bufferView"] == v) accessor = &a;
        const size_t count = (*accessor)["count"], offset = view["byteOffset"];
        size_t stride = elementSize(*accessor);
        std::vector<uint8_t> raw(g.bin.begin() + long(offset), g.bin.begin() + long(offset + count * stride));
        std::string filter = "NONE";
        const int index = int(accessor - &g.doc["accessors"][0]);
        const float* floats = reinterpret_cast<const float*>(raw.data());
        std::vector<float> four;  // the four floats per element the oct and quat encoders read
        if (filters && index == kPosition) {
            filter = "EXPONENTIAL";
            std::vector<uint8_t> out(raw.size());
            meshopt_encodeFilterExp(out.data(), count, stride, 24, floats);
            raw = out;
        } else if (filters && (index == normalAccessor || index == kKeyRotations)) {
            const bool normals = index == normalAccessor;
            for (size_t e = 0; e < count; ++e)
                for (int c = 0; c < 4; ++c) four.push_back(normals && c == 3 ? 0.0f : floats[e * (normals ? 3 : 4) + size_t(c)]);
            filter = normals ? "OCTAHEDRAL" : "QUATERNION";
            stride = normals ? 4 : 8;
            raw.assign(count * stride, 0);
            if (normals)
                meshopt_encodeFilterOct(raw.data(), count, stride, 8, four.data());
            else
                meshopt_encodeFilterQuat(raw.data(), count, stride, 16, four.data());
            (*accessor)["componentType"] = normals ? 5120 : 5122;
            (*accessor)["normalized"] = true;
            if (normals) view["byteStride"] = 4;
        }
        std::vector<uint8_t> encoded;
        std::string mode = "ATTRIBUTES";
        if (int(v) == indexView) {
            mode = "TRIANGLES";
            std::vector<unsigned> indices(count);
            for (size_t i = 0; i < count; ++i) {
                uint16_t x;
                std::memcpy(&x, raw.data() + 2 * i, 2);
                indices[i] = x;
            }
            encoded.resize(meshopt_encodeIndexBufferBound(count, 65536));
            encoded.resize(meshopt_encodeIndexBuffer(encoded.data(), encoded.size(), indices.data(), count));
        } else {
            encoded.resize(meshopt_encodeVertexBufferBound(count, stride));
            encoded.resize(meshopt_encodeVertexBuffer(encoded.data(), encoded.size(), raw.data(), count, stride));
        }
        if (encoded.empty()) throw std::runtime_error("meshopt encoding failed");
        const size_t at = dao::test::appendValues<uint8_t>(packed, encoded);
        view["buffer"] = 1;
        view["byteLength"] = count * stride;
        view["extensions"]["EXT_meshopt_compression"] = {{"buffer", 0},        {"byteOffset", at},
                                                         {"byteLength", encoded.size()}, {"byteStride", stride},
                                                         {"count", count},     {"mode", mode}};
        if (filter != "NONE") view["extensions"]["EXT_meshopt_compression"]["filter"] = filter;
    }
    g.doc["buffers"] = Json::array({{{"byteLength", packed.size()}},
                                    {{"byteLength", g.bin.size() + 64},
                                     {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}});
    g.bin = packed;
    require(g, "EXT_meshopt_compression");
    if (filters) require(g, "KHR_mesh_quantization");
    return g;
}

// The arm whose POSITION, JOINTS_0, WEIGHTS_0 and indices are one Draco mesh (edgebreaker,
// without quantization: lossless) in a new buffer view; their accessors lose their views.
inline Gltf dracoArm() {
    const Arm a = baseArm();
    draco::TriangleSoupMeshBuilder builder;
    const int faces = int(a.indices.size() / 3);
    builder.Start(faces);
    const int position = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int joints = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_UINT8);
    const int weights = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_FLOAT32);
    for (int f = 0; f < faces; ++f) {
        const uint32_t* i = &a.indices[size_t(3 * f)];
        glm::u8vec4 j[3];
        for (int k = 0; k < 3; ++k) j[k] = glm::u8vec4(a.joints[i[k]]);
        builder.SetAttributeValuesForFace(position, draco::FaceIndex(uint32_t(f)), &a.positions[i[0]], &a.positions[i[1]],
                                          &a.positions[i[2]]);
        builder.SetAttributeValuesForFace(joints, draco::FaceIndex(uint32_t(f)), &j[0], &j[1], &j[2]);
        builder.SetAttributeValuesForFace(weights, draco::FaceIndex(uint32_t(f)), &a.weights[i[0]], &a.weights[i[1]],
                                          &a.weights[i[2]]);
    }
    const std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
    draco::Encoder encoder;
    encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
    draco::EncoderBuffer buffer;
    if (!mesh || !encoder.EncodeMeshToBuffer(*mesh, &buffer).ok()) throw std::runtime_error("Draco encoding failed");
    // The decoder's point count is what the accessors must declare.
    draco::DecoderBuffer in;
    in.Init(buffer.data(), buffer.size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&in);
    if (!decoded.ok()) throw std::runtime_error("Draco decoding of the test arm failed");
    const size_t points = decoded.value()->num_points();

    Gltf g = serialise(a);
    const size_t offset = dao::test::appendValues<uint8_t>(
        g.bin, std::vector<uint8_t>(buffer.data(), buffer.data() + buffer.size()));
    g.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", buffer.size()}});
    g.doc["buffers"][0]["byteLength"] = g.bin.size();
    for (int accessor : {kPosition, kJoints, kWeights, kIndices}) {
        g.accessor(accessor).erase("bufferView");
        g.accessor(accessor)["count"] = accessor == kIndices ? a.indices.size() : points;
    }
    g.primitive()["extensions"]["KHR_draco_mesh_compression"] = {
        {"bufferView", g.doc["bufferViews"].size() - 1},
        {"attributes",
         {{"POSITION", mesh->attribute(position)->unique_id()},
          {"JOINTS_0", mesh->attribute(joints)->unique_id()},
          {"WEIGHTS_0", mesh->attribute(weights)->unique_id()}}}};
    require(g, "KHR_draco_mesh_compression");
    return g;
}

}  // namespace dao::test::arm
