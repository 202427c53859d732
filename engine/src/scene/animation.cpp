// dao: node transforms, animation sampling, posing and skinning on the CPU.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "dao/error.h"
#include "dao/scene.h"

namespace dao {

glm::mat4 Node::localMatrix() const {
    if (hasMatrix) return matrix;
    return glm::translate(glm::mat4(1.0f), translation) * glm::mat4_cast(rotation) *
           glm::scale(glm::mat4(1.0f), scale);
}

int findAnimation(const Scene& scene, const std::string& spec) {
    const int count = int(scene.animations.size());
    if (spec.empty()) return count == 0 ? -1 : 0;
    // A name wins over an index, so an animation literally named "1" stays reachable by name.
    for (int i = 0; i < count; ++i)
        if (scene.animations[size_t(i)].name == spec) return i;
    const bool digits = spec.size() <= 9 && std::all_of(spec.begin(), spec.end(), [](char c) {
                            return std::isdigit(static_cast<unsigned char>(c)) != 0;
                        });
    if (digits) {
        const int index = std::stoi(spec);
        if (index < count) return index;
    }
    std::string names;
    for (int i = 0; i < count && i < 20; ++i)
        names += (i ? ", " : "") + (scene.animations[size_t(i)].name.empty()
                                        ? std::to_string(i)
                                        : "'" + scene.animations[size_t(i)].name + "'");
    if (count > 20) names += ", ...";
    throw InputError("animation '" + spec + "' not found; the scene has " + std::to_string(count) +
                     " animation" + (count == 1 ? "" : "s") + (count ? ": " + names : std::string()));
}

namespace {

glm::quat toQuat(const glm::vec4& v) { return glm::quat(v.w, v.x, v.y, v.z); }

// Shortest-path spherical interpolation of unit quaternions a (u = 0) and b (u = 1). Nearly equal
// rotations fall back to a normalised lerp, where sin(theta) would lose all precision.
glm::vec4 slerp(glm::vec4 a, glm::vec4 b, float u) {
    float d = glm::dot(a, b);
    if (d < 0.0f) {  // q and -q are the same rotation; go the short way round
        b = -b;
        d = -d;
    }
    if (d > 0.9995f) return glm::normalize(a + u * (b - a));
    const float theta = std::acos(std::min(d, 1.0f));
    const float s = std::sin(theta);
    return glm::normalize(a * (std::sin((1.0f - u) * theta) / s) + b * (std::sin(u * theta) / s));
}

glm::vec4 restValue(AnimationPath path) {
    switch (path) {
        case AnimationPath::Rotation: return glm::vec4(0, 0, 0, 1);
        case AnimationPath::Scale: return glm::vec4(1, 1, 1, 0);
        default: return glm::vec4(0.0f);
    }
}

glm::vec4 normalizedRotation(glm::vec4 v) {
    const float len = glm::length(v);
    return len > 0.0f ? v / len : glm::vec4(0, 0, 0, 1);
}

}  // namespace

glm::vec4 sampleAnimation(const AnimationSampler& sampler, AnimationPath path, float t) {
    const size_t keys = sampler.times.size();
    const bool cubic = sampler.interpolation == Interpolation::CubicSpline;
    // Cubic splines store (in-tangent, value, out-tangent) per key.
    const auto value = [&](size_t k) { return sampler.values[cubic ? 3 * k + 1 : k]; };
    const bool rotation = path == AnimationPath::Rotation;
    if (keys == 0 || sampler.values.size() < keys * (cubic ? 3 : 1)) return restValue(path);

    // Clamp to the key range; `!(t > first)` also sends a NaN time to the first key.
    if (keys == 1 || !(t > sampler.times.front()))
        return rotation && cubic ? normalizedRotation(value(0)) : value(0);
    if (t >= sampler.times.back())
        return rotation && cubic ? normalizedRotation(value(keys - 1)) : value(keys - 1);

    // times[k] <= t < times[k + 1]. upper_bound skips over keys with equal times, so dt > 0.
    const size_t k =
        size_t(std::upper_bound(sampler.times.begin(), sampler.times.end(), t) - sampler.times.begin()) - 1;
    const float t0 = sampler.times[k];
    const float dt = sampler.times[k + 1] - t0;
    const float u = std::clamp((t - t0) / dt, 0.0f, 1.0f);

    switch (sampler.interpolation) {
        case Interpolation::Step: return value(k);
        case Interpolation::Linear: {
            const glm::vec4 a = value(k), b = value(k + 1);
            return rotation ? slerp(a, b, u) : a + u * (b - a);
        }
        case Interpolation::CubicSpline: {
            // glTF 2.0 Appendix C: Hermite spline with tangents scaled by the key interval.
            // m0 is key k's out-tangent, m1 is key k+1's in-tangent.
            const glm::vec4 p0 = sampler.values[3 * k + 1];
            const glm::vec4 m0 = sampler.values[3 * k + 2] * dt;
            const glm::vec4 p1 = sampler.values[3 * (k + 1) + 1];
            const glm::vec4 m1 = sampler.values[3 * (k + 1)] * dt;
            const float u2 = u * u, u3 = u2 * u;
            const glm::vec4 p = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 +
                                (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1;
            return rotation ? normalizedRotation(p) : p;
        }
    }
    return value(k);
}

std::vector<glm::mat4> poseNodes(const Scene& scene, int animation, float t) {
    const size_t n = scene.nodes.size();
    std::vector<Node> posed(scene.nodes);
    if (animation >= 0) {
        if (size_t(animation) >= scene.animations.size())
            throw InputError("animation " + std::to_string(animation) + " does not exist (the scene has " +
                             std::to_string(scene.animations.size()) + ")");
        const Animation& anim = scene.animations[size_t(animation)];
        const float time = std::clamp(std::isfinite(t) ? t : anim.start, anim.start, anim.end);
        for (const AnimationChannel& ch : anim.channels) {
            if (ch.node < 0 || size_t(ch.node) >= n || ch.sampler < 0 ||
                size_t(ch.sampler) >= anim.samplers.size())
                continue;  // the loader rejects these; hand-built scenes are not trusted either
            Node& node = posed[size_t(ch.node)];
            if (node.hasMatrix) continue;  // glTF forbids animating a node given by "matrix"
            if (ch.path == AnimationPath::Weights) continue;
            const glm::vec4 v = sampleAnimation(anim.samplers[size_t(ch.sampler)], ch.path, time);
            switch (ch.path) {
                case AnimationPath::Translation: node.translation = glm::vec3(v); break;
                case AnimationPath::Rotation: node.rotation = toQuat(v); break;
                case AnimationPath::Scale: node.scale = glm::vec3(v); break;
                case AnimationPath::Weights: break;  // poseMorphWeights
            }
        }
    }

    // Parents before children: a depth-first walk from every parentless node, which covers the
    // scene roots and also nodes outside the displayed scene. A node never reached (only possible
    // in a hand-built scene with a cycle) keeps its local matrix.
    std::vector<glm::mat4> world(n);
    std::vector<bool> done(n, false);
    std::vector<int> stack;
    for (size_t r = 0; r < n; ++r) {
        if (scene.nodes[r].parent >= 0) continue;
        world[r] = posed[r].localMatrix();
        done[r] = true;
        stack.assign(1, int(r));
        while (!stack.empty()) {
            const int p = stack.back();
            stack.pop_back();
            for (int c : scene.nodes[size_t(p)].children) {
                if (c < 0 || size_t(c) >= n || done[size_t(c)]) continue;
                world[size_t(c)] = world[size_t(p)] * posed[size_t(c)].localMatrix();
                done[size_t(c)] = true;
                stack.push_back(c);
            }
        }
    }
    for (size_t i = 0; i < n; ++i)
        if (!done[i]) world[i] = posed[i].localMatrix();
    return world;
}

std::vector<float> sampleWeights(const AnimationSampler& sampler, float t) {
    const size_t keys = sampler.times.size(), n = sampler.weightCount;
    const bool cubic = sampler.interpolation == Interpolation::CubicSpline;
    std::vector<float> out(n, 0.0f);
    if (keys == 0 || n == 0 || sampler.weights.size() < keys * n * (cubic ? 3 : 1)) return out;
    // Element i of value slot `slot` (for cubic splines: 3 slots per key, in-tangent, value, out-tangent).
    const auto at = [&](size_t slot, size_t i) { return sampler.weights[slot * n + i]; };
    const auto valueSlot = [&](size_t k) { return cubic ? 3 * k + 1 : k; };
    size_t k = 0;
    float u = 0.0f, dt = 0.0f;
    bool between = false;
    if (keys > 1 && t > sampler.times.front() && t < sampler.times.back()) {
        k = size_t(std::upper_bound(sampler.times.begin(), sampler.times.end(), t) - sampler.times.begin()) - 1;
        dt = sampler.times[k + 1] - sampler.times[k];
        u = std::clamp((t - sampler.times[k]) / dt, 0.0f, 1.0f);
        between = true;
    } else if (keys > 1 && t >= sampler.times.back()) {
        k = keys - 1;
    }
    for (size_t i = 0; i < n; ++i) {
        if (!between || sampler.interpolation == Interpolation::Step) {
            out[i] = at(valueSlot(k), i);
        } else if (sampler.interpolation == Interpolation::Linear) {
            const float a = at(k, i), b = at(k + 1, i);
            out[i] = a + u * (b - a);
        } else {
            const float p0 = at(3 * k + 1, i), m0 = at(3 * k + 2, i) * dt;
            const float p1 = at(3 * (k + 1) + 1, i), m1 = at(3 * (k + 1), i) * dt;
            const float u2 = u * u, u3 = u2 * u;
            out[i] = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1;
        }
    }
    return out;
}

std::vector<std::vector<float>> poseMorphWeights(const Scene& scene, int animation, float t) {
    std::vector<std::vector<float>> out(scene.nodes.size());
    for (size_t i = 0; i < scene.nodes.size(); ++i) {
        const Node& node = scene.nodes[i];
        if (node.mesh < 0 || size_t(node.mesh) >= scene.meshes.size()) continue;
        const Mesh& mesh = scene.meshes[size_t(node.mesh)];
        if (mesh.weights.empty()) continue;
        out[i] = node.weights.size() == mesh.weights.size() ? node.weights : mesh.weights;
    }
    if (animation < 0 || size_t(animation) >= scene.animations.size()) return out;
    const Animation& anim = scene.animations[size_t(animation)];
    const float time = std::clamp(std::isfinite(t) ? t : anim.start, anim.start, anim.end);
    for (const AnimationChannel& ch : anim.channels) {
        if (ch.path != AnimationPath::Weights || ch.node < 0 || size_t(ch.node) >= out.size() || ch.sampler < 0 ||
            size_t(ch.sampler) >= anim.samplers.size())
            continue;
        std::vector<float> w = sampleWeights(anim.samplers[size_t(ch.sampler)], time);
        if (w.size() == out[size_t(ch.node)].size()) out[size_t(ch.node)] = std::move(w);
    }
    return out;
}

std::vector<Instance> sceneInstances(const Scene& scene) {
    std::vector<Instance> out;
    std::vector<bool> seen(scene.nodes.size(), false);
    std::vector<int> stack;
    // Pre-order: children are pushed in reverse so that they pop in file order.
    for (int root : scene.roots) {
        stack.assign(1, root);
        while (!stack.empty()) {
            const int i = stack.back();
            stack.pop_back();
            if (i < 0 || size_t(i) >= scene.nodes.size() || seen[size_t(i)]) continue;
            seen[size_t(i)] = true;
            const Node& node = scene.nodes[size_t(i)];
            if (node.mesh >= 0 && size_t(node.mesh) < scene.meshes.size()) {
                const bool skinned = node.skin >= 0 && size_t(node.skin) < scene.skins.size();
                out.push_back(Instance{i, node.mesh, skinned ? node.skin : -1});
            }
            for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) stack.push_back(*c);
        }
    }
    return out;
}

std::vector<glm::mat4> instancePalette(const Scene& scene, const Instance& instance,
                                       const std::vector<glm::mat4>& world) {
    if (instance.skin < 0) return {world.at(size_t(instance.node))};
    const Skin& skin = scene.skins.at(size_t(instance.skin));
    std::vector<glm::mat4> palette(skin.joints.size());
    for (size_t j = 0; j < skin.joints.size(); ++j)
        palette[j] = world.at(size_t(skin.joints[j])) * skin.inverseBindMatrices.at(j);
    return palette;
}

glm::vec3 skinPoint(const std::vector<glm::mat4>& palette, glm::uvec4 joints, glm::vec4 weights,
                    glm::vec3 p) {
    glm::vec4 sum(0.0f);
    for (int i = 0; i < 4; ++i)
        if (weights[i] != 0.0f) sum += weights[i] * (palette[joints[i]] * glm::vec4(p, 1.0f));
    return glm::vec3(sum);
}

}  // namespace dao
