// The windowed `lantern play` loop: SDL events → input router → simulation; views →
// swapchain in the split-screen layout. Resizing recreates the swapchain, a
// minimised window renders nothing until restored, closing ends the loop cleanly.
#include <SDL.h>

#include <chrono>
#include <cstdio>

#include "app/Play.h"
#include "platform/Window.h"
#include "vk/Device.h"
#include "vk/Swapchain.h"

namespace lantern::app {

namespace {

struct WindowedLoop {
    const PlayOptions& options;
    GameHost& host;
    platform::Window& window;
    vk::Swapchain& swapchain;
    platform::InputRouter router;
    std::array<VkSemaphore, render::kFramesInFlight> acquired{};
    bool running = true;
    bool resized = false;

    void pollEvents() {
        SDL_Event e;
        while (SDL_PollEvent(&e)) {
            if (e.type == SDL_QUIT) running = false;
            if (e.type == SDL_WINDOWEVENT && e.window.windowID == window.id()) {
                if (e.window.event == SDL_WINDOWEVENT_CLOSE) running = false;
                if (e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED ||
                    e.window.event == SDL_WINDOWEVENT_RESTORED) {
                    resized = true;
                }
            }
            if (e.type == SDL_KEYDOWN && e.key.keysym.scancode == SDL_SCANCODE_ESCAPE)
                running = false;
            router.handle(e);
        }
    }

    // Returns false when nothing was drawn (minimised).
    bool drawFrame(double dt, const render::FrameCallback& keep) {
        uint32_t w = 0, h = 0;
        window.drawableSize(&w, &h);
        if (resized || (swapchain.usable() &&
                        (w != swapchain.extent().width || h != swapchain.extent().height))) {
            swapchain.recreate(w, h);
            resized = false;
        }
        if (!swapchain.usable()) return false;
        auto& renderer = host.session().renderer();
        renderer.prepareNextFrame(keep);  // frees this slot's acquire semaphore
        const VkSemaphore semaphore = acquired[renderer.nextSlot()];
        uint32_t index = 0;
        if (swapchain.acquire(semaphore, &index) != vk::AcquireResult::Ready) {
            resized = true;
            return false;
        }
        const VkExtent2D extent = swapchain.extent();
        const auto rects = splitLayout(host.localPlayers(), extent.width, extent.height);
        render::PresentTarget target;
        target.image = swapchain.image(index);
        target.extent = extent;
        target.acquired = semaphore;
        target.done = swapchain.renderDone(index);
        for (size_t i = 0; i < rects.size(); ++i) {
            target.rects[i] = {{rects[i].x, rects[i].y}, {rects[i].width, rects[i].height}};
        }
        router.update(float(dt));
        for (uint32_t p = 0; p < host.localPlayers(); ++p)
            host.submitInput(p, toPlayerInput(router.take(p)));
        host.frame(dt, rects, &target, keep);
        if (!swapchain.present(index, target.done)) resized = true;
        return true;
    }
};

}  // namespace

int playWindowed(const PlayOptions& o) {
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_GAMECONTROLLER) != 0) {
        std::fprintf(stderr, "lantern play: SDL cannot start video (%s); use --headless\n",
                     SDL_GetError());
        return 1;
    }
    int rc = 0;
    {
        auto window = platform::Window::create({"Lantern", o.size.width, o.size.height});
        if (!window) {
            std::fprintf(stderr, "lantern play: %s\n", window.error().c_str());
            SDL_Quit();
            return 1;
        }
        GameHostDesc desc = o.host;
        desc.device.instance_extensions = (*window)->vulkanInstanceExtensions();
        platform::Window* win = window->get();
        desc.device.create_surface = [win](VkInstance instance) {
            return win->createSurface(instance);
        };
        auto host = GameHost::create(desc);
        if (!host) {
            std::fprintf(stderr, "lantern play: %s\n", host.error().c_str());
            SDL_Quit();
            return 1;
        }
        auto& device = (*host)->session().device();
        vk::Swapchain swapchain(device, {o.size.width, o.size.height, true});
        WindowedLoop loop{o, **host, **window, swapchain,
                          platform::InputRouter(o.host.local_players)};
        for (auto& s : loop.acquired) s = vk::createSemaphore(device.handle());
        if (o.host.local_players == 1) SDL_SetRelativeMouseMode(SDL_TRUE);
        render::CompletedFrame last;
        std::vector<std::vector<uint8_t>> storage;
        auto keep = [&](const render::CompletedFrame& f) { keepFrame(last, f, storage); };
        auto previous = std::chrono::steady_clock::now();
        uint32_t drawn = 0;
        while (loop.running && (o.frames == 0 || drawn < o.frames)) {
            loop.pollEvents();
            const auto now = std::chrono::steady_clock::now();
            const double dt = std::chrono::duration<double>(now - previous).count();
            previous = now;
            if (loop.drawFrame(dt, keep))
                ++drawn;
            else
                SDL_Delay(16);  // minimised: no busy loop
        }
        (*host)->session().renderer().flush(keep);
        vkDeviceWaitIdle(device.handle());
        for (auto s : loop.acquired) vkDestroySemaphore(device.handle(), s, nullptr);
        std::printf("lantern play: %u frames in a window, %u local players\n", drawn,
                    o.host.local_players);
        const auto rects = splitLayout(o.host.local_players, o.size.width, o.size.height);
        rc = writeScreenshot(o, last, rects);
        if (device.validationErrorCount() > 0) rc = 3;
    }
    SDL_Quit();
    return rc;
}

}  // namespace lantern::app
