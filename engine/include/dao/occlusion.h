// dao: Bunnell's disk-based ambient occlusion: the disk hierarchy (built once on the CPU), its
// per-frame refit, the two occlusion passes, and a CPU reference of exactly the same math.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "dao/geometry.h"
#include "shared.h"

namespace dao {

struct HierarchySettings {
    uint32_t childrenPerCluster = 5;  ///< k of the thesis's Algorithm 1: a cluster groups the k nearest similar nodes
    float normalThreshold = 0.3f;     ///< delta: nodes join a reference node's cluster when n . n_ref > delta
    uint32_t topLevelSize = 8;        ///< stop building when a level has at most this many nodes
    /// Disks inside another closed body (buriedVertices) cast nothing: their leaves carry
    /// DAO_BURIED_BIT and the refit gives them no area.
    bool dropBuriedEmitters = true;
};

/// The disk hierarchy: nodes (leaves first, then each level of clusters, children contiguous),
/// with first-child and next (skip) links for a stackless walk. Geometry fields hold the build
/// pose until refit.
struct Hierarchy {
    struct Level {
        uint32_t first = 0, count = 0;
    };
    std::vector<shader::DiskNode> nodes;
    std::vector<Level> levels;           ///< levels[0] = the leaves, one per disk
    std::vector<uint32_t> leafOfVertex;  ///< refined vertex -> leaf node
    uint32_t root = DAO_NO_NODE;         ///< first node of the walk (the top level's first node)
    uint32_t buriedLeaves = 0;           ///< leaves that carry DAO_BURIED_BIT

    uint32_t leafCount() const { return levels.empty() ? 0 : levels[0].count; }
    /// A layered scene: parts pushed into other parts, at least 1 % of the disks buried (the hand's
    /// finger bases: 9 %, BrainStem's plates: 15 %; a stray buried disk does not make a scene
    /// layered). Coverage::Auto takes the coverage cells there.
    bool layered() const { return buriedLeaves > 0 && uint64_t(buriedLeaves) * 100 >= leafCount(); }
    /// Ancestor of each refined vertex's leaf at `level` (clamped to the top), for cluster views.
    std::vector<uint32_t> clusterOfVertex(uint32_t level) const;
};

/// Bottom-up clustering (seed thesis Algorithm 1) of the disks, level by level: take the next
/// unclustered node in Morton order as reference, keep the unclustered nodes whose normals are
/// within delta of it, and group the k nearest of them (searched in a uniform grid, so a level
/// costs O(n)). Nodes with no similar neighbour are promoted alone. O(n log n) overall.
/// openSheet (optional, one per disk): disks of open sheets; such disks never share a cluster with
/// closed-surface disks, and their nodes carry DAO_OPEN_SHEET_BIT. buried (optional, one per disk,
/// used when settings.dropBuriedEmitters): leaves that carry DAO_BURIED_BIT.
Hierarchy buildHierarchy(const std::vector<shader::Disk>& disks, const HierarchySettings& settings = {},
                         const std::vector<uint8_t>& openSheet = {}, const std::vector<uint8_t>& buried = {});

enum class Kernel : uint32_t { FormFactor = DAO_KERNEL_FORMFACTOR, Bunnell = DAO_KERNEL_BUNNELL };
/// Which face of an emitter casts shadow. Auto: the back face on closed surfaces (so a receiver
/// buried inside another closed part is dark, and each closed occluder counts once) and both faces
/// on open sheets (a ground plane or a cape is a single layer that occludes from either side).
enum class Facing : uint32_t { Front = DAO_FACING_FRONT, Back = DAO_FACING_BACK, Both = DAO_FACING_BOTH, Auto = DAO_FACING_AUTO };
/// The form of the GPU walk (shaders/occlusion.comp). Both evaluate exactly each receiver's own
/// stackless walk, so the results are the same; only the speed differs. Receiver: every invocation
/// walks on its own, loading nodes through texel views. Subgroup: the subgroup walks the union of
/// its receivers' walks in lockstep, sharing each node load between the lanes. Auto: Receiver on
/// CPU devices (lavapipe, where it takes a third less time: docs/PERFORMANCE.md, session 14),
/// Subgroup on GPUs (not yet measured there). The CPU reference has one walk.
enum class Walk : uint32_t { Auto, Receiver, Subgroup };
/// How the shadow is clamped over the receiver's hemisphere when OcclusionSettings::directional:
/// Bins: 16 direction bins (DAO_BINS in shared.h). Cells (the default since session 28): 60
/// coverage cells of the projected hemisphere (DAO_CELL_ROWS): layers behind one another fall in
/// the same cells, so parts pushed into other parts stop counting twice, and with a least footprint
/// (OcclusionSettings::cellFootprint) a small shadow moves from cell to cell smoothly. They cost
/// more (two arrays of 64 per receiver) and read single layers a little lighter. Auto: Cells on
/// layered scenes (Hierarchy::layered: at least 1 % of the disks buried, as in BrainStem and the
/// built-in hand), Bins elsewhere (the default before session 28; docs/ACCURACY.md, "Coverage
/// cells for layered models", and docs/PERFORMANCE.md, "Session 28").
enum class Coverage : uint32_t { Auto, Bins, Cells };

/// What a cluster's leaf normals say in the walk (DAO_CLUSTER_NORMALS_* in shared.h; the refit
/// keeps their mean at its length and their covariance, NormalMoments). Mean: a cluster is its
/// disk, with the mean normal. Limit: the moments say how edge-on it is, in clusterLimit's edge
/// factor. Shadow (the default since session 22): also how much of it faces the receiver, in the
/// cluster's shadow (nodeShadow). On CesiumMan at subdiv 1 it pops a quarter less than Mean and is
/// a little more accurate, for about 11 % more instructions (docs/PERFORMANCE.md, session 22).
enum class ClusterNormals : uint32_t { Mean = DAO_CLUSTER_NORMALS_MEAN, Limit = DAO_CLUSTER_NORMALS_LIMIT, Shadow = DAO_CLUSTER_NORMALS_SHADOW };

/// How accessibility is computed: dao's disks, or the outside-in depth-map baseline that the seed
/// thesis compares with (depth maps of the scene from many directions, and per vertex whether it
/// is visible in each; DepthMapPass in passes.h).
enum class Method { Disks, DepthMaps };

/// OcclusionSettings::coarseTolerance: chosen by the number of receivers (carryTolerance).
constexpr float kCoarseToleranceAuto = -1.0f;
/// OcclusionSettings::cellFootprint: chosen by the scene (cellFootprintFor).
constexpr float kCellFootprintAuto = -1.0f;

struct OcclusionSettings {
    Method method = Method::Disks;
    /// Method::DepthMaps: maps per frame, along depthMapDirections(directions), each
    /// depthMapResolution texels square. Every setting below is for the disks only.
    uint32_t directions = 128;
    uint32_t depthMapResolution = 512;
    Kernel kernel = Kernel::FormFactor;
    Facing facing = Facing::Auto;
    float threshold = 16.0f;  ///< tau: a cluster with d^2 > tau * A stands in for its subtree
    /// Clusters that cast little stand in from closer (clusterLimit in shared.h; docs/ACCURACY.md,
    /// "The cluster limit"). Low over the receiver's horizon: tau * A is scaled by the elevation of
    /// the cluster's bounding sphere top over the tangent plane, (n . d + r) / |d|, clamped to
    /// [horizonScale, 1]. Seen edge-on: also by |m . d| / |d| + edgeScale, at most 1 (m: its mean
    /// normal). 1 turns either off. With tau = 16 the defaults (session 16) keep the clusters that
    /// cast little about where tau = 8 with scales 0.25 / 0.6 kept them (16 * 0.125 = 8 * 0.25) and
    /// open those that cast much from sqrt(2) times as far, where the hierarchy's error is.
    float horizonScale = 0.125f;
    float edgeScale = 0.3f;
    /// tau for the receivers that are dark somewhere in the clip (receiverThreshold in shared.h):
    /// a receiver whose largest darkness over the clip (Renderer::calibrateDarkness: 1 - its pass-1
    /// accessibility at kDarknessPoses poses) is at most darkFrom walks with `threshold`, one at
    /// darkTo or above with darkThreshold, and one between with a straight mix. The popping is
    /// where receivers are dark (contacts, folds), so a higher tau there buys most of a higher tau
    /// everywhere for a part of its cost; each receiver keeps its tau for the whole clip, so the
    /// tau itself never changes from frame to frame (docs/PERFORMANCE.md, session 25). 0 = off,
    /// tau everywhere. With darkTo == darkFrom a step: darkThreshold above darkFrom. Renderer::render
    /// refuses a threshold below 0 and a ramp outside [0, 1] or with darkFrom > darkTo (InputError).
    /// Not for the indirect light's gather, which walks with tau everywhere, nor for brute force
    /// or the depth maps, which ignore it (and take no darkness). A Renderer made from parts needs
    /// calibrateDarkness before its first frame with a dark threshold. The default since session 28
    /// (32, with the cells): the popping of CesiumMan at subdiv 1 within 0.003, where tau 16
    /// everywhere pops twice that.
    float darkThreshold = 32.0f;
    float darkFrom = 0.1f;
    float darkTo = 0.3f;
    ClusterNormals clusterNormals = ClusterNormals::Shadow;
    int passes = 1;          ///< 1 or 2 (with directional bins, pass 1 alone measures best: docs/ACCURACY.md)
    float blend = 0.25f;     ///< final = blend * pass2 + (1 - blend) * pass1 (passes == 2)
    bool brute = false;      ///< every disk against every disk, no hierarchy
    /// A leaf closer than d^2 < nearField * area casts through the exact faces around its vertex
    /// (form factor of each polygon, clipped to the receiver's hemisphere) instead of its disk.
    /// 0 = disks everywhere (Bunnell's original).
    float nearField = 16.0f;
    /// Smooth level of detail: both switches (a cluster against its children at d^2 = tau * A, a
    /// leaf's disk against its faces at d^2 = nearField * A) blend across d^2 within +-lodBand of
    /// the limit (lodWeight in shared.h), so accessibility is continuous in the pose. 0 = hard.
    float lodBand = 0.1f;
    /// Clamp the shadow per region of the receiver's hemisphere: direction bins or coverage
    /// cells, as `coverage` says. false: the plain sum, clamped to 1.
    bool directional = true;
    Coverage coverage = Coverage::Cells;
    /// With the coverage cells: the least side of a shadow's square footprint, in the units of the
    /// unit disk the cells tile (a cell is 0.25 across; cellFootprint in shared.h). 0: sqrt(pi S)
    /// alone, so a small shadow falls in one cell and jumps to the next as it moves.
    /// kCellFootprintAuto (the default): by the scene, cellFootprintFor.
    float cellFootprint = kCellFootprintAuto;
    /// Horizon culling: the walk skips a node whose bounding sphere (DiskNode::bounds, refitted)
    /// lies wholly below the receiver's tangent plane, where everything it holds casts exactly
    /// nothing (nodeBelowHorizon in shared.h). The same result with about half the evaluations
    /// (unless the near-field list or the iteration limit was full without it); false walks such
    /// subtrees like any other (the brute force never culls).
    bool horizonCull = true;
    Walk walk = Walk::Auto;  ///< the GPU walk's form (the same results either way)
    /// Receivers one subdivision level coarser (Refinement::carry): only the vertex children of
    /// level L - 1 receive; the other vertices take the mean of the results of the parents they
    /// lie between (ReceiverCarry in geometry.h). Emitters stay the fine disks and faces. No
    /// effect at subdiv 0.
    bool coarseReceivers = false;
    /// With coarseReceivers: a carried vertex whose parents' pass-1 accessibility changes or bends
    /// by more than this (a contact, a crease) is computed directly instead (refineByTolerance in
    /// geometry.h).
    /// 10 = carry everything. kCoarseToleranceAuto (the default) picks it by the number of
    /// receivers: carryTolerance() below.
    float coarseTolerance = kCoarseToleranceAuto;
    /// Loop iterations one receiver's walk may run (the walk's steps and its near faces, or brute
    /// force's emitters; in Walk::Subgroup every step of the subgroup's lockstep walk counts, so
    /// a low limit cuts the two forms short at different points) before it stops and flags itself
    /// cut short (DAO_WALK_CUT_SHORT), which
    /// Renderer::checkWalksComplete reports. Devices may impose a lower limit of their own (llvmpipe
    /// ends an invocation after 65,535 iterations): a walk they end is flagged the same way.
    uint32_t iterationLimit = 0xFFFFFFFFu;
    /// Bounces of indirect light (0, 1 or 2): each disk reflects what reaches it (its albedo times
    /// directIrradiance in shared.h plus the last bounce: reflectedLight), and a gather pass over
    /// the hierarchy, the walk of pass 1 with the form-factor kernel, the bins and smooth level of
    /// detail, and light from the emitters' front faces, gives every refined vertex the light
    /// bounced to it. Coarse receivers gather like they occlude (carry, refine list); never brute
    /// force.
    uint32_t indirect = 0;
};

/// Every field equal (floats compared exactly).
bool operator==(const OcclusionSettings& a, const OcclusionSettings& b);
/// Whether the passes clamp per coverage cell: directional, and coverage Cells, or Auto on a
/// layered hierarchy (Hierarchy::layered).
bool usesCoverageCells(const OcclusionSettings& s, bool layered);
/// The least footprint the cells take (OcclusionSettings::cellFootprint; the shaders' push
/// constant and the tools' reports): 0 where the passes use no cells (usesCoverageCells), else the
/// setting, or for kCellFootprintAuto 0.25 on scenes of one layer and 0 on layered ones
/// (Hierarchy::layered). On one layer 0.25 halves the popping of small shadows (CesiumMan);
/// where layers lie behind one another a shadow spread over more cells is clamped less by the
/// layers, and reads darker (BrainStem at subdiv 0: MAE 0.050 against 0.045; docs/PERFORMANCE.md,
/// session 28).
float cellFootprintFor(const OcclusionSettings& s, bool layered);
/// What clamps the shadow, by name, for the tools' reports: "sum" (not directional), "bins" or "cells".
const char* coverageName(const OcclusionSettings& s, bool layered);
inline bool operator!=(const OcclusionSettings& a, const OcclusionSettings& b) { return !(a == b); }

/// The most depth maps a frame may render (OcclusionSettings::directions).
constexpr uint32_t kMaxDepthMapDirections = 16384;

/// `count` unit directions spread evenly over the sphere: the spherical Fibonacci set,
/// z_k = 1 - (2k + 1) / count and azimuth k times the golden angle.
std::vector<glm::vec3> depthMapDirections(uint32_t count);

/// The orthographic view along -direction of the sphere `sphere` (xyz centre, w radius > 0),
/// `resolution` texels square, as depth_map.vert and depth_visibility.comp use it (shared.h).
shader::DepthMapView depthMapView(glm::vec3 direction, glm::vec4 sphere, uint32_t resolution);

/// Which vertices receive: Auto picks per refinement (coarseReceiversFor).
enum class Receivers { Auto, Fine, Coarse };

/// Coarse receivers from this many refined vertices on at subdiv 1 (smaller surfaces cost little,
/// and their cage is too coarse to carry from: docs/ACCURACY.md).
constexpr uint32_t kCoarseReceiversFrom = 4096;
/// OcclusionSettings::coarseReceivers for `receivers` on `refinement`: Auto is coarse from subdiv 2
/// on, and at subdiv 1 from kCoarseReceiversFrom refined vertices.
bool coarseReceiversFor(Receivers receivers, const Refinement& refinement);
/// The default carry is twice as tolerant from this many receivers on (carryTolerance).
constexpr size_t kDenseReceiversFrom = 4096;
/// The tolerance the carry to refinement level `level` from `receivers` coarse receivers applies
/// (refineByTolerance): the settings' coarseTolerance unless it is kCoarseToleranceAuto; by default 0.15, and 0.3
/// where the receivers are a subdivided level (level >= 2) of at least kDenseReceiversFrom
/// vertices. There the carried error per unit of the parents' spread is about half as large: on
/// CesiumMan it halves from subdiv 1 (the cage's 2,338 vertices receive) to subdiv 2 (9,346), so
/// the doubled tolerance refines where the carried error is about as large as at subdiv 1. Small
/// models at subdiv 2 (Fox, RiggedFigure: 500-1,200 receivers) and BrainStem's dense cage at
/// subdiv 1 lose accuracy with it (docs/PERFORMANCE.md, session 13).
float carryTolerance(const OcclusionSettings& settings, int level, size_t receivers);

/// Disks of a refined surface on the CPU (same gather as shaders/disks.comp).
std::vector<shader::Disk> computeDisks(const Refinement& refinement, const std::vector<glm::vec3>& positions);

/// CPU refit of the hierarchy's geometry from the disks (same math as shaders/refit.comp, mode 0).
void refitGeometry(Hierarchy& hierarchy, const std::vector<shader::Disk>& disks);
/// CPU refit of pass-1 accessibility (mode 1): leaves take their receiver's value, clusters the
/// area-weighted mean of their children.
void refitAccessibility(Hierarchy& hierarchy, const std::vector<shader::Occlusion>& pass1);

/// The refined vertices that receive under `settings`: Refinement::carry's receivers with
/// coarseReceivers, every vertex otherwise; ascending.
std::vector<uint32_t> receiversOf(const Refinement& refinement, const OcclusionSettings& settings);

/// One occlusion pass on the CPU for every receiver (same math and walk as shaders/occlusion.comp).
/// Pass 2 scales each emitter's shadow by the emitter's own pass-1 accessibility
/// (accessibility.x, set by refitAccessibility). Returns one result per refined vertex;
/// vertices that do not receive (coarseReceivers) are left zero: carryToRefined fills them.
/// `evaluations`, when given, receives the number of emitters evaluated by each receiver, in the
/// order of receiversOf(). `refinement` supplies the polygons for the near field. The hierarchy must
/// be refitted to `disks` (refitGeometry): horizon culling reads the bounds the refit computes.
/// `darkness` (one per refined vertex: Renderer::darkness) gives each receiver its tau
/// (OcclusionSettings::darkThreshold); it is read only when darkThreshold > 0 and not brute force,
/// and then must be given, one per disk, or the pass throws std::invalid_argument.
std::vector<shader::Occlusion> occlusionPass(const Hierarchy& hierarchy, const Refinement& refinement,
                                             const std::vector<shader::Disk>& disks, const OcclusionSettings& settings,
                                             int pass, std::vector<uint32_t>* evaluations = nullptr,
                                             const std::vector<float>* darkness = nullptr);

/// occlusionPass for the listed refined vertices only, in the same math and with the same
/// preconditions (the hierarchy refitted to `disks` by refitGeometry; for pass 2 also
/// refitAccessibility): a sampled reference for a test whose every receiver would take too long on
/// the CPU. Each listed vertex is computed directly by its own walk, also where coarseReceivers
/// would carry it instead; a vertex listed twice is computed twice, with the same result. The
/// other results are left zero. `evaluations`, when given, has one entry per list entry, in its
/// order. Throws std::invalid_argument for an index that is not a refined vertex (>= disks.size()).
std::vector<shader::Occlusion> occlusionPassFor(const Hierarchy& hierarchy, const Refinement& refinement,
                                                const std::vector<shader::Disk>& disks, const OcclusionSettings& settings,
                                                int pass, const std::vector<uint32_t>& receivers,
                                                std::vector<uint32_t>* evaluations = nullptr,
                                                const std::vector<float>* darkness = nullptr);

/// The whole CPU reference: refit, pass 1 (carried to every vertex), accessibility refit, pass 2,
/// blend, carry. Returns the final per-vertex result (bent normal, accessibility); pass1, when
/// given, receives pass 1. `darkness`: as for occlusionPass.
std::vector<shader::Occlusion> computeOcclusion(Hierarchy& hierarchy, const Refinement& refinement,
                                                const std::vector<shader::Disk>& disks, const OcclusionSettings& settings,
                                                std::vector<shader::Occlusion>* pass1 = nullptr,
                                                const std::vector<float>* darkness = nullptr);

/// The settings the clip's darkness is taken with (Renderer::calibrateDarkness on the GPU,
/// computeDarkness on the CPU): the defaults but for a walk at tau 4
/// with no near field, one pass, and with `coarseReceivers` (the refinement has a carry) coarse
/// receivers that carry everything (coarseTolerance 10: no refine list). The darkness only ranks
/// the receivers, so it is taken cheaply: on CesiumMan at subdiv 1 (the cells, a ramp over
/// 0.2-0.4) the popping and MAE of the frames that use it read as with the darkness of the default
/// settings (0.0030 against 0.0029, MAE 0.00356 against 0.00351), and on BrainStem it takes a third
/// of the time (3.4 s against 10.8 s for 8 poses; docs/PERFORMANCE.md, session 25). It is the same whatever a frame's own
/// settings. Its coverage is Auto and it has no least footprint (the defaults before session 28,
/// with which the dark threshold was calibrated): bins where the scene has one layer.
OcclusionSettings darknessSettings(bool coarseReceivers);

/// The clip's darkness on the CPU, the reference of Renderer::calibrateDarkness: for each posed
/// cage in `posedCages` (PreparedScene::darknessTimes), pass 1 of computeOcclusion at
/// darknessSettings (coarse receivers where the refinement has a carry), and per refined vertex
/// the largest 1 - accessibility: the `darkness` that OcclusionSettings::darkThreshold reads.
/// Refits `hierarchy` to each pose in turn. Throws std::invalid_argument without poses.
std::vector<float> computeDarkness(Hierarchy& hierarchy, const Refinement& refinement,
                                   const std::vector<std::vector<glm::vec3>>& posedCages);

/// The indirect light on the CPU, the same math as the GPU's (refit mode 2, the gather of
/// shaders/occlusion.comp, and with coarse receivers the carry and the refine list): settings.indirect
/// bounces (1 or 2) over `hierarchy` (tau everywhere: no darkThreshold), whose geometry is refitted to `disks` (computeOcclusion does
/// it), from the final results `final` and the per-vertex `albedo` (vertexAlbedo). With coarse
/// receivers, `pass1` gives the refine list (refineByTolerance). Returns the last bounce's indirect
/// irradiance per refined vertex (rgb; w = 0).
std::vector<glm::vec4> computeIndirect(const Hierarchy& hierarchy, const Refinement& refinement,
                                       const std::vector<shader::Disk>& disks,
                                       const std::vector<shader::Occlusion>& final,
                                       const std::vector<glm::vec4>& albedo, const OcclusionSettings& settings,
                                       const std::vector<shader::Occlusion>* pass1 = nullptr);

/// The final accessibility of a receiver from its passes (blend of pass 1 and pass 2).
inline float blendAccessibility(float pass1, float pass2, const OcclusionSettings& s) {
    return s.passes == 1 ? pass1 : s.blend * pass2 + (1.0f - s.blend) * pass1;
}

}  // namespace dao
