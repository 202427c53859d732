// PLY writer (binary little endian) and a small reader for tests.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "dao/error.h"
#include "dao/io.h"
#include "shared.h"

namespace dao {

void writePly(const std::string& path, const PlyMesh& mesh) {
    const bool ao = !mesh.accessibility.empty();
    const bool bent = !mesh.bentNormals.empty();
    writeFileAtomically(path, "PLY file", [&](std::ostream& out) {
        out << "ply\nformat binary_little_endian 1.0\ncomment dao: refined, posed, world-space mesh\n";
        out << "element vertex " << mesh.positions.size() << "\n";
        for (const char* p : {"x", "y", "z", "nx", "ny", "nz"}) out << "property float " << p << "\n";
        if (ao) out << "property float ao\n";
        if (bent)
            for (const char* p : {"bx", "by", "bz"}) out << "property float " << p << "\n";
        out << "element face " << mesh.faces.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
        std::vector<float> row;
        for (size_t i = 0; i < mesh.positions.size(); ++i) {
            row = {mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z,
                   mesh.normals[i].x,   mesh.normals[i].y,   mesh.normals[i].z};
            if (ao) row.push_back(mesh.accessibility[i]);
            if (bent) row.insert(row.end(), {mesh.bentNormals[i].x, mesh.bentNormals[i].y, mesh.bentNormals[i].z});
            out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
        }
        for (const glm::uvec4& f : mesh.faces) {
            const uint8_t n = f.w == DAO_NO_VERTEX ? 3 : 4;
            out.write(reinterpret_cast<const char*>(&n), 1);
            for (uint8_t k = 0; k < n; ++k) {
                const int32_t idx = static_cast<int32_t>(f[k]);
                out.write(reinterpret_cast<const char*>(&idx), 4);
            }
        }
    });
}

PlyData readPly(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open");
    std::string line;
    bool binary = false;
    size_t vertexCount = 0, faceCount = 0;
    PlyData data;
    std::string current;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string word;
        ls >> word;
        if (word == "format") {
            std::string fmt;
            ls >> fmt;
            binary = fmt == "binary_little_endian";
            if (!binary && fmt != "ascii") throw InputError(path + ": unsupported PLY format " + fmt);
        } else if (word == "element") {
            size_t count = 0;
            ls >> current >> count;
            if (current == "vertex") vertexCount = count;
            if (current == "face") faceCount = count;
        } else if (word == "property" && current == "vertex") {
            std::string type, name;
            ls >> type >> name;
            if (type != "float") throw InputError(path + ": vertex property " + name + " is not float");
            data.vertexProperties.push_back(name);
        } else if (word == "end_header") {
            break;
        }
    }
    const size_t columns = data.vertexProperties.size();
    if (vertexCount > (size_t(1) << 28) || faceCount > (size_t(1) << 28)) throw InputError(path + ": absurd counts");
    data.vertices.assign(vertexCount, std::vector<float>(columns));
    data.faces.resize(faceCount);
    for (size_t v = 0; v < vertexCount; ++v) {
        if (binary) in.read(reinterpret_cast<char*>(data.vertices[v].data()), std::streamsize(columns * 4));
        else
            for (float& x : data.vertices[v]) in >> x;
    }
    for (size_t f = 0; f < faceCount; ++f) {
        uint32_t n = 0;
        if (binary) {
            uint8_t c = 0;
            in.read(reinterpret_cast<char*>(&c), 1);
            n = c;
        } else {
            in >> n;
        }
        data.faces[f].resize(n);
        for (uint32_t k = 0; k < n; ++k) {
            int32_t idx = 0;
            if (binary) in.read(reinterpret_cast<char*>(&idx), 4);
            else in >> idx;
            data.faces[f][k] = static_cast<uint32_t>(idx);
        }
    }
    if (!in) throw InputError(path + ": truncated PLY file");
    return data;
}

}  // namespace dao
