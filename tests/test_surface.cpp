// Base colour (issue 11): face-varying texture coordinates and vertex colours through OpenSubdiv,
// glTF materials, textures and samplers on import, and the texture on screen.
#include <map>

#include <gtest/gtest.h>

#include <stb_image_write.h>

#include "dao/error.h"
#include "dao/geometry.h"
#include "dao/renderer.h"
#include "dao/prepared_scene.h"
#include "gltf_builder.h"
#include "test_support.h"

using namespace dao;

namespace {

// The two charts of the seamed grid: affine maps from the plane z = 0 to UV, different on each
// side of the seam at x = 2; and a colour that is affine and continuous across it.
glm::vec2 leftChart(glm::vec3 p) { return {0.1f + 0.2f * p.x, 0.3f + 0.1f * p.y}; }
glm::vec2 rightChart(glm::vec3 p) { return {2.0f - 0.25f * p.x, 0.5f * p.y - 0.2f}; }
glm::vec4 colorAt(glm::vec3 p) { return {p.x / 4.0f, p.y / 2.0f, 0.25f, 1.0f}; }

// A 4 x 2 grid of unit quads (or of triangles, each quad split along the same diagonal) in z = 0,
// facing +z, cut along x = 2 in UV: the vertices on the seam are repeated, once per chart, with the
// same position (the cage welds them back into one vertex). `charts` gives the UVs; with a texture,
// material 0 uses texture 0.
Scene seamedGrid(bool triangles, glm::vec2 (*left)(glm::vec3), glm::vec2 (*right)(glm::vec3), bool withColors) {
    Primitive p;
    std::map<std::pair<int, int>, uint32_t> index[2];  // per chart: (x, y) -> vertex
    const auto vertex = [&](int x, int y, int chart) {
        auto it = index[chart].find({x, y});
        if (it != index[chart].end()) return it->second;
        const glm::vec3 pos(float(x), float(y), 0.0f);
        p.positions.push_back(pos);
        p.normals.push_back({0, 0, 1});
        p.texcoords.push_back(chart == 0 ? left(pos) : right(pos));
        if (withColors) p.colors.push_back(colorAt(pos));
        return index[chart][{x, y}] = uint32_t(p.positions.size() - 1);
    };
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) {
            const int chart = x < 2 ? 0 : 1;
            const uint32_t a = vertex(x, y, chart), b = vertex(x + 1, y, chart), c = vertex(x + 1, y + 1, chart),
                           d = vertex(x, y + 1, chart);
            if (triangles) {
                p.faceVertexCounts.insert(p.faceVertexCounts.end(), {3, 3});
                p.faceVertexIndices.insert(p.faceVertexIndices.end(), {a, b, c, a, c, d});
            } else {
                p.faceVertexCounts.push_back(4);
                p.faceVertexIndices.insert(p.faceVertexIndices.end(), {a, b, c, d});
            }
        }
    p.material = 0;
    Scene s;
    s.materials.push_back({});
    s.meshes.push_back({"grid", {p}});
    Node n;
    n.mesh = 0;
    s.nodes.push_back(n);
    s.roots = {0};
    return s;
}

void addTexture(Scene& s, uint32_t width, uint32_t height, std::vector<uint8_t> rgba, TextureSampler sampler) {
    s.images.push_back({"test", width, height, std::move(rgba)});
    s.textures.push_back({0, sampler});
    s.materials[0].baseColorTexture = 0;
}

std::vector<glm::vec3> cagePositions(const Cage& cage) {
    std::vector<glm::vec3> out;
    for (const shader::CageVertex& v : cage.vertices) out.push_back(glm::vec3(v.restPosition));
    return out;
}

bool near(glm::vec2 a, glm::vec2 b) { return glm::length(a - b) < 1e-5f; }

}  // namespace

// On a uniform planar grid every Catmull-Clark and Loop rule, the smooth interior rules of the
// positions and the boundary rules of a UV chart alike, keeps an affine function affine. So each
// refined UV must be its chart's map of the refined position, a vertex on the seam must carry one
// UV per chart, and every triangle must take all three corners from the chart of its face. One
// exception, by design of FVAR_LINEAR_CORNERS_ONLY: on the Loop grid each end of the seam is in
// two triangles of one chart, a smooth boundary vertex of that chart where the chart turns a
// corner, so its UV follows the boundary rule while its position stays; points within one cage
// edge of the seam's ends are left out of the affine checks there.
TEST(SurfaceValues, UvsFollowEachChartAcrossASeam) {
    for (bool triangles : {false, true})
        for (int level : {0, 1, 2}) {
            SCOPED_TRACE(std::string(triangles ? "Loop" : "Catmull-Clark") + " level " + std::to_string(level));
            Scene scene = seamedGrid(triangles, leftChart, rightChart, true);
            addTexture(scene, 1, 1, {255, 255, 255, 255}, {});
            const Cage cage = buildCage(scene);
            ASSERT_EQ(cage.parts.size(), 1u);
            EXPECT_EQ(cage.vertices.size(), 15u);  // the seam welded
            EXPECT_EQ(cage.parts[0].valueCount, 18u);  // 3 seam vertices carry two values
            const Refinement r = buildRefinement(cage, level);
            const std::vector<glm::vec3> pos = applyStencils(r, cagePositions(cage));
            std::vector<int> pointsOf(r.vertexCount(), 0);
            std::vector<int> chartsOf(r.vertexCount(), 0);  // bit 0: left, bit 1: right
            for (const shader::SurfacePoint& sp : r.surfacePoints) {
                ASSERT_LT(sp.vertex, r.vertexCount());
                const glm::vec3 p = pos[sp.vertex];
                pointsOf[sp.vertex]++;
                if (triangles && (glm::length(p - glm::vec3(2, 0, 0)) < 1.0f || glm::length(p - glm::vec3(2, 2, 0)) < 1.0f)) {
                    chartsOf[sp.vertex] = 3;
                    continue;
                }
                const bool isLeft = near(sp.uv, leftChart(p)), isRight = near(sp.uv, rightChart(p));
                EXPECT_TRUE(isLeft || isRight) << "uv " << sp.uv.x << "," << sp.uv.y << " at x " << p.x << " y " << p.y;
                if (p.x < 2.0f - 1e-4f) {
                    EXPECT_TRUE(isLeft) << p.x;
                } else if (p.x > 2.0f + 1e-4f) {
                    EXPECT_TRUE(isRight) << p.x;
                }
                EXPECT_LT(glm::length(sp.color - colorAt(p)), 1e-5f) << "colour at x " << p.x << " y " << p.y;
                chartsOf[sp.vertex] |= (isLeft ? 1 : 0) | (isRight ? 2 : 0);
            }
            for (uint32_t v = 0; v < r.vertexCount(); ++v) {
                const bool onSeam = std::abs(pos[v].x - 2.0f) < 1e-4f;
                EXPECT_EQ(pointsOf[v], onSeam ? 2 : 1) << "vertex " << v << " at x " << pos[v].x;
                if (onSeam) {
                    EXPECT_EQ(chartsOf[v], 3);
                }
            }
            ASSERT_EQ(r.surfaceTriangles.size(), r.triangles.size());
            for (size_t t = 0; t < r.surfaceTriangles.size(); t += 3) {
                float cx = 0.0f;
                for (size_t k = 0; k < 3; ++k) {
                    EXPECT_EQ(r.surfacePoints[r.surfaceTriangles[t + k]].vertex, r.triangles[t + k]);
                    cx += pos[r.triangles[t + k]].x / 3.0f;
                }
                for (size_t k = 0; k < 3; ++k) {
                    const shader::SurfacePoint& sp = r.surfacePoints[r.surfaceTriangles[t + k]];
                    const glm::vec3 p = pos[sp.vertex];
                    if (triangles && (glm::length(p - glm::vec3(2, 0, 0)) < 1.0f || glm::length(p - glm::vec3(2, 2, 0)) < 1.0f))
                        continue;
                    const glm::vec2 expected = cx < 2.0f ? leftChart(pos[sp.vertex]) : rightChart(pos[sp.vertex]);
                    EXPECT_TRUE(near(sp.uv, expected)) << "triangle " << t / 3 << " corner " << k;
                }
            }
            ASSERT_EQ(r.draws.size(), 1u);
            EXPECT_EQ(r.draws[0].texture, 0);
            EXPECT_EQ(r.draws[0].indexCount, r.surfaceTriangles.size());
        }
}

// Two textures (two samplers) on one image: the cage holds the image once.
TEST(SurfaceValues, TexturesThatShareAnImageShareItsPixels) {
    Scene scene = seamedGrid(false, leftChart, rightChart, false);
    addTexture(scene, 2, 1, {255, 0, 0, 255, 0, 255, 0, 255}, {});
    scene.textures.push_back({0, TextureSampler{TextureFilter::Nearest, TextureFilter::Nearest, false}});
    scene.materials.push_back(scene.materials[0]);
    scene.materials[1].baseColorTexture = 1;
    Primitive second = scene.meshes[0].primitives[0];
    for (glm::vec3& p : second.positions) p.z += 1.0f;
    second.material = 1;
    scene.meshes[0].primitives.push_back(second);
    const Cage cage = buildCage(scene);
    ASSERT_EQ(cage.textures.size(), 2u);
    EXPECT_EQ(cage.images.size(), 1u);
    EXPECT_EQ(cage.textures[0].image, 0u);
    EXPECT_EQ(cage.textures[1].image, 0u);
}

// Without texture coordinates or vertex colours a part has no values: one surface point per
// refined vertex with the material's factor, and no texture.
TEST(SurfaceValues, APartWithoutValuesDrawsItsFactor) {
    Scene scene = seamedGrid(false, leftChart, rightChart, false);
    Primitive& p = scene.meshes[0].primitives[0];
    p.texcoords.clear();
    p.baseColor = {0.2f, 0.4f, 0.6f, 1.0f};
    const Cage cage = buildCage(scene);
    EXPECT_EQ(cage.parts[0].valueCount, 0u);
    EXPECT_EQ(cage.parts[0].texture, -1);
    const Refinement r = buildRefinement(cage, 1);
    ASSERT_EQ(r.surfacePoints.size(), r.vertexCount());
    for (uint32_t v = 0; v < r.vertexCount(); ++v) {
        EXPECT_EQ(r.surfacePoints[v].vertex, v);
        EXPECT_EQ(r.surfacePoints[v].color, p.baseColor);
    }
    EXPECT_EQ(r.surfaceTriangles, r.triangles);
    ASSERT_EQ(r.draws.size(), 1u);
    EXPECT_EQ(r.draws[0].texture, -1);
}

namespace {

// One triangle with TEXCOORD_1 (floats), COLOR_0 (normalized unsigned bytes, RGB) and a material
// whose base colour texture reads set 1 through a nearest, clamped sampler; `images` is the JSON
// of the images array (the PNG bytes are appended to the buffer when `png` is not empty).
std::string texturedTriangle(const std::vector<uint8_t>& png, const std::string& images = "") {
    test::GltfDoc d;
    const size_t pos = d.append<float>({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const size_t uv = d.append<float>({0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f});
    const size_t color = d.append<uint8_t>({255, 0, 0, 0, 255, 0, 0, 0, 255});
    const size_t image = d.bin.size();
    d.bin.insert(d.bin.end(), png.begin(), png.end());
    if (png.empty()) d.bin.push_back(0);  // (a buffer view holds at least one byte)
    d.bufferViews = "[{\"buffer\":0,\"byteOffset\":" + std::to_string(pos) + ",\"byteLength\":36}," +
                    "{\"buffer\":0,\"byteOffset\":" + std::to_string(uv) + ",\"byteLength\":24}," +
                    "{\"buffer\":0,\"byteOffset\":" + std::to_string(color) + ",\"byteLength\":9}," +
                    "{\"buffer\":0,\"byteOffset\":" + std::to_string(image) + ",\"byteLength\":" +
                    std::to_string(std::max<size_t>(png.size(), 1)) + "}]";
    d.accessors = R"([{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                      {"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"},
                      {"bufferView":2,"componentType":5121,"normalized":true,"count":3,"type":"VEC3"}])";
    d.meshes = R"([{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_1":1,"COLOR_0":2},"material":0}]}])";
    d.nodes = R"([{"mesh":0}])";
    d.extra = R"(,"materials":[{"name":"paint","pbrMetallicRoughness":{"baseColorFactor":[0.5,1,1,1],
                  "baseColorTexture":{"index":0,"texCoord":1}}}],
                 "samplers":[{"magFilter":9728,"minFilter":9984,"wrapS":33071,"wrapT":33648}],
                 "textures":[{"sampler":0,"source":0}],)" +
              (images.empty() ? R"("images":[{"bufferView":3,"mimeType":"image/png"}])" : images);
    return d.json();
}

}  // namespace

TEST(GltfMaterials, BaseColorTextureSamplerAndVertexColoursAreImported) {
    const std::vector<uint8_t> texels = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 10, 20, 30, 255};
    const std::string json = texturedTriangle(test::pngBytes(2, 2, texels));
    const Scene s = loadGltfFromMemory(json.data(), json.size(), "textured.gltf");
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].name, "paint");
    EXPECT_EQ(s.materials[0].baseColorFactor, glm::vec4(0.5f, 1, 1, 1));
    EXPECT_EQ(s.materials[0].baseColorTexture, 0);
    EXPECT_EQ(s.materials[0].texCoord, 1);
    ASSERT_EQ(s.textures.size(), 1u);
    const TextureSampler& sampler = s.textures[0].sampler;
    EXPECT_EQ(sampler.magFilter, TextureFilter::Nearest);
    EXPECT_EQ(sampler.minFilter, TextureFilter::Nearest);
    EXPECT_TRUE(sampler.mipmaps);
    EXPECT_EQ(sampler.mipFilter, TextureFilter::Nearest);
    EXPECT_EQ(sampler.wrapS, TextureWrap::ClampToEdge);
    EXPECT_EQ(sampler.wrapT, TextureWrap::MirroredRepeat);
    ASSERT_EQ(s.images.size(), 1u);
    EXPECT_EQ(s.images[0].width, 2u);
    EXPECT_EQ(s.images[0].height, 2u);
    EXPECT_EQ(s.images[0].rgba, texels);
    const Primitive& p = s.meshes[0].primitives[0];
    EXPECT_EQ(p.material, 0);
    EXPECT_EQ(p.baseColor, glm::vec4(0.5f, 1, 1, 1));
    ASSERT_EQ(p.texcoords.size(), 3u);
    EXPECT_EQ(p.texcoords[1], glm::vec2(1, 0));
    ASSERT_EQ(p.colors.size(), 3u);
    EXPECT_EQ(p.colors[0], glm::vec4(1, 0, 0, 1));
    EXPECT_EQ(p.colors[2], glm::vec4(0, 0, 1, 1));
    // The cage carries the texture and the value of each corner (factor times colour).
    const Cage cage = buildCage(s);
    ASSERT_EQ(cage.textures.size(), 1u);
    EXPECT_EQ(cage.parts[0].texture, 0);
    ASSERT_EQ(cage.values.size(), 3u);
    EXPECT_EQ(cage.values[0].color, glm::vec4(0.5f, 0, 0, 1));
}

// KHR_texture_transform, the specification's example: the lower left quadrant of the image,
// turned 90 degrees (offset (0, 1), rotation pi/2, scale 1/2), read through the texCoord the
// extension names (the textureInfo says 0, which the triangle does not have).
TEST(GltfMaterials, TextureTransformIsAppliedToTheUvs) {
    std::string json = texturedTriangle(test::pngBytes(1, 1, {255, 255, 255, 255}));
    const std::string plain = "\"baseColorTexture\":{\"index\":0,\"texCoord\":1}";
    ASSERT_NE(json.find(plain), std::string::npos);
    json.replace(json.find(plain), plain.size(),
                 "\"baseColorTexture\":{\"index\":0,\"texCoord\":0,\"extensions\":{\"KHR_texture_transform\":"
                 "{\"offset\":[0,1],\"rotation\":1.57079632679,\"scale\":[0.5,0.5],\"texCoord\":1}}}");
    const Scene s = loadGltfFromMemory(json.data(), json.size(), "transform.gltf");
    EXPECT_EQ(s.materials[0].texCoord, 1);
    const Primitive& p = s.meshes[0].primitives[0];
    ASSERT_EQ(p.texcoords.size(), 3u);
    const glm::vec2 expected[3] = {{0.0f, 1.0f}, {0.0f, 0.5f}, {0.5f, 1.0f}};  // from (0,0), (1,0), (0,1)
    for (int v = 0; v < 3; ++v)
        EXPECT_LT(glm::length(p.texcoords[size_t(v)] - expected[v]), 1e-6f) << "vertex " << v << ": " << p.texcoords[size_t(v)].x
                                                                            << ", " << p.texcoords[size_t(v)].y;
    json.replace(json.find("\"rotation\":1.57079632679"), 24, "\"rotation\":\"left\"");
    try {
        loadGltfFromMemory(json.data(), json.size(), "transform.gltf");
        ADD_FAILURE() << "a rotation that is not a number loaded";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("KHR_texture_transform holds a value that is not a finite number"),
                  std::string::npos)
            << e.what();
    }
}

TEST(GltfMaterials, BrokenImagesAreRefusedWithTheirIndex) {
    const auto error = [](const std::string& json) {
        try {
            loadGltfFromMemory(json.data(), json.size(), "bad.gltf");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(loaded)");
    };
    std::vector<uint8_t> garbage(64, 0x42);
    EXPECT_NE(error(texturedTriangle(garbage)).find("image 0 cannot be decoded"), std::string::npos)
        << error(texturedTriangle(garbage));
    const std::vector<uint8_t> wide = test::pngBytes(16385, 1, std::vector<uint8_t>(16385 * 4, 7));
    EXPECT_NE(error(texturedTriangle(wide)).find("image 0 is 16385x1 pixels; dao decodes at most 16384"),
              std::string::npos) << error(texturedTriangle(wide));
    const std::string outOfRange = texturedTriangle({}, R"("images":[{"bufferView":9,"mimeType":"image/png"}])");
    EXPECT_NE(error(outOfRange).find("bad.gltf: "), std::string::npos) << error(outOfRange);
    // A valid BMP: stb_image would read it, but glTF images are PNG or JPEG.
    std::vector<uint8_t> bmp;
    const std::vector<uint8_t> pixel(4 * 4 * 4, 90);
    stbi_write_bmp_to_func(
        [](void* context, void* data, int size) {
            auto* bytes = static_cast<std::vector<uint8_t>*>(context);
            bytes->insert(bytes->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
        },
        &bmp, 4, 4, 4, pixel.data());
    EXPECT_NE(error(texturedTriangle(bmp)).find("image 0 cannot be decoded (neither PNG nor JPEG"), std::string::npos)
        << error(texturedTriangle(bmp));
    std::vector<uint8_t> truncated = test::pngBytes(4, 4, std::vector<uint8_t>(64, 200));
    truncated.resize(truncated.size() / 2);
    EXPECT_NE(error(texturedTriangle(truncated)).find("image 0 cannot be decoded"), std::string::npos)
        << error(texturedTriangle(truncated));
}

namespace {

class TexturedSurface : public test::GpuTest {
protected:
    static constexpr uint32_t kWidth = 160, kHeight = 120;

    // Renders `scene` at subdiv 1 in albedo mode and returns the pixel at each world point.
    std::vector<glm::uvec3> albedoAt(const Scene& scene, const std::vector<glm::vec3>& points, bool textures = true) {
        const PreparedScene prepared(scene);
        Renderer renderer(*context, prepared, kWidth, kHeight);
        FrameInputs in = prepared.frameAt(0.0f, float(kWidth) / float(kHeight));
        in.mode = DAO_MODE_ALBEDO;
        in.textures = textures;
        renderer.render(in);
        const std::vector<uint8_t> image = renderer.pixels();
        std::vector<glm::uvec3> out;
        for (const glm::vec3& p : points) {
            const glm::vec4 clip = in.camera.viewProjection() * glm::vec4(p, 1.0f);
            const int x = int((clip.x / clip.w * 0.5f + 0.5f) * float(kWidth));
            const int y = int((clip.y / clip.w * 0.5f + 0.5f) * float(kHeight));
            EXPECT_TRUE(x >= 0 && y >= 0 && x < int(kWidth) && y < int(kHeight));
            const size_t at = (size_t(y) * kWidth + size_t(x)) * 4;
            out.push_back({image[at], image[at + 1], image[at + 2]});
        }
        return out;
    }
};

glm::vec2 leftTexel(glm::vec3 p) { return {0.05f + 0.1f * p.x, 0.5f}; }          // u in [0.05, 0.25]
glm::vec2 rightTexel(glm::vec3 p) { return {0.95f - 0.1f * (p.x - 2.0f), 0.5f}; }  // u in [0.75, 0.95]

void expectNear(glm::uvec3 actual, glm::uvec3 expected, const char* what) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(int(actual[c]), int(expected[c]), 3) << what << " channel " << c;
}

}  // namespace

// A 2 x 1 texture, red | green, nearest: the left chart reads the red texel, the right chart the
// green one. Beside the seam each side must show its own texel: UVs welded across the seam would
// smear the right chart's u into the red texel. The factor (0.5, 1, 1) halves red in linear light.
TEST_F(TexturedSurface, AlbedoIsTheTexelOnEachSideOfAUvSeam) {
    Scene scene = seamedGrid(false, leftTexel, rightTexel, false);
    TextureSampler nearest;
    nearest.magFilter = nearest.minFilter = TextureFilter::Nearest;
    nearest.mipmaps = false;
    nearest.wrapS = nearest.wrapT = TextureWrap::ClampToEdge;
    addTexture(scene, 2, 1, {255, 0, 0, 255, 0, 255, 0, 255}, nearest);
    scene.meshes[0].primitives[0].baseColor = {0.5f, 1.0f, 1.0f, 1.0f};
    const std::vector<glm::vec3> points = {{0.5f, 1.0f, 0}, {1.9f, 1.0f, 0}, {2.1f, 1.0f, 0}, {3.5f, 1.0f, 0}};
    const std::vector<glm::uvec3> px = albedoAt(scene, points);
    expectNear(px[0], {188, 0, 0}, "left");  // linear 0.5 is sRGB 188
    expectNear(px[1], {188, 0, 0}, "left of the seam");
    expectNear(px[2], {0, 255, 0}, "right of the seam");
    expectNear(px[3], {0, 255, 0}, "right");
    // Without textures: the factor alone.
    const std::vector<glm::uvec3> plain = albedoAt(scene, points, false);
    for (const glm::uvec3& p : plain) expectNear(p, {188, 255, 255}, "untextured");
}

// COLOR_0 interpolates in linear light: red at x = 0 to blue at x = 4 (affine, so the refined
// surface keeps it affine) reads (1 - x/4, 0, x/4) sRGB-encoded.
TEST_F(TexturedSurface, VertexColoursInterpolateInLinearLight) {
    Scene scene = seamedGrid(false, leftChart, rightChart, false);
    Primitive& p = scene.meshes[0].primitives[0];
    p.texcoords.clear();
    for (const glm::vec3& q : p.positions) p.colors.push_back({1.0f - q.x / 4.0f, 0.0f, q.x / 4.0f, 1.0f});
    const std::vector<glm::uvec3> px = albedoAt(scene, {{1.0f, 1.0f, 0}, {2.0f, 1.0f, 0}, {3.0f, 0.5f, 0}});
    expectNear(px[0], {225, 0, 137}, "x = 1");  // sRGB of 0.75 and 0.25
    expectNear(px[1], {188, 0, 188}, "x = 2");
    expectNear(px[2], {137, 0, 225}, "x = 3");
}
