// FrameQueries: the timestamp slots of one frame's query pool, shared by recording
// (RendererRecord.cpp) and reading back (RendererFrame.cpp). Renderer-internal.
#pragma once

#include <cstdint>

namespace lantern::render {

inline constexpr uint32_t kShadowBegin = 0;
inline constexpr uint32_t kShadowEnd = 1;

// Per view, after the two shadow slots.
enum ViewQuery : uint32_t {
    kViewBegin = 0,
    kViewGbufferDone,  // between the G-buffer pass and the lighting pass
    kViewEnd,
    kTonemapBegin,
    kTonemapEnd,
    kReadbackBegin,
    kReadbackEnd,
    kQueriesPerView,
};

inline uint32_t viewQuery(uint32_t view, uint32_t k) {
    return 2 + view * kQueriesPerView + k;
}

}  // namespace lantern::render
