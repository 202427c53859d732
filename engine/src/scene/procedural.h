// dao: shared builders of the procedural scenes (builtin_scene.cpp, builtin_scenes.cpp).
//
// Each builder returns one Primitive with positions and normals filled in (no joints, weights or
// colour; the caller adds them). Every closed surface they make is a manifold without repeated
// positions (poles are single vertices, seams are shared) whose faces wind counter-clockwise seen
// from outside, as the cage welding and OpenSubdiv expect. All of it is plain float arithmetic on
// the arguments: the same arguments give bit-identical output.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "dao/scene.h"

namespace dao::procedural {

constexpr float kPi = 3.14159265358979323846f;

inline float radians(float degrees) { return degrees * (kPi / 180.0f); }

/// An open, flat grid of quads in the plane y = height, facing +y. Vertex (i, j) is at
/// (xs[i], height, zs[j]) with index i * zs.size() + j. xs and zs must be strictly increasing,
/// with at least two values each.
Primitive gridPlane(const std::vector<float>& xs, const std::vector<float>& zs, float height);

/// 2 * cells + 1 coordinates from -half to half, symmetric about an exact 0 in the middle, whose
/// spacing grows by the factor `growth` from each cell to the next one outward (growth 1 gives a
/// uniform grid). The ends are exactly -half and half.
std::vector<float> gradedAxis(float half, int cells, float growth);

/// One ring of a surface of revolution: its position along the axis, its distance from the axis,
/// and its unit normal's components along the axis and away from it.
struct Ring {
    float axial, radius, normalAxial, normalRadial;
};

/// The axis of a surface of revolution: the point at axial 0, the axis direction, and the two
/// directions the ring angle theta runs between (theta = 0 at u, a quarter turn at v).
/// (along, u, v) must be a right-handed orthonormal frame: cross(u, v) = along.
struct RevolveFrame {
    glm::vec3 origin, along, u, v;
};

/// A closed surface of revolution: a pole on the axis at axial firstPole, then the rings in order,
/// then a pole at lastPole. The profile may turn back along the axis (a bowl's inner wall does).
/// Drawn in the (axial, radial) half-plane with axial to the right and radial up, the faces face
/// the left of the profile's direction of travel: a profile that runs towards +axial faces away
/// from the axis, one that runs back towards -axial faces the axis. Vertex 0 is the first pole,
/// vertex 1 + r * segments + j is ring r at angle theta = 2 pi j / segments, the last vertex is the
/// last pole. Quads between rings, triangle fans at the poles.
Primitive revolve(const RevolveFrame& frame, float firstPole, const std::vector<Ring>& rings, float lastPole,
                  int segments);

/// An open tube (a pipe without caps): `rings` + 1 rings of radius `radius` from axial 0 to
/// `length`, `segments` vertices each, quads facing away from the axis. Vertex r * segments + j is
/// ring r at angle theta = 2 pi j / segments.
Primitive openTube(const RevolveFrame& frame, float length, float radius, int rings, int segments);

/// One primitive holding both: b's vertices follow a's, and its faces index them. The colour is a's.
Primitive mergePrimitives(const Primitive& a, const Primitive& b);

/// One lattice coordinate along an axis of a rounded box: `flat` is the coordinate on the inner
/// box, `band` the offset into the rounded border in units of the rounding radius (-1 and 1 on
/// the outer faces of the lattice, 0 inside the flat part).
struct AxisSample {
    float flat, band;
};

/// The samples along one axis of a rounded box whose inner box spans flats.front()..flats.back()
/// (one value: the inner box is flat along this axis, as a sphere is along all three), with
/// bandCells cells in each rounded border, equally spaced in angle.
std::vector<AxisSample> roundedAxis(const std::vector<float>& flats, int bandCells);

/// The closed surface of a rounded box: every point within `radius` of the axis-aligned inner box
/// centre + [xs.front().flat, xs.back().flat] x ... The vertices are the surface points of the
/// lattice xs x ys x zs (a quadrangulated cube), each pushed onto the rounded surface: position
/// centre + flat + radius * normalize(band), normal normalize(band). All faces are quads. With
/// single flat samples the result is a cube sphere; with one long axis, a capsule.
Primitive roundedBox(glm::vec3 centre, float radius, const std::vector<AxisSample>& xs,
                     const std::vector<AxisSample>& ys, const std::vector<AxisSample>& zs);

}  // namespace dao::procedural
