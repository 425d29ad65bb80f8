// Window: one SDL2 window that Vulkan presents to. Contract: main thread only (SDL);
// SDL's video subsystem must be initialised before and quit after its lifetime. The
// Vulkan surface it makes is owned by vk::Device (destroyed with the instance).
#pragma once

#include <SDL.h>
#include <vulkan/vulkan.h>

#include <memory>
#include <string>
#include <vector>

#include "core/Result.h"

namespace lantern::platform {

struct WindowDesc {
    std::string title = "Lantern";
    uint32_t width = 1280;
    uint32_t height = 720;
};

class Window {
public:
    static Result<std::unique_ptr<Window>> create(const WindowDesc& desc);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    SDL_Window* handle() const { return m_window; }
    uint32_t id() const { return SDL_GetWindowID(m_window); }
    // The instance extensions SDL needs for this window's surface.
    std::vector<std::string> vulkanInstanceExtensions() const;
    VkSurfaceKHR createSurface(VkInstance instance) const;
    // Pixels, not screen units (they differ on high-DPI displays); 0x0 when minimised.
    void drawableSize(uint32_t* width, uint32_t* height) const;
    bool minimised() const;

private:
    explicit Window(SDL_Window* window) : m_window(window) {}
    SDL_Window* m_window = nullptr;
};

}  // namespace lantern::platform
