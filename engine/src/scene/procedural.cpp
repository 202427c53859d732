// dao: shared builders of the procedural scenes (see procedural.h).
#include "procedural.h"

#include <cmath>

namespace dao::procedural {

Primitive gridPlane(const std::vector<float>& xs, const std::vector<float>& zs, float height) {
    Primitive p;
    const uint32_t side = uint32_t(zs.size());
    for (float x : xs) {
        for (float z : zs) {
            p.positions.emplace_back(x, height, z);
            p.normals.emplace_back(0.0f, 1.0f, 0.0f);
        }
    }
    // Vertex (i, j) is at index i * side + j; (+Z) x (+X) = +Y, so this order faces up.
    for (uint32_t i = 0; i + 1 < uint32_t(xs.size()); ++i) {
        for (uint32_t j = 0; j + 1 < side; ++j) {
            const uint32_t a = i * side + j;
            p.faceVertexCounts.push_back(4);
            p.faceVertexIndices.insert(p.faceVertexIndices.end(), {a, a + 1, a + side + 1, a + side});
        }
    }
    return p;
}

std::vector<float> gradedAxis(float half, int cells, float growth) {
    // partial[k] = growth^0 + ... + growth^(k-1): the distance of coordinate k from the centre in
    // units of the first cell; scaled so that partial[cells] maps to exactly `half`.
    std::vector<float> partial(size_t(cells) + 1, 0.0f);
    float step = 1.0f;
    for (int k = 1; k <= cells; ++k) {
        partial[size_t(k)] = partial[size_t(k) - 1] + step;
        step *= growth;
    }
    std::vector<float> out;
    out.reserve(2 * size_t(cells) + 1);
    for (int k = cells; k >= 1; --k) out.push_back(-half * (partial[size_t(k)] / partial[size_t(cells)]));
    out.push_back(0.0f);
    for (int k = 1; k <= cells; ++k) out.push_back(half * (partial[size_t(k)] / partial[size_t(cells)]));
    return out;
}

Primitive revolve(const RevolveFrame& frame, float firstPole, const std::vector<Ring>& rings, float lastPole,
                  int segments) {
    Primitive p;
    // 0 - along rather than -along, so that the zero components stay +0 (bit-stable output).
    p.positions.push_back(frame.origin + firstPole * frame.along);
    p.normals.push_back(glm::vec3(0.0f) - frame.along);
    for (const Ring& r : rings) {
        for (int j = 0; j < segments; ++j) {
            const float theta = 2.0f * kPi * float(j) / float(segments);
            const glm::vec3 radial = std::cos(theta) * frame.u + std::sin(theta) * frame.v;
            p.positions.push_back(frame.origin + r.axial * frame.along + r.radius * radial);
            p.normals.push_back(r.normalAxial * frame.along + r.normalRadial * radial);
        }
    }
    p.positions.push_back(frame.origin + lastPole * frame.along);
    p.normals.push_back(frame.along);

    // Around a quad: first along increasing theta, then along the profile. With the profile's
    // tangent (t_axial, t_radial) the face normal is t_axial * radial - t_radial * along, the
    // tangent turned a quarter from the axis towards the radial direction (procedural.h).
    const uint32_t n = uint32_t(segments);
    const uint32_t ringCount = uint32_t(rings.size());
    const uint32_t last = 1 + ringCount * n;
    const auto at = [n](uint32_t ring, uint32_t j) { return 1 + ring * n + j % n; };
    for (uint32_t j = 0; j < n; ++j) {
        p.faceVertexCounts.push_back(3);
        p.faceVertexIndices.insert(p.faceVertexIndices.end(), {0u, at(0, j + 1), at(0, j)});
    }
    for (uint32_t r = 0; r + 1 < ringCount; ++r) {
        for (uint32_t j = 0; j < n; ++j) {
            p.faceVertexCounts.push_back(4);
            p.faceVertexIndices.insert(p.faceVertexIndices.end(),
                                       {at(r, j), at(r, j + 1), at(r + 1, j + 1), at(r + 1, j)});
        }
    }
    for (uint32_t j = 0; j < n; ++j) {
        p.faceVertexCounts.push_back(3);
        p.faceVertexIndices.insert(p.faceVertexIndices.end(), {at(ringCount - 1, j), at(ringCount - 1, j + 1), last});
    }
    return p;
}

Primitive openTube(const RevolveFrame& frame, float length, float radius, int rings, int segments) {
    Primitive p;
    for (int r = 0; r <= rings; ++r) {
        const float axial = length * float(r) / float(rings);
        for (int j = 0; j < segments; ++j) {
            const float theta = 2.0f * kPi * float(j) / float(segments);
            const glm::vec3 radial = std::cos(theta) * frame.u + std::sin(theta) * frame.v;
            p.positions.push_back(frame.origin + axial * frame.along + radius * radial);
            p.normals.push_back(radial);
        }
    }
    // Along increasing theta, then along the axis: (v x along) = u, away from the axis (as revolve).
    const uint32_t n = uint32_t(segments);
    const auto at = [n](uint32_t ring, uint32_t j) { return ring * n + j % n; };
    for (uint32_t r = 0; r < uint32_t(rings); ++r) {
        for (uint32_t j = 0; j < n; ++j) {
            p.faceVertexCounts.push_back(4);
            p.faceVertexIndices.insert(p.faceVertexIndices.end(), {at(r, j), at(r, j + 1), at(r + 1, j + 1), at(r + 1, j)});
        }
    }
    return p;
}

Primitive mergePrimitives(const Primitive& a, const Primitive& b) {
    Primitive m = a;
    const uint32_t base = uint32_t(a.positions.size());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    m.normals.insert(m.normals.end(), b.normals.begin(), b.normals.end());
    m.faceVertexCounts.insert(m.faceVertexCounts.end(), b.faceVertexCounts.begin(), b.faceVertexCounts.end());
    for (uint32_t i : b.faceVertexIndices) m.faceVertexIndices.push_back(base + i);
    return m;
}

std::vector<AxisSample> roundedAxis(const std::vector<float>& flats, int bandCells) {
    // Band sample k of bandCells sits at angle 45 degrees * k / bandCells from the middle of the
    // outer face it lies on (tan of that angle in units of the radius); k = bandCells is the
    // lattice's edge, where the band offset is exactly 1.
    const auto band = [bandCells](int k) {
        return k == bandCells ? 1.0f : std::tan(0.25f * kPi * float(k) / float(bandCells));
    };
    std::vector<AxisSample> out;
    for (int k = bandCells; k >= 1; --k) out.push_back({flats.front(), -band(k)});
    for (float f : flats) out.push_back({f, 0.0f});
    for (int k = 1; k <= bandCells; ++k) out.push_back({flats.back(), band(k)});
    return out;
}

Primitive roundedBox(glm::vec3 centre, float radius, const std::vector<AxisSample>& xs,
                     const std::vector<AxisSample>& ys, const std::vector<AxisSample>& zs) {
    const std::vector<AxisSample>* axes[3] = {&xs, &ys, &zs};
    const uint32_t count[3] = {uint32_t(xs.size()), uint32_t(ys.size()), uint32_t(zs.size())};
    const auto latticeIndex = [&](const uint32_t q[3]) { return (q[0] * count[1] + q[1]) * count[2] + q[2]; };

    // Vertices: the lattice points on the outer faces, in lattice order.
    Primitive p;
    std::vector<uint32_t> vertexOf(static_cast<size_t>(count[0]) * count[1] * count[2], 0);
    uint32_t l[3];
    for (l[0] = 0; l[0] < count[0]; ++l[0]) {
        for (l[1] = 0; l[1] < count[1]; ++l[1]) {
            for (l[2] = 0; l[2] < count[2]; ++l[2]) {
                bool surface = false;
                for (int a = 0; a < 3; ++a) surface = surface || l[a] == 0 || l[a] + 1 == count[a];
                if (!surface) continue;
                glm::vec3 flat, band;
                for (int a = 0; a < 3; ++a) {
                    flat[a] = (*axes[a])[l[a]].flat;
                    band[a] = (*axes[a])[l[a]].band;
                }
                const glm::vec3 normal = glm::normalize(band);
                vertexOf[latticeIndex(l)] = uint32_t(p.positions.size());
                p.positions.push_back(centre + flat + radius * normal);
                p.normals.push_back(normal);
            }
        }
    }

    // Faces: the quads of each outer face of the lattice. On the face normal to axis a, the other
    // two axes b, c in cyclic order have cross(e_b, e_c) = e_a, so (b then c) is counter-clockwise
    // seen from the + side; the - side takes the reverse order.
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (int side = 0; side < 2; ++side) {
            l[a] = side ? count[a] - 1 : 0;
            for (uint32_t i = 0; i + 1 < count[b]; ++i) {
                for (uint32_t j = 0; j + 1 < count[c]; ++j) {
                    const auto corner = [&](uint32_t di, uint32_t dj) {
                        uint32_t q[3];
                        q[a] = l[a];
                        q[b] = i + di;
                        q[c] = j + dj;
                        return vertexOf[latticeIndex(q)];
                    };
                    p.faceVertexCounts.push_back(4);
                    if (side)
                        p.faceVertexIndices.insert(p.faceVertexIndices.end(),
                                                   {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)});
                    else
                        p.faceVertexIndices.insert(p.faceVertexIndices.end(),
                                                   {corner(0, 0), corner(0, 1), corner(1, 1), corner(1, 0)});
                }
            }
        }
    }
    return p;
}

}  // namespace dao::procedural
