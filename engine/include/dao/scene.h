// dao: the scene as the engine sees it: glTF 2.0 nodes, meshes, skins and animations.
//
// A Scene is plain data, the same whether it came from a .gltf/.glb file (loadGltf) or from the
// built-in procedural sample (builtinScene). Everything here runs on the CPU; the GPU passes take
// cages and joint palettes derived from it (see geometry.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace dao {

/// One surface of a mesh, in the mesh's local space (the bind space when skinned).
/// Faces are polygons given as counts + flat indices: glTF triangles give counts of 3; the built-in
/// scene uses quads (4) and triangles. Every index is < positions.size() (checked at load).
struct Primitive {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;   ///< same size as positions; computed when the file has none
    std::vector<glm::uvec4> joints;   ///< JOINTS_0, indices into the skin's joint list; empty if none
    std::vector<glm::vec4> weights;   ///< WEIGHTS_0, same size as joints
    /// JOINTS_1, JOINTS_2, ... and WEIGHTS_1, ...: per further set, one per vertex. A vertex's
    /// weights over all sets sum to 1.
    std::vector<std::vector<glm::uvec4>> moreJoints;
    std::vector<std::vector<glm::vec4>> moreWeights;
    std::vector<uint32_t> faceVertexCounts;
    std::vector<uint32_t> faceVertexIndices;
    glm::vec4 baseColor{1.0f};        ///< material's baseColorFactor (linear), white when none
    int material = -1;                ///< index into Scene::materials; -1 for the default material
    /// The texture coordinates the material's base colour texture reads (TEXCOORD_n, n its texCoord);
    /// empty when the material has no base colour texture.
    std::vector<glm::vec2> texcoords;
    std::vector<glm::vec4> colors;    ///< COLOR_0 as linear RGBA (alpha 1 for RGB); empty when none
    /// Morph targets: per target, the POSITION displacement of every vertex (each positions.size()).
    /// The posed rest position is positions + sum over targets of weight * displacement, before
    /// skinning (glTF order: morph, skin, then dao refines). NORMAL targets are not read: dao
    /// computes its disk normals from the posed surface.
    std::vector<std::vector<glm::vec3>> morphTargets;
};

/// How a texture is filtered and wrapped (glTF sampler; the defaults are glTF's when none is given).
enum class TextureFilter { Nearest, Linear };
enum class TextureWrap { Repeat, ClampToEdge, MirroredRepeat };
struct TextureSampler {
    TextureFilter magFilter = TextureFilter::Linear;
    TextureFilter minFilter = TextureFilter::Linear;
    bool mipmaps = true;                                ///< minFilter samples a mip chain
    TextureFilter mipFilter = TextureFilter::Linear;    ///< between mip levels
    TextureWrap wrapS = TextureWrap::Repeat, wrapT = TextureWrap::Repeat;
};

/// A decoded image: RGBA8, rows top to bottom, sRGB-encoded colour (base colour textures are sRGB).
struct Image {
    std::string name;
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;
};

struct Texture {
    int image = -1;  ///< index into Scene::images
    TextureSampler sampler;
};

/// The part of a glTF material dao draws: the base colour (metallic-roughness model), i.e. the
/// factor times the texture (sampled with the primitive's TEXCOORD_<texCoord>) times COLOR_0.
struct Material {
    std::string name;
    glm::vec4 baseColorFactor{1.0f};
    int baseColorTexture = -1;  ///< index into Scene::textures; -1 for none
    int texCoord = 0;           ///< the TEXCOORD set (KHR_texture_transform's texCoord when it gives one)
    /// KHR_texture_transform of the base colour texture: uv' = offset + rotation(scale * uv), the
    /// rotation turning UVs counter-clockwise (u' = c u + s v, v' = -s u + c v). The importer
    /// applies it to Primitive::texcoords.
    glm::vec2 uvOffset{0.0f}, uvScale{1.0f};
    float uvRotation = 0.0f;
};

struct Mesh {
    std::string name;
    std::vector<Primitive> primitives;
    std::vector<float> weights;  ///< default morph weights, one per target of its primitives (0 when the file gives none)
};

struct Node {
    std::string name;
    int parent = -1;
    std::vector<int> children;
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  ///< glm order: w, x, y, z
    glm::vec3 scale{1.0f};
    bool hasMatrix = false;   ///< node gave "matrix" instead of TRS (such nodes are not animated)
    glm::mat4 matrix{1.0f};
    int mesh = -1;
    int skin = -1;
    std::vector<float> weights;  ///< morph weights that replace the mesh's defaults; empty: the mesh's

    /// T * R * S, or the matrix when hasMatrix.
    glm::mat4 localMatrix() const;
};

struct Skin {
    std::string name;
    std::vector<int> joints;                    ///< node indices
    std::vector<glm::mat4> inverseBindMatrices; ///< one per joint; identity when the file has none
};

enum class Interpolation { Step, Linear, CubicSpline };
enum class AnimationPath { Translation, Rotation, Scale, Weights };

/// Keyframes of one channel. values hold vec3 (xyz, w = 0) for translation/scale and quaternions as
/// (x, y, z, w) for rotation. For CubicSpline there are three values per key: in-tangent, value,
/// out-tangent, as in the glTF specification.
struct AnimationSampler {
    Interpolation interpolation = Interpolation::Linear;
    std::vector<float> times;
    std::vector<glm::vec4> values;
    /// Morph weights (path Weights): weightCount floats per value, the values laid out as above.
    std::vector<float> weights;
    size_t weightCount = 0;
};

struct AnimationChannel {
    int node = -1;
    AnimationPath path = AnimationPath::Translation;
    int sampler = -1;
};

struct Animation {
    std::string name;
    std::vector<AnimationSampler> samplers;
    std::vector<AnimationChannel> channels;
    float start = 0.0f;  ///< smallest key time over all samplers
    float end = 0.0f;    ///< largest key time over all samplers
};

struct Scene {
    std::string name;
    std::vector<Node> nodes;
    std::vector<Mesh> meshes;
    std::vector<Skin> skins;
    std::vector<Animation> animations;
    std::vector<int> roots;  ///< root nodes of the displayed glTF scene
    std::vector<Material> materials;
    std::vector<Texture> textures;  ///< only those a material's base colour uses are decoded
    std::vector<Image> images;
};

/// Loads a .gltf or .glb file. Throws InputError with a one-line message saying what is wrong and
/// where (e.g. "Fox.glb: accessor 3 reads past the end of buffer view 1") on any invalid input.
/// Repairs (documented): weights are renormalised to sum 1; a vertex with all-zero weights is bound
/// rigidly to the skin's first joint; missing normals are computed (area-weighted face normals);
/// non-indexed primitives get 0..n-1; triangle strips and fans become triangles; point and line
/// primitives are skipped. A scene without a single triangle is an error. Materials: the base
/// colour (factor, texture with its sampler and TEXCOORD set, COLOR_0); images are decoded only
/// when a base colour texture uses them, at most 16384 pixels a side and 2^28 in all.
///
/// A model reads no file outside its own folder: every external buffer or image URI must, after
/// percent-decoding and following symbolic links, name a regular file in the folder of `path`.
/// Other schemes than data:, absolute paths, paths or links that lead out, devices, FIFOs and
/// folders are refused with an InputError naming the object and the URI (docs/RELIABILITY.md,
/// "Threat model"). allowExternalFiles lifts the folder rule for trusted local files.
struct LoadOptions {
    bool allowExternalFiles = false;
};
Scene loadGltf(const std::string& path, const LoadOptions& options = {});

/// The same from bytes in memory (a .glb when they start with "glTF", else .gltf JSON); `name`
/// prefixes the error messages. Buffers must be embedded (GLB chunk or data: URIs): any external
/// URI is refused.
Scene loadGltfFromMemory(const void* data, size_t size, const std::string& name);

/// The built-in animated sample: a skinned capsule-shaped tube of quads, bending over joints in a
/// chain so that it folds over itself, above a static ground plane of quads. Needs no file.
Scene builtinScene();

/// Names of the built-in scenes, the default ("tube", the existing builtinScene()) first.
std::vector<std::string> builtinSceneNames();
/// A built-in scene by name; throws InputError listing the valid names when unknown.
///   "tube"         the existing animated skinned tube over a ground plane (= builtinScene())
///   "sphere-plane" a static sphere of radius R = 0.5 centred at height h = 2R = 1.0 above a large plane at y = 0
///                  (plane half-size >= 20 R so its edges do not matter; accessibility at the plane point straight
///                  under the sphere is exactly 1 - R^2/h^2 = 0.75). A vertex of the plane lies exactly at (0,0,0)
///                  and the plane's grid is finer near the centre (spacing grows with distance).
///   "merged-sphere-plane" the same sphere and plane as "sphere-plane" in one primitive of one mesh (exporters
///                  merge meshes like this): 0.75 under the sphere as well.
///   "open-tube"    a static pipe without caps (radius 0.5, length 4, axis along x at height 1.0) over the same
///                  plane: an open surface that still has a far side.
///   "ball-bowl"    a static hemispherical bowl (with wall thickness: inner and outer surface joined by a rounded
///                  rim, a closed manifold) resting on a ground plane, with a ball resting inside it touching the
///                  bowl's inner bottom (tight contact): accessibility varies strongly near the contact.
///   "hand"         an animated skinned hand: a palm (a rounded slab) with four fingers, each finger a capsule tube
///                  with 3 joints, animation "curl" (3 s, LINEAR rotation keys) in which the fingers curl from
///                  straight to resting on the palm (tight contact but not deep interpenetration), and back.
///                  One mesh (palm + one closed primitive per finger) skinned to one skin (joints: wrist root,
///                  then 3 per finger); no ground.
/// Closed surfaces have no repeated positions, wind counter-clockwise seen from outside and are manifold; the
/// ground planes (meshes named "ground") are open grids facing +y.
Scene builtinScene(const std::string& name);
/// Adds a static ground plane under the scene: a quad grid (about 48 x 48 quads) in y = lo.y - 0.001*size,
/// covering the x/z extent of [lo, hi] enlarged 1.5x around its centre, normal +y, light grey, as a new mesh
/// under a new root node. Used by dao-render --ground. size is the largest side of [lo, hi]; an x or z side
/// shorter than size / 4 is widened to it. Throws InputError when the bounds are empty or not finite (or too
/// small, for their distance from the origin, to space 49 grid lines apart in float).
void addGroundPlane(Scene& scene, glm::vec3 lo, glm::vec3 hi);

/// Resolves --anim: a name or a decimal index. Returns -1 when the scene has no animations and
/// spec is empty; 0 when spec is empty and there are animations. Throws InputError when not found.
int findAnimation(const Scene& scene, const std::string& spec);

/// Samples one channel's sampler at time t (clamped to the sampler's key range). Rotations are
/// slerped (Linear), cubic-spline rotations are normalised, as the glTF specification says.
glm::vec4 sampleAnimation(const AnimationSampler& sampler, AnimationPath path, float t);

/// World matrix of every node at time t of the animation (-1 = rest pose). t is clamped to
/// [start, end] of the animation.
std::vector<glm::mat4> poseNodes(const Scene& scene, int animation, float t);

/// Samples a Weights sampler at time t: weightCount weights (clamped to the key range; Step,
/// Linear, or the cubic Hermite spline of glTF's Appendix C per weight).
std::vector<float> sampleWeights(const AnimationSampler& sampler, float t);

/// The morph weights of every node at time t of the animation (-1 = rest pose): the animated
/// weights where a channel drives them, else the node's, else its mesh's defaults; empty for a
/// node whose mesh has no morph targets (or no mesh).
std::vector<std::vector<float>> poseMorphWeights(const Scene& scene, int animation, float t);

/// A node with a mesh, reachable from the scene roots: one drawn copy of the mesh.
struct Instance {
    int node = -1;
    int mesh = -1;
    int skin = -1;  ///< -1 for a static mesh
};

/// Every instance in depth-first order from the roots.
std::vector<Instance> sceneInstances(const Scene& scene);

/// The matrices a vertex of this instance blends. Skinned: world(joint_j) * inverseBind_j for each
/// joint of the skin (the instance node's own transform is ignored, as glTF specifies). Static: one
/// matrix, the node's world matrix (vertices then use joint 0 with weight 1).
std::vector<glm::mat4> instancePalette(const Scene& scene, const Instance& instance,
                                       const std::vector<glm::mat4>& world);

/// Linear blend skinning of one point: sum_i weights[i] * palette[joints[i]] * (p, 1).
glm::vec3 skinPoint(const std::vector<glm::mat4>& palette, glm::uvec4 joints, glm::vec4 weights,
                    glm::vec3 p);

}  // namespace dao
