// WindowedPlay: `lantern play` in a window: SDL events → input router → simulation;
// every local view → the swapchain in the split-screen layout. Resizing recreates the
// swapchain, a minimised window draws nothing until restored, and closing the window
// (or Escape) ends the loop. Contract: main thread only; SDL video and game
// controller subsystems must be initialised before create() and quit after the
// object is gone.
#pragma once

#include <array>
#include <memory>

#include "platform/Window.h"
#include "session/HostSession.h"
#include "session/Play.h"
#include "vk/Swapchain.h"

namespace lantern::session {

class WindowedPlay {
public:
    static Result<std::unique_ptr<WindowedPlay>> create(const PlayOptions& options);
    ~WindowedPlay();

    void pollEvents();
    // One frame of `dt` seconds. False when nothing was drawn (minimised, resizing).
    bool step(double dt);
    bool running() const { return m_running; }
    void finish();  // waits for the frames in flight; the last one is kept

    platform::Window& window() { return *m_window; }
    GameHost& host() { return *m_host; }
    const vk::Swapchain& swapchain() const { return *m_swapchain; }
    const render::CompletedFrame& lastFrame() const { return m_last; }
    // `lantern host` in a window: thin peers' views are drawn and streamed alongside the
    // local players'. The session must be reset before this object.
    void setSession(HostSession* session) { m_session = session; }

private:
    WindowedPlay(const PlayOptions& options)
        : m_options(options), m_router(options.host.local_players) {}

    PlayOptions m_options;
    HostSession* m_session = nullptr;
    std::unique_ptr<platform::Window> m_window;
    std::unique_ptr<GameHost> m_host;
    std::unique_ptr<vk::Swapchain> m_swapchain;
    platform::InputRouter m_router;
    std::array<VkSemaphore, render::kFramesInFlight> m_acquired{};
    bool m_running = true;
    bool m_resized = false;
    render::CompletedFrame m_last;
    std::vector<std::vector<uint8_t>> m_storage;
};

}  // namespace lantern::session
