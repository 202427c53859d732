// dao: files the tools write: PNG images and PLY meshes. Each write goes to "<path>.partial" first
// and is renamed into place when complete, so a failure never leaves a partial file behind.
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace dao {

/// RGBA8 pixels, rows top to bottom. Throws InputError when the file cannot be written.
void writePng(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba);

/// Box-filters an RGBA8 image down by an integer factor (>= 1); the result is width / factor by
/// height / factor (at least 1x1).
std::vector<uint8_t> downscaleImage(const std::vector<uint8_t>& rgba, uint32_t width, uint32_t height,
                                    uint32_t factor, uint32_t& outWidth, uint32_t& outHeight);

/// Tiles equally sized RGBA8 frames into one image, `columns` per row (a contact sheet).
std::vector<uint8_t> tileImages(const std::vector<std::vector<uint8_t>>& frames, uint32_t width, uint32_t height,
                                uint32_t columns, uint32_t& sheetWidth, uint32_t& sheetHeight);

/// A mesh to export: per-vertex position and normal, optional accessibility and bent normal, and
/// faces (triangles have w = DAO_NO_VERTEX).
struct PlyMesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<float> accessibility;     ///< empty: no ao property
    std::vector<glm::vec3> bentNormals;   ///< empty: no bx by bz properties
    std::vector<glm::uvec4> faces;
};

/// Binary little-endian PLY: vertex x y z nx ny nz [ao bx by bz] (float), face vertex_indices
/// (uchar count, int indices).
void writePly(const std::string& path, const PlyMesh& mesh);

/// Reads back what writePly wrote (binary little endian or ascii, float vertex properties, face
/// lists); properties by name. For tests and tools. Throws InputError on malformed files.
struct PlyData {
    std::vector<std::string> vertexProperties;
    std::vector<std::vector<float>> vertices;  ///< one row per vertex, columns as vertexProperties
    std::vector<std::vector<uint32_t>> faces;
};
PlyData readPly(const std::string& path);

/// Removes a file if it exists (used to clean up after a failed run).
void removeFile(const std::string& path);

/// The one way dao writes an output file (PNG, PLY, JSON, SVG, Markdown): `write` fills a stream
/// for PATH.partial, which replaces PATH only when every byte was written. On any failure the
/// partial file is removed, PATH is left as it was, and InputError("PATH: cannot write the WHAT")
/// is thrown.
void writeFileAtomically(const std::string& path, const std::string& what,
                         const std::function<void(std::ostream&)>& write);
/// writeFileAtomically with a whole text.
void writeTextFile(const std::string& path, const std::string& what, const std::string& text);

}  // namespace dao
