// PeerWindow: the thin peer's screen (DESIGN §4): an SDL2 window with an SDL renderer
// and one streaming texture the decoded frame is uploaded into, scaled to the window,
// plus the F3 overlay text. No Vulkan anywhere: a thin peer must run on a machine
// without a Vulkan driver or loader, so this uses SDL's own 2D renderer (software when
// headless: SDL's dummy video driver, which needs no display).
// Contract: main thread only (SDL video is a main-thread API). Owns the window, the
// renderer and the textures; create() initialises SDL's video, events and game controller
// subsystems and the destructor quits them, so at most one PeerWindow exists at a time.
#pragma once

#include <SDL2/SDL.h>

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/Result.h"
#include "platform/InputRouter.h"

namespace lantern::platform {

struct PeerWindowDesc {
    std::string title = "Lantern";
    uint32_t width = 640;  // the window's size, which the peer asks the host to render
    uint32_t height = 360;
    bool headless = false;  // SDL's dummy video driver and the software renderer
};

struct PeerWindowEvents {
    bool quit = false;             // window closed, Escape, or SDL_QUIT (Ctrl-C)
    bool resized = false;          // new output size in width/height
    bool overlay_toggled = false;  // F3
    uint32_t width = 0, height = 0;
};

class PeerWindow {
public:
    static Result<std::unique_ptr<PeerWindow>> create(const PeerWindowDesc& desc);
    ~PeerWindow();
    PeerWindow(const PeerWindow&) = delete;
    PeerWindow& operator=(const PeerWindow&) = delete;

    // Drains SDL's queue: window and key events here, every event to `input`.
    PeerWindowEvents pollEvents(InputRouter& input);
    // Copies a frame (RGBA8, rows `pitch` bytes apart) into the streaming texture, which
    // is recreated when the frame's size changes (the host's adaptive scale).
    Result<void> upload(const uint8_t* rgba, uint32_t width, uint32_t height, size_t pitch);
    // Draws the texture over the whole window, the overlay lines on top when shown, and
    // presents. With capture on, what was drawn is also read back (what the player saw,
    // overlay included) for --screenshot.
    void present(std::span<const std::string> overlay);
    void setCapture(bool on) { m_capture = on; }
    // The last captured picture (RGBA8, width*4 bytes a row); empty before the first.
    const std::vector<uint8_t>& captured(uint32_t& width, uint32_t& height) const {
        width = m_capture_w;
        height = m_capture_h;
        return m_captured;
    }
    bool overlayShown() const { return m_overlay; }
    void setOverlay(bool shown) { m_overlay = shown; }
    uint32_t width() const { return m_width; }
    uint32_t height() const { return m_height; }
    const char* rendererName() const { return m_renderer_name.c_str(); }
    const char* videoDriver() const;

private:
    PeerWindow() = default;
    void drawOverlay(std::span<const std::string> lines);

    SDL_Window* m_window = nullptr;
    SDL_Renderer* m_renderer = nullptr;
    SDL_Texture* m_frame = nullptr;
    SDL_Texture* m_text = nullptr;
    uint32_t m_frame_w = 0, m_frame_h = 0;
    uint32_t m_width = 0, m_height = 0;
    bool m_overlay = false;
    std::string m_renderer_name;
    std::vector<uint8_t> m_text_pixels;
    bool m_capture = false;
    std::vector<uint8_t> m_captured;
    uint32_t m_capture_w = 0, m_capture_h = 0;
};

}  // namespace lantern::platform
