// MotionHistory: what the renderer remembers of earlier frames so that motion vectors
// point at where a surface was in the previous frame of the same view: per stable view
// id the last camera (view-projection) and the frame it was drawn in, per dynamic
// instance key last frame's world matrix.
// Contract: owned by the Renderer, render thread only; plain CPU data, no Vulkan. Frames
// come in increasing order; reset() forgets everything (warm-up restarts the frame
// numbers, and a frame drawn without motion vectors breaks every history). Keyed by the
// caller's ids, never by a view's index in this frame's list, so views that come, go or
// swap places never read each other's history. The vectors are reused: once grown,
// nothing is allocated per frame.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace lantern::render {

// A ViewRequest::view_id that has no history (and leaves none).
inline constexpr uint32_t kNoViewId = 0xffffffffu;

class MotionHistory {
public:
    // A view id not drawn for this many frames loses its history (the camera it
    // remembers is too old to reproject from).
    static constexpr uint64_t kViewHistoryFrames = 60;

    struct ViewHistory {
        bool known = false;           // the id was drawn before, within kViewHistoryFrames
        bool previous_frame = false;  // ... in the frame just before this one
        glm::mat4 view_proj{1.0f};    // its camera then (known only)
        glm::mat4 view{1.0f};         // ... its world-to-view matrix
        glm::vec4 lens{0.0f};         // ... and lens (gpu::LensGpu's four words as given)
        uint64_t frame = 0;           // the frame it was drawn in (known only)
    };

    // Starts `frame`: forgets views not drawn for kViewHistoryFrames frames.
    void beginFrame(uint64_t frame);
    // The history of `id` before this frame, and records this frame's camera for it. An id
    // seen twice in one frame (a caller's mistake) gets no history the second time and
    // leaves the first one's camera; kNoViewId never has any.
    // `view` and `lens` ride along (a fisheye reprojects through them).
    ViewHistory view(uint32_t id, const glm::mat4& view_proj,
                     const glm::mat4& view = glm::mat4(1.0f),
                     const glm::vec4& lens = glm::vec4(0.0f));

    // This frame's dynamic instances in the caller's order (key 0: no history). Returns,
    // per instance, last frame's world matrix, or the zero matrix where there is none:
    // key 0, a key new this frame, a key used twice this frame, or no frame just before
    // this one. Records this frame's matrices for the next frame.
    std::span<const glm::mat4> instances(std::span<const uint32_t> keys,
                                         std::span<const glm::mat4> worlds);

    void reset();
    size_t viewCount() const { return m_views.size(); }
    size_t instanceCount() const { return m_last.size(); }

private:
    struct ViewEntry {
        uint32_t id = 0;
        uint64_t frame = 0;
        glm::mat4 view_proj{1.0f};
        glm::mat4 view{1.0f};
        glm::vec4 lens{0.0f};
    };
    struct KeyedWorld {
        uint32_t key = 0;
        uint32_t index = 0;  // position in the frame's instance list
        glm::mat4 world{1.0f};
    };
    uint64_t m_frame = 0;
    std::vector<ViewEntry> m_views;
    // Instance history is one frame deep: m_last holds frame m_last_frame's matrices, of
    // use only to the frame right after it.
    uint64_t m_last_frame = 0;
    bool m_last_frame_valid = false;
    std::vector<KeyedWorld> m_last, m_now;  // sorted by key
    std::vector<glm::mat4> m_previous;      // what instances() returns
};

}  // namespace lantern::render
