// Tests of animation sampling, posing and --anim resolution (engine/src/scene/animation.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "dao/error.h"
#include "dao/scene.h"

namespace {

using dao::AnimationPath;
using dao::AnimationSampler;
using dao::Interpolation;

constexpr float kPi = 3.14159265358979323846f;

AnimationSampler makeSampler(Interpolation mode, std::vector<float> times, std::vector<glm::vec4> values) {
    AnimationSampler s;
    s.interpolation = mode;
    s.times = std::move(times);
    s.values = std::move(values);
    return s;
}

glm::vec4 axisAngle(glm::vec3 axis, float radians) {  // (x, y, z, w) as the samplers store it
    const glm::quat q = glm::angleAxis(radians, glm::normalize(axis));
    return glm::vec4(q.x, q.y, q.z, q.w);
}

void expectNear(glm::vec4 actual, glm::vec4 expected, float tolerance = 1e-5f) {
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(actual[i], expected[i], tolerance) << "component " << i;
}

void expectNear(glm::vec3 actual, glm::vec3 expected, float tolerance = 1e-5f) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(actual[i], expected[i], tolerance) << "component " << i;
}

TEST(Animation, StepHoldsEachKeyUntilTheNext) {
    const auto s = makeSampler(Interpolation::Step, {0, 1, 2}, {{1, 0, 0, 0}, {2, 0, 0, 0}, {3, 0, 0, 0}});
    const auto at = [&](float t) { return dao::sampleAnimation(s, AnimationPath::Translation, t).x; };
    EXPECT_EQ(at(0.0f), 1.0f);
    EXPECT_EQ(at(0.5f), 1.0f);
    EXPECT_EQ(at(0.999f), 1.0f);
    EXPECT_EQ(at(1.0f), 2.0f);
    EXPECT_EQ(at(1.999f), 2.0f);
    EXPECT_EQ(at(2.0f), 3.0f);
}

TEST(Animation, LinearTranslationIsALerp) {
    const auto s = makeSampler(Interpolation::Linear, {1, 3}, {{0, 0, 0, 0}, {4, 8, -4, 0}});
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, 1.5f), {1, 2, -1, 0});
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, 2.0f), {2, 4, -2, 0});
    expectNear(dao::sampleAnimation(s, AnimationPath::Scale, 3.0f), {4, 8, -4, 0});
}

TEST(Animation, LinearRotationIsASlerp) {
    const glm::vec4 identity(0, 0, 0, 1);
    const glm::vec4 quarter = axisAngle({0, 0, 1}, 0.5f * kPi);
    const auto s = makeSampler(Interpolation::Linear, {0, 1}, {identity, quarter});
    // Halfway from identity to 90 degrees about Z is 45 degrees about Z.
    expectNear(dao::sampleAnimation(s, AnimationPath::Rotation, 0.5f), axisAngle({0, 0, 1}, 0.25f * kPi));
    // Constant angular speed: a quarter of the way is 22.5 degrees (a plain lerp would not be).
    expectNear(dao::sampleAnimation(s, AnimationPath::Rotation, 0.25f), axisAngle({0, 0, 1}, 0.125f * kPi));

    // -q is the same rotation as q: interpolation must take the short way, not swing through 270.
    const auto flipped = makeSampler(Interpolation::Linear, {0, 1}, {identity, -quarter});
    const glm::vec4 mid = dao::sampleAnimation(flipped, AnimationPath::Rotation, 0.5f);
    const glm::vec4 expected = axisAngle({0, 0, 1}, 0.25f * kPi);
    EXPECT_NEAR(std::fabs(glm::dot(mid, expected)), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(mid), 1.0f, 1e-5f);
}

TEST(Animation, CubicSplineFollowsTheHermiteFormula) {
    // Keys at t = 0 and t = 2 (dt = 2), each stored as (in-tangent, value, out-tangent). The
    // in-tangent of key 0 and the out-tangent of key 1 do not take part and are set to junk.
    const auto s =
        makeSampler(Interpolation::CubicSpline, {0, 2},
                    {{9, 9, 9, 0}, {1, 0, 0, 0}, {1, 2, 0, 0}, {-1, 2, 0, 0}, {3, 0, 0, 0}, {7, 7, 7, 0}});
    // t = 0.5: u = 0.25, h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = -0.046875, and
    // p = h00 p0 + h10 dt m0 + h01 p1 + h11 dt m1 with m0 = (1, 2, 0), m1 = (-1, 2, 0):
    // x = 0.84375 + 0.28125 + 0.46875 + 0.09375 = 1.6875, y = 0.5625 - 0.1875 = 0.375.
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, 0.5f), {1.6875f, 0.375f, 0, 0});
    // t = 1: u = 0.5: x = 0.5 + 0.25 + 1.5 + 0.25 = 2.5; y = 0.5 - 0.5 = 0.
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, 1.0f), {2.5f, 0, 0, 0});
    // The keys themselves and clamping use the values, never the tangents.
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, 0.0f), {1, 0, 0, 0});
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, -3.0f), {1, 0, 0, 0});
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, 2.0f), {3, 0, 0, 0});
    expectNear(dao::sampleAnimation(s, AnimationPath::Translation, 9.0f), {3, 0, 0, 0});
}

TEST(Animation, CubicSplineRotationsAreNormalised) {
    const glm::vec4 a(0, 0, 0, 1), b = axisAngle({1, 0, 0}, 1.0f);
    const glm::vec4 tangent(0.3f, 0.1f, 0.0f, 0.2f);
    const auto s =
        makeSampler(Interpolation::CubicSpline, {0, 1}, {tangent, a, tangent, tangent, b, tangent});
    for (float t : {0.1f, 0.5f, 0.9f})
        EXPECT_NEAR(glm::length(dao::sampleAnimation(s, AnimationPath::Rotation, t)), 1.0f, 1e-5f);
}

TEST(Animation, TimeIsClampedToTheKeys) {
    const auto s = makeSampler(Interpolation::Linear, {1, 2}, {{5, 0, 0, 0}, {7, 0, 0, 0}});
    EXPECT_EQ(dao::sampleAnimation(s, AnimationPath::Translation, -10.0f).x, 5.0f);
    EXPECT_EQ(dao::sampleAnimation(s, AnimationPath::Translation, 0.99f).x, 5.0f);
    EXPECT_EQ(dao::sampleAnimation(s, AnimationPath::Translation, 2.01f).x, 7.0f);
    EXPECT_EQ(dao::sampleAnimation(s, AnimationPath::Translation, 1e9f).x, 7.0f);
    EXPECT_EQ(dao::sampleAnimation(s, AnimationPath::Translation, NAN).x, 5.0f);
}

TEST(Animation, SingleKeyIsConstant) {
    for (Interpolation mode : {Interpolation::Step, Interpolation::Linear}) {
        const auto s = makeSampler(mode, {0.5f}, {{1, 2, 3, 0}});
        for (float t : {-1.0f, 0.5f, 3.0f})
            expectNear(dao::sampleAnimation(s, AnimationPath::Translation, t), {1, 2, 3, 0});
    }
    const auto cubic =
        makeSampler(Interpolation::CubicSpline, {0.5f}, {{8, 8, 8, 0}, {1, 2, 3, 0}, {8, 8, 8, 0}});
    expectNear(dao::sampleAnimation(cubic, AnimationPath::Translation, 2.0f), {1, 2, 3, 0});
}

TEST(Animation, EqualKeyTimesJumpWithoutDividingByZero) {
    const auto s = makeSampler(Interpolation::Linear, {0, 1, 1, 2},
                               {{0, 0, 0, 0}, {1, 0, 0, 0}, {5, 0, 0, 0}, {6, 0, 0, 0}});
    EXPECT_NEAR(dao::sampleAnimation(s, AnimationPath::Translation, 0.5f).x, 0.5f, 1e-6f);
    EXPECT_NEAR(dao::sampleAnimation(s, AnimationPath::Translation, 1.0f).x, 5.0f, 1e-6f);
    EXPECT_NEAR(dao::sampleAnimation(s, AnimationPath::Translation, 1.5f).x, 5.5f, 1e-6f);
}

TEST(Animation, LocalMatrixIsTranslateRotateScale) {
    dao::Node n;
    n.translation = {1, 2, 3};
    n.rotation = glm::angleAxis(0.5f * kPi, glm::vec3(0, 0, 1));
    n.scale = {2, 2, 2};
    // (1,0,0) scaled to (2,0,0), rotated to (0,2,0), translated to (1,4,3).
    expectNear(glm::vec3(n.localMatrix() * glm::vec4(1, 0, 0, 1)), {1, 4, 3});
    n.hasMatrix = true;
    n.matrix = glm::translate(glm::mat4(1.0f), glm::vec3(-5, 0, 0));
    expectNear(glm::vec3(n.localMatrix() * glm::vec4(1, 0, 0, 1)), {-4, 0, 0});
}

// parent (0) -> child (1); node 2 is a parentless node outside the displayed scene.
dao::Scene twoLevelScene() {
    dao::Scene s;
    s.nodes.resize(3);
    s.nodes[0].children = {1};
    s.nodes[0].translation = {1, 0, 0};
    s.nodes[0].rotation = glm::angleAxis(0.5f * kPi, glm::vec3(0, 0, 1));
    s.nodes[1].parent = 0;
    s.nodes[1].translation = {1, 0, 0};
    s.nodes[2].translation = {0, 0, 7};
    s.roots = {0};
    dao::Animation a;
    a.name = "slide";
    a.samplers.push_back(makeSampler(Interpolation::Linear, {0, 2}, {{1, 0, 0, 0}, {3, 0, 0, 0}}));
    a.channels.push_back({0, AnimationPath::Translation, 0});
    a.start = 0;
    a.end = 2;
    s.animations.push_back(a);
    return s;
}

TEST(Animation, PoseComposesParentAndChild) {
    const dao::Scene s = twoLevelScene();
    const auto rest = dao::poseNodes(s, -1, 0.0f);
    ASSERT_EQ(rest.size(), 3u);
    // The child's offset (1,0,0) is turned by the parent's 90 degrees to (0,1,0), then moved.
    expectNear(glm::vec3(rest[1] * glm::vec4(0, 0, 0, 1)), {1, 1, 0});
    expectNear(glm::vec3(rest[1] * glm::vec4(1, 0, 0, 1)), {1, 2, 0});
    expectNear(glm::vec3(rest[2] * glm::vec4(0, 0, 0, 1)), {0, 0, 7});  // outside the roots

    const auto posed = dao::poseNodes(s, 0, 1.0f);  // parent at x = 2
    expectNear(glm::vec3(posed[0] * glm::vec4(0, 0, 0, 1)), {2, 0, 0});
    expectNear(glm::vec3(posed[1] * glm::vec4(0, 0, 0, 1)), {2, 1, 0});
    const auto late = dao::poseNodes(s, 0, 50.0f);  // clamped to the end: x = 3
    expectNear(glm::vec3(late[1] * glm::vec4(0, 0, 0, 1)), {3, 1, 0});
    EXPECT_THROW(dao::poseNodes(s, 1, 0.0f), dao::InputError);
}

TEST(Animation, MatrixNodesAreNotAnimated) {
    dao::Scene s = twoLevelScene();
    s.nodes[0].hasMatrix = true;
    s.nodes[0].matrix = glm::translate(glm::mat4(1.0f), glm::vec3(0, 5, 0));
    const auto posed = dao::poseNodes(s, 0, 2.0f);
    expectNear(glm::vec3(posed[1] * glm::vec4(0, 0, 0, 1)), {1, 5, 0});
}

TEST(Animation, SkinPointBlendsPaletteMatrices) {
    const std::vector<glm::mat4> palette = {glm::translate(glm::mat4(1.0f), glm::vec3(2, 0, 0)),
                                            glm::translate(glm::mat4(1.0f), glm::vec3(0, 4, 0))};
    expectNear(dao::skinPoint(palette, {0, 1, 0, 0}, {0.75f, 0.25f, 0, 0}, {1, 1, 1}), {2.5f, 2, 1});
    dao::Scene s = twoLevelScene();
    s.meshes.resize(1);
    s.nodes[1].mesh = 0;
    const auto instances = dao::sceneInstances(s);
    ASSERT_EQ(instances.size(), 1u);
    EXPECT_EQ(instances[0].node, 1);
    EXPECT_EQ(instances[0].skin, -1);
    const auto world = dao::poseNodes(s, -1, 0.0f);
    const auto staticPalette = dao::instancePalette(s, instances[0], world);
    ASSERT_EQ(staticPalette.size(), 1u);
    EXPECT_EQ(staticPalette[0], world[1]);
}

TEST(Animation, FindAnimationByNameOrIndex) {
    dao::Scene s;
    EXPECT_EQ(dao::findAnimation(s, ""), -1);
    EXPECT_THROW(dao::findAnimation(s, "0"), dao::InputError);
    s.animations.resize(3);
    s.animations[0].name = "Walk";
    s.animations[1].name = "Run";
    s.animations[2].name = "0";  // a name wins over the index it spells
    EXPECT_EQ(dao::findAnimation(s, ""), 0);
    EXPECT_EQ(dao::findAnimation(s, "Run"), 1);
    EXPECT_EQ(dao::findAnimation(s, "1"), 1);
    EXPECT_EQ(dao::findAnimation(s, "0"), 2);
    EXPECT_THROW(dao::findAnimation(s, "3"), dao::InputError);
    EXPECT_THROW(dao::findAnimation(s, "-1"), dao::InputError);
    EXPECT_THROW(dao::findAnimation(s, "99999999999999999999"), dao::InputError);
    try {
        dao::findAnimation(s, "Jump");
        FAIL() << "no InputError";
    } catch (const dao::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("Jump"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("Walk"), std::string::npos) << e.what();
    }
}

}  // namespace
