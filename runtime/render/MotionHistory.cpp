#include "render/MotionHistory.h"

#include <algorithm>

namespace lantern::render {

void MotionHistory::beginFrame(uint64_t frame) {
    m_frame = frame;
    std::erase_if(m_views,
                  [&](const ViewEntry& e) { return frame - e.frame > kViewHistoryFrames; });
}

MotionHistory::ViewHistory MotionHistory::view(uint32_t id, const glm::mat4& view_proj,
                                               const glm::mat4& view, const glm::vec4& lens) {
    ViewHistory h;
    if (id == kNoViewId) return h;
    auto it = std::find_if(m_views.begin(), m_views.end(),
                           [&](const ViewEntry& e) { return e.id == id; });
    if (it == m_views.end()) {
        m_views.push_back({id, m_frame, view_proj, view, lens});
        return h;
    }
    if (it->frame == m_frame) return h;  // the id twice in one frame
    h.known = true;
    h.previous_frame = it->frame + 1 == m_frame;
    h.view_proj = it->view_proj;
    h.view = it->view;
    h.lens = it->lens;
    h.frame = it->frame;
    it->frame = m_frame;
    it->view_proj = view_proj;
    it->view = view;
    it->lens = lens;
    return h;
}

std::span<const glm::mat4> MotionHistory::instances(std::span<const uint32_t> keys,
                                                    std::span<const glm::mat4> worlds) {
    const size_t n = std::min(keys.size(), worlds.size());
    m_previous.assign(n, glm::mat4(0.0f));
    m_now.clear();
    for (size_t i = 0; i < n; ++i) {
        if (keys[i] != 0) m_now.push_back({keys[i], uint32_t(i), worlds[i]});
    }
    const auto by_key = [](const KeyedWorld& a, const KeyedWorld& b) { return a.key < b.key; };
    std::sort(m_now.begin(), m_now.end(), by_key);
    const auto twice = [&](size_t i) {
        return (i > 0 && m_now[i - 1].key == m_now[i].key) ||
               (i + 1 < m_now.size() && m_now[i + 1].key == m_now[i].key);
    };
    const bool last_is_previous = m_last_frame_valid && m_last_frame + 1 == m_frame;
    for (size_t i = 0; i < m_now.size() && last_is_previous; ++i) {
        if (twice(i)) continue;
        const auto it = std::lower_bound(m_last.begin(), m_last.end(), m_now[i], by_key);
        if (it != m_last.end() && it->key == m_now[i].key) m_previous[m_now[i].index] = it->world;
    }
    // A key used twice this frame stays out of the next frame's history too.
    m_last.clear();
    for (size_t i = 0; i < m_now.size(); ++i) {
        if (!twice(i)) m_last.push_back(m_now[i]);
    }
    m_last_frame = m_frame;
    m_last_frame_valid = true;
    return m_previous;
}

void MotionHistory::reset() {
    m_last_frame_valid = false;
    m_views.clear();
    m_last.clear();
    m_now.clear();
}

}  // namespace lantern::render
