#include "platform/PeerWindow.h"

#include <algorithm>
#include <cstring>

#include "image/BitmapFont.h"

namespace lantern::platform {

namespace {

constexpr int kOverlayScale = 2;
constexpr uint32_t kOverlayColour = 0xFFFF80FFu;  // 0xRRGGBBAA: light yellow

std::string sdlError(const char* what) {
    return std::string(what) + ": " + SDL_GetError();
}

}  // namespace

Result<std::unique_ptr<PeerWindow>> PeerWindow::create(const PeerWindowDesc& desc) {
    if (desc.headless) {
        SDL_SetHint(SDL_HINT_VIDEODRIVER, "dummy");
        SDL_SetHint(SDL_HINT_RENDER_DRIVER, "software");
    }
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_InitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS | SDL_INIT_GAMECONTROLLER) != 0)
        return makeError(sdlError("SDL cannot start video (try --headless)"));
    std::unique_ptr<PeerWindow> w(new PeerWindow());
    w->m_window = SDL_CreateWindow(desc.title.c_str(), SDL_WINDOWPOS_CENTERED,
                                   SDL_WINDOWPOS_CENTERED, int(desc.width), int(desc.height),
                                   SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI);
    if (w->m_window == nullptr) return makeError(sdlError("SDL_CreateWindow"));
    // No SDL_RENDERER_PRESENTVSYNC: a late frame must not wait another refresh.
    w->m_renderer = SDL_CreateRenderer(w->m_window, -1, 0);
    if (w->m_renderer == nullptr)
        w->m_renderer = SDL_CreateRenderer(w->m_window, -1, SDL_RENDERER_SOFTWARE);
    if (w->m_renderer == nullptr) return makeError(sdlError("SDL_CreateRenderer"));
    SDL_RendererInfo info{};
    SDL_GetRendererInfo(w->m_renderer, &info);
    w->m_renderer_name = info.name ? info.name : "?";
    int ow = 0, oh = 0;
    SDL_GetRendererOutputSize(w->m_renderer, &ow, &oh);
    w->m_width = uint32_t(std::max(ow, 1));
    w->m_height = uint32_t(std::max(oh, 1));
    return w;
}

PeerWindow::~PeerWindow() {
    if (m_text) SDL_DestroyTexture(m_text);
    if (m_frame) SDL_DestroyTexture(m_frame);
    if (m_renderer) SDL_DestroyRenderer(m_renderer);
    if (m_window) SDL_DestroyWindow(m_window);
    SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_EVENTS | SDL_INIT_GAMECONTROLLER);
}

const char* PeerWindow::videoDriver() const {
    const char* d = SDL_GetCurrentVideoDriver();
    return d ? d : "?";
}

PeerWindowEvents PeerWindow::pollEvents(InputRouter& input) {
    PeerWindowEvents out;
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
        if (e.type == SDL_QUIT) out.quit = true;
        if (e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_CLOSE) out.quit = true;
        if (e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED) {
            int ow = 0, oh = 0;
            SDL_GetRendererOutputSize(m_renderer, &ow, &oh);
            if (ow > 0 && oh > 0 && (uint32_t(ow) != m_width || uint32_t(oh) != m_height)) {
                m_width = uint32_t(ow);
                m_height = uint32_t(oh);
                out.resized = true;
            }
        }
        if (e.type == SDL_KEYDOWN && e.key.repeat == 0) {
            if (e.key.keysym.scancode == SDL_SCANCODE_ESCAPE) out.quit = true;
            if (e.key.keysym.scancode == SDL_SCANCODE_F3) {
                m_overlay = !m_overlay;
                out.overlay_toggled = true;
            }
        }
        input.handle(e);
    }
    out.width = m_width;
    out.height = m_height;
    return out;
}

Result<void> PeerWindow::upload(const uint8_t* rgba, uint32_t width, uint32_t height,
                                size_t pitch) {
    if (m_frame == nullptr || width != m_frame_w || height != m_frame_h) {
        if (m_frame) SDL_DestroyTexture(m_frame);
        // RGBA32 names the byte order R, G, B, A on every endianness.
        m_frame = SDL_CreateTexture(m_renderer, SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STREAMING,
                                    int(width), int(height));
        if (m_frame == nullptr) return makeError(sdlError("SDL_CreateTexture"));
        m_frame_w = width;
        m_frame_h = height;
    }
    if (SDL_UpdateTexture(m_frame, nullptr, rgba, int(pitch)) != 0)
        return makeError(sdlError("SDL_UpdateTexture"));
    return {};
}

void PeerWindow::drawOverlay(std::span<const std::string> lines) {
    // Twice the font's size where it fits; a small window gets the 1:1 font.
    const int scale = m_width >= 640 ? kOverlayScale : 1;
    int w = 0;
    for (const auto& l : lines) w = std::max(w, textWidth(l, scale));
    const int line_h = kGlyphHeight * scale;
    const uint32_t tw = uint32_t(w + 8), th = uint32_t(int(lines.size()) * line_h + 8);
    m_text_pixels.assign(size_t(tw) * th * 4, 0);
    for (size_t p = 3; p < m_text_pixels.size(); p += 4) m_text_pixels[p] = 160;  // backdrop
    for (size_t i = 0; i < lines.size(); ++i)
        drawText(m_text_pixels.data(), tw, th, 4, 4 + int(i) * line_h, lines[i], kOverlayColour,
                 scale);
    if (m_text) SDL_DestroyTexture(m_text);
    m_text = SDL_CreateTexture(m_renderer, SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STATIC,
                               int(tw), int(th));
    if (m_text == nullptr) return;
    SDL_SetTextureBlendMode(m_text, SDL_BLENDMODE_BLEND);
    SDL_UpdateTexture(m_text, nullptr, m_text_pixels.data(), int(tw) * 4);
    const SDL_Rect dst{8, 8, int(tw), int(th)};
    SDL_RenderCopy(m_renderer, m_text, nullptr, &dst);
}

void PeerWindow::present(std::span<const std::string> overlay) {
    SDL_SetRenderDrawColor(m_renderer, 0, 0, 0, 255);
    SDL_RenderClear(m_renderer);
    if (m_frame) SDL_RenderCopy(m_renderer, m_frame, nullptr, nullptr);
    if (m_overlay && !overlay.empty()) drawOverlay(overlay);
    if (m_capture) {
        // Before SDL_RenderPresent: afterwards the back buffer's content is undefined.
        m_captured.resize(size_t(m_width) * m_height * 4);
        if (SDL_RenderReadPixels(m_renderer, nullptr, SDL_PIXELFORMAT_RGBA32, m_captured.data(),
                                 int(m_width) * 4) == 0) {
            m_capture_w = m_width;
            m_capture_h = m_height;
        }
    }
    SDL_RenderPresent(m_renderer);
}

}  // namespace lantern::platform
