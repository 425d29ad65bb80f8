// Motion vectors (RenderToggles::motion_vectors) on the real device: a moving camera and
// a moving object reproject a pixel to where the surface was (checked against the known
// motion, computed here from the cameras and the Box sample's known geometry), views keep
// their own history by view id whatever their order or size, and MotionHistory's rules
// (drop, duplicates, one-frame-deep instance history) on the CPU. 320x180, a few frames.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "GpuTestUtil.h"
#include "game/Simulation.h"
#include "render/MotionHistory.h"

using namespace lantern;

namespace {

constexpr uint32_t kW = 320, kH = 180;

std::unique_ptr<session::RenderSession> motionSession(uint32_t views) {
    session::RenderSessionDesc desc = test::sessionDesc(test::samplePath("Box"), views, kW, kH);
    desc.renderer.debug_motion_readback = true;
    auto session = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(session.ok(), (session.ok() ? "" : session.error()));
    render::RenderToggles toggles;
    toggles.motion_vectors = true;
    session.value()->renderer().setToggles(toggles);
    return std::move(session.value());
}

render::Camera camera(glm::vec3 eye, glm::vec3 target) {
    render::Camera c;
    c.eye = eye;
    c.target = target;
    c.yfov_degrees = 45.0f;
    c.znear = 0.1f;
    c.zfar = 50.0f;
    return c;
}

render::ViewRequest request(const render::Camera& c, uint32_t id, uint32_t w = kW,
                            uint32_t h = kH) {
    render::ViewRequest r{c, w, h, false, id};
    r.read_motion = true;
    return r;
}

glm::mat4 viewProj(const render::Camera& c, uint32_t w, uint32_t h) {
    return render::projectionMatrix(c, float(w) / float(h)) * render::viewMatrix(c);
}

glm::vec2 toPixel(const glm::mat4& view_proj, glm::vec3 p, uint32_t w, uint32_t h) {
    const glm::vec4 clip = view_proj * glm::vec4(p, 1.0f);
    return (glm::vec2(clip) / clip.w * 0.5f + 0.5f) * glm::vec2(float(w), float(h));
}

// Where the ray through the centre of pixel (x, y) meets the plane z = plane_z.
glm::vec3 hitPlaneZ(const glm::mat4& view_proj, uint32_t x, uint32_t y, float plane_z) {
    const glm::mat4 inv = glm::inverse(view_proj);
    const glm::vec2 ndc =
        (glm::vec2(float(x) + 0.5f, float(y) + 0.5f) / glm::vec2(float(kW), float(kH))) * 2.0f -
        1.0f;
    glm::vec4 a = inv * glm::vec4(ndc, 0.0f, 1.0f), b = inv * glm::vec4(ndc, 1.0f, 1.0f);
    const glm::vec3 from = glm::vec3(a) / a.w, to = glm::vec3(b) / b.w;
    const float t = (plane_z - from.z) / (to.z - from.z);
    return from + (to - from) * t;
}

// One frame, completed at once; its motion images by view index and its view ids.
struct MotionFrame {
    std::vector<render::MotionImage> motion;
    std::vector<uint32_t> view_ids;
};

MotionFrame renderMotion(render::Renderer& renderer, const std::vector<render::ViewRequest>& views,
                         const render::FrameContent& content = {}) {
    MotionFrame out;
    const auto keep = [&](const render::CompletedFrame& f) {
        out.motion = f.motion;
        out.view_ids = f.view_ids;
    };
    renderer.render(views, keep, content);
    renderer.flush(keep);
    std::sort(out.motion.begin(), out.motion.end(),
              [](const auto& a, const auto& b) { return a.view < b.view; });
    return out;
}

const glm::vec4& at(const render::MotionImage& m, uint32_t x, uint32_t y) {
    return m.texels[size_t(y) * m.width + x];
}

// Texels with history, and the largest motion among them.
struct MotionStats {
    size_t known = 0;
    float max_length = 0.0f;
};

MotionStats stats(const render::MotionImage& m) {
    MotionStats s;
    for (const glm::vec4& t : m.texels) {
        if (t.z != 1.0f) continue;
        ++s.known;
        s.max_length = std::max(s.max_length, glm::length(glm::vec2(t)));
    }
    return s;
}

render::DynamicInstance box(glm::vec3 at, float size, uint32_t key) {
    render::DynamicInstance d;
    d.mesh = 0;
    d.world = glm::translate(glm::mat4(1.0f), at) * glm::scale(glm::mat4(1.0f), glm::vec3(size));
    d.key = key;
    d.cast_shadow = false;
    return d;
}

}  // namespace

TEST_CASE("motion vectors: a moving camera reprojects each pixel to where it was") {
    auto session = motionSession(1);
    auto& renderer = session->renderer();
    // Both cameras see the Box sample's +z face (z = 0.5); between the frames the camera
    // moves 0.3 m and turns.
    const render::Camera before = camera({0.3f, 0.2f, 3.0f}, {0.0f, 0.0f, 0.0f});
    const render::Camera after = camera({0.55f, 0.4f, 2.8f}, {0.08f, -0.05f, 0.0f});
    const MotionFrame first = renderMotion(renderer, {request(before, 5)});
    REQUIRE(first.motion.size() == 1);
    CHECK_MESSAGE(stats(first.motion[0]).known == 0, "a view id seen for the first time");
    const MotionFrame second = renderMotion(renderer, {request(after, 5)});
    REQUIRE(second.motion.size() == 1);
    const render::MotionImage& m = second.motion[0];
    REQUIRE(m.width == kW);
    CHECK(m.view_id == 5);
    const glm::mat4 vp_before = viewProj(before, kW, kH), vp_after = viewProj(after, kW, kH);
    const glm::mat4 view_before = render::viewMatrix(before);
    size_t checked = 0;
    float largest = 0.0f;
    for (uint32_t y = 2; y < kH; y += 6) {
        for (uint32_t x = 2; x < kW; x += 6) {
            const glm::vec3 p = hitPlaneZ(vp_after, x, y, 0.5f);
            if (std::abs(p.x) > 0.45f || std::abs(p.y) > 0.45f) continue;  // off the face
            const glm::vec4& t = at(m, x, y);
            const glm::vec2 expected =
                toPixel(vp_before, p, kW, kH) - glm::vec2(float(x) + 0.5f, float(y) + 0.5f);
            CAPTURE(x);
            CAPTURE(y);
            REQUIRE(t.z == 1.0f);
            CHECK(glm::length(glm::vec2(t) - expected) < 0.5f);
            const float depth = -(view_before * glm::vec4(p, 1.0f)).z;
            CHECK(std::abs(t.w - depth) < 0.01f * depth);
            largest = std::max(largest, glm::length(expected));
            ++checked;
        }
    }
    CHECK(checked > 60);
    CHECK_MESSAGE(largest > 8.0f, "the camera motion is too small to tell");
    CHECK_MESSAGE(at(m, 0, 0).z == 0.0f, "the sky has no surface and no motion");
    CHECK(session->device().validationMessageCount() == 0);
}

TEST_CASE("motion vectors: a moving object reprojects by its own motion, the rest stays") {
    auto session = motionSession(1);
    auto& renderer = session->renderer();
    const render::Camera still = camera({0.0f, 0.0f, 4.0f}, {0.0f, 0.0f, 0.0f});
    const glm::vec3 from{1.4f, 0.0f, 0.0f}, offset{0.15f, 0.08f, 0.0f};
    const float size = 0.6f;
    // The moving box (key 7), a box without a key, and in frame 2 a box with a new key.
    std::vector<render::DynamicInstance> frame1 = {box(from, size, 7),
                                                   box({-1.5f, 0.0f, 0.0f}, size, 0)};
    std::vector<render::DynamicInstance> frame2 = {box({-1.5f, 0.0f, 0.0f}, size, 0),
                                                   box(from + offset, size, 7),
                                                   box({0.0f, 1.0f, 0.0f}, 0.4f, 9)};
    render::FrameContent content;
    content.instances = frame1;
    renderMotion(renderer, {request(still, 1)}, content);
    content.instances = frame2;  // another order: history goes by key
    const MotionFrame second = renderMotion(renderer, {request(still, 1)}, content);
    REQUIRE(second.motion.size() == 1);
    const render::MotionImage& m = second.motion[0];
    const glm::mat4 vp = viewProj(still, kW, kH);
    size_t on_object = 0, background = 0, keyless = 0, fresh = 0;
    for (uint32_t y = 1; y < kH; y += 4) {
        for (uint32_t x = 1; x < kW; x += 4) {
            CAPTURE(x);
            CAPTURE(y);
            const glm::vec4& t = at(m, x, y);
            const glm::vec3 moved = hitPlaneZ(vp, x, y, 0.5f * size);  // its front face
            const glm::vec3 local = moved - (from + offset);
            if (std::abs(local.x) < 0.45f * size && std::abs(local.y) < 0.45f * size) {
                const glm::vec2 expected = toPixel(vp, moved - offset, kW, kH) -
                                           glm::vec2(float(x) + 0.5f, float(y) + 0.5f);
                REQUIRE(t.z == 1.0f);
                CHECK(glm::length(glm::vec2(t) - expected) < 0.5f);
                CHECK(glm::length(expected) > 4.0f);
                ++on_object;
            }
            const glm::vec3 still_face = hitPlaneZ(vp, x, y, 0.5f);  // the scene's box
            if (std::abs(still_face.x) < 0.45f && std::abs(still_face.y) < 0.45f) {
                REQUIRE(t.z == 1.0f);
                CHECK(glm::length(glm::vec2(t)) < 0.05f);
                ++background;
            }
            const glm::vec3 face = hitPlaneZ(vp, x, y, 0.5f * size);
            if (std::abs(face.x + 1.5f) < 0.45f * size && std::abs(face.y) < 0.45f * size) {
                CHECK_MESSAGE(t == glm::vec4(0.0f), "key 0: no history");
                ++keyless;
            }
            const glm::vec3 top = hitPlaneZ(vp, x, y, 0.2f);
            if (std::abs(top.x) < 0.18f && std::abs(top.y - 1.0f) < 0.18f) {
                CHECK_MESSAGE(t == glm::vec4(0.0f), "a key new this frame: no history");
                ++fresh;
            }
        }
    }
    CHECK(on_object > 20);
    CHECK(background > 50);
    CHECK(keyless > 20);
    CHECK(fresh > 5);
    CHECK(session->device().validationMessageCount() == 0);
}

TEST_CASE("motion vectors: views keep their own history by id when the list reorders") {
    auto session = motionSession(2);
    auto& renderer = session->renderer();
    const render::Camera a = camera({2.2f, 1.0f, 2.4f}, {0.0f, 0.0f, 0.0f});
    const render::Camera b = camera({-2.6f, 1.4f, 1.8f}, {0.1f, 0.0f, 0.0f});
    const MotionFrame first = renderMotion(renderer, {request(a, 10), request(b, 20)});
    CHECK(first.view_ids == std::vector<uint32_t>{10, 20});
    // Swapped places, cameras where they were: no motion anywhere. Indexed by place, each
    // would reproject through the other's camera.
    const MotionFrame swapped = renderMotion(renderer, {request(b, 20), request(a, 10)});
    CHECK(swapped.view_ids == std::vector<uint32_t>{20, 10});
    REQUIRE(swapped.motion.size() == 2);
    for (const render::MotionImage& m : swapped.motion) {
        CAPTURE(m.view_id);
        CHECK(m.view_id == (m.view == 0 ? 20u : 10u));
        const MotionStats s = stats(m);
        CHECK(s.known > 1000);
        CHECK(s.max_length < 0.05f);
    }
    // A new id, with a camera another id had: no history. b at half size: same id, same
    // aspect, so still no motion.
    const MotionFrame third =
        renderMotion(renderer, {request(b, 20, kW / 2, kH / 2), request(a, 30)});
    REQUIRE(third.motion.size() == 2);
    CHECK(third.motion[0].width == kW / 2);
    const MotionStats resized = stats(third.motion[0]);
    CHECK(resized.known > 250);
    CHECK(resized.max_length < 0.05f);
    CHECK_MESSAGE(stats(third.motion[1]).known == 0, "view id 30 was never drawn before");
    // Without the toggle every history is forgotten: the next motion frame starts afresh.
    renderer.setToggles({});
    const MotionFrame off = renderMotion(renderer, {request(b, 20)});
    CHECK_MESSAGE(off.motion.empty(), "no motion target without motion vectors");
    render::RenderToggles on;
    on.motion_vectors = true;
    renderer.setToggles(on);
    CHECK(stats(renderMotion(renderer, {request(b, 20)}).motion.at(0)).known == 0);
    CHECK(session->device().validationMessageCount() == 0);
}

TEST_CASE("motion history: ids drop after a while, duplicates and gaps have none") {
    render::MotionHistory h;
    const glm::mat4 one(1.0f), two(2.0f);
    h.beginFrame(0);
    CHECK_FALSE(h.view(3, one).known);
    CHECK_FALSE(h.view(3, two).known);  // the id twice in one frame
    CHECK_FALSE(h.view(render::kNoViewId, one).known);
    h.beginFrame(1);
    auto seen = h.view(3, two);
    CHECK(seen.known);
    CHECK(seen.previous_frame);
    CHECK(seen.view_proj == one);  // the first use of frame 0 was kept
    h.beginFrame(5);
    seen = h.view(3, one);
    CHECK(seen.known);
    CHECK_FALSE(seen.previous_frame);
    CHECK(seen.frame == 1);
    h.beginFrame(5 + render::MotionHistory::kViewHistoryFrames);
    CHECK(h.view(3, one).known);  // just within
    h.beginFrame(6 + 2 * render::MotionHistory::kViewHistoryFrames);
    CHECK(h.viewCount() == 0);
    CHECK_FALSE(h.view(3, one).known);

    const uint32_t keys1[] = {4, 8, 0, 6, 6};
    const glm::mat4 worlds1[] = {one, two, one, one, two};
    h.beginFrame(100);
    auto prev = h.instances(keys1, worlds1);
    REQUIRE(prev.size() == 5);
    for (const glm::mat4& p : prev) CHECK(p == glm::mat4(0.0f));  // nothing before
    const uint32_t keys2[] = {8, 6, 4, 0};
    const glm::mat4 worlds2[] = {one, one, two, two};
    h.beginFrame(101);
    prev = h.instances(keys2, worlds2);
    REQUIRE(prev.size() == 4);
    CHECK(prev[0] == two);              // key 8's matrix, whatever its place
    CHECK(prev[1] == glm::mat4(0.0f));  // key 6 was used twice
    CHECK(prev[2] == one);              // key 4
    CHECK(prev[3] == glm::mat4(0.0f));  // key 0
    h.beginFrame(103);                  // a frame went by without them
    prev = h.instances(keys2, worlds2);
    for (const glm::mat4& p : prev) CHECK(p == glm::mat4(0.0f));
}

TEST_CASE("motion keys: the game's instances have unique non-zero keys that persist") {
    game::GameConfig config;
    game::Simulation sim(config);
    sim.joinPlayer("a");
    sim.joinPlayer("b");
    const game::FrameDescription before = sim.describe(1.0f);
    for (int i = 0; i < 10; ++i) sim.tick();
    const game::FrameDescription after = sim.describe(0.5f);
    REQUIRE(before.instances.size() > 4);
    REQUIRE(after.instances.size() == before.instances.size());
    std::vector<uint32_t> keys;
    for (size_t i = 0; i < after.instances.size(); ++i) {
        CHECK(after.instances[i].key != 0);
        keys.push_back(after.instances[i].key);
    }
    std::sort(keys.begin(), keys.end());
    CHECK(std::adjacent_find(keys.begin(), keys.end()) == keys.end());
    // Nobody caught a firefly or started a round in 10 ticks: the same things, the same keys.
    for (size_t i = 0; i < after.instances.size(); ++i)
        CHECK(after.instances[i].key == before.instances[i].key);
}
