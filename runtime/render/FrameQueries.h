// FrameQueries: the timestamp slots of one frame's query pool, shared by recording
// (RendererRecord.cpp) and reading back (RendererFrame.cpp). Renderer-internal.
#pragma once

#include <cstdint>

namespace lantern::render {

inline constexpr uint32_t kShadowBegin = 0;
inline constexpr uint32_t kShadowEnd = 1;
inline constexpr uint32_t kTlasBegin = 2;  // rt-shadows' TLAS build (back to back without it)
inline constexpr uint32_t kTlasEnd = 3;
inline constexpr uint32_t kClustersBegin = 4;  // the compute light-cluster build (back to
inline constexpr uint32_t kClustersEnd = 5;    // back when the CPU built them)
inline constexpr uint32_t kFrameQueries = 6;

// Per view, after the frame's slots. Every slot is written every frame (a tier that
// skips a pass writes its two stamps back to back), so reading them never waits.
enum ViewQuery : uint32_t {
    kViewBegin = 0,
    kViewGbufferDone,        // between the G-buffer pass and the shadow rays
    kViewRtDone,             // after the rt-shadows mask pass
    kViewRestirInitialDone,  // after restir-di's initial (RIS + temporal) pass
    kViewRestirDone,         // after restir-di's passes
    kViewRestirGiDone,       // after restir-gi's passes, before the lighting pass
    kViewEnd,
    kTonemapBegin,
    kTonemapEnd,
    kReadbackBegin,
    kReadbackEnd,
    kQueriesPerView,
};

inline uint32_t viewQuery(uint32_t view, uint32_t k) {
    return kFrameQueries + view * kQueriesPerView + k;
}

}  // namespace lantern::render
