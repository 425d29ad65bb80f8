#include "platform/Window.h"

#include <SDL_vulkan.h>

namespace lantern::platform {

Result<std::unique_ptr<Window>> Window::create(const WindowDesc& desc) {
    SDL_Window* window = SDL_CreateWindow(desc.title.c_str(), SDL_WINDOWPOS_CENTERED,
                                          SDL_WINDOWPOS_CENTERED, int(desc.width), int(desc.height),
                                          SDL_WINDOW_VULKAN | SDL_WINDOW_RESIZABLE);
    if (window == nullptr) {
        return makeError(std::string("cannot open a Vulkan window (") + SDL_GetError() +
                         "); without a display, run with --headless");
    }
    return std::unique_ptr<Window>(new Window(window));
}

Window::~Window() {
    if (m_window != nullptr) SDL_DestroyWindow(m_window);
}

std::vector<std::string> Window::vulkanInstanceExtensions() const {
    unsigned count = 0;
    SDL_Vulkan_GetInstanceExtensions(m_window, &count, nullptr);
    std::vector<const char*> names(count);
    SDL_Vulkan_GetInstanceExtensions(m_window, &count, names.data());
    return {names.begin(), names.end()};
}

VkSurfaceKHR Window::createSurface(VkInstance instance) const {
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    if (!SDL_Vulkan_CreateSurface(m_window, instance, &surface)) return VK_NULL_HANDLE;
    return surface;
}

void Window::drawableSize(uint32_t* width, uint32_t* height) const {
    int w = 0, h = 0;
    SDL_Vulkan_GetDrawableSize(m_window, &w, &h);
    *width = minimised() ? 0 : uint32_t(w);
    *height = minimised() ? 0 : uint32_t(h);
}

bool Window::minimised() const {
    return (SDL_GetWindowFlags(m_window) & SDL_WINDOW_MINIMIZED) != 0;
}

}  // namespace lantern::platform
