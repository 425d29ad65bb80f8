#include <SDL.h>

#include <chrono>
#include <cstdio>

#include "app/WindowedPlay.h"
#include "vk/Device.h"

namespace lantern::app {

Result<std::unique_ptr<WindowedPlay>> WindowedPlay::create(const PlayOptions& o) {
    std::unique_ptr<WindowedPlay> play(new WindowedPlay(o));
    auto window = platform::Window::create({"Lantern", o.size.width, o.size.height});
    if (!window) return makeError(window.error());
    play->m_window = std::move(window.value());
    GameHostDesc desc = o.host;
    desc.device.instance_extensions = play->m_window->vulkanInstanceExtensions();
    platform::Window* win = play->m_window.get();
    desc.device.create_surface = [win](VkInstance instance) {
        return win->createSurface(instance);
    };
    auto host = GameHost::create(desc);
    if (!host) return makeError(host.error());
    play->m_host = std::move(host.value());
    auto& device = play->m_host->session().device();
    play->m_swapchain = std::make_unique<vk::Swapchain>(
        device, vk::SwapchainDesc{o.size.width, o.size.height, true});
    for (auto& s : play->m_acquired) s = vk::createSemaphore(device.handle());
    return play;
}

WindowedPlay::~WindowedPlay() {
    if (!m_host) return;
    const VkDevice device = m_host->session().device().handle();
    vkDeviceWaitIdle(device);
    for (VkSemaphore s : m_acquired) {
        if (s != VK_NULL_HANDLE) vkDestroySemaphore(device, s, nullptr);
    }
    m_swapchain.reset();
}

void WindowedPlay::pollEvents() {
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
        if (e.type == SDL_QUIT) m_running = false;
        if (e.type == SDL_WINDOWEVENT && e.window.windowID == m_window->id()) {
            if (e.window.event == SDL_WINDOWEVENT_CLOSE) m_running = false;
            if (e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED ||
                e.window.event == SDL_WINDOWEVENT_RESTORED) {
                m_resized = true;
            }
        }
        if (e.type == SDL_KEYDOWN && e.key.keysym.scancode == SDL_SCANCODE_ESCAPE)
            m_running = false;
        m_router.handle(e);
    }
}

bool WindowedPlay::step(double dt) {
    auto keep = [this](const render::CompletedFrame& f) {
        keepFrame(m_last, f, m_storage);
        if (m_session) m_session->onFrameComplete(f);
    };
    uint32_t w = 0, h = 0;
    m_window->drawableSize(&w, &h);
    const VkExtent2D have = m_swapchain->extent();
    if (m_resized || w != have.width || h != have.height) {
        m_swapchain->recreate(w, h);
        m_resized = false;
    }
    if (!m_swapchain->usable()) return false;
    auto& renderer = m_host->session().renderer();
    // Frees this slot's acquire semaphore; the peers' input that came in while the device
    // was busy is taken in after it, so it makes this frame.
    m_host->prepareFrame(keep);
    if (m_session) m_session->pump(telemetry::steadyMicros());
    const VkSemaphore semaphore = m_acquired[renderer.nextSlot()];
    uint32_t index = 0;
    if (m_swapchain->acquire(semaphore, &index) != vk::AcquireResult::Ready) {
        m_resized = true;
        return false;
    }
    const VkExtent2D extent = m_swapchain->extent();
    const auto rects = splitLayout(m_host->localPlayers(), extent.width, extent.height);
    render::PresentTarget target;
    target.image = m_swapchain->image(index);
    target.extent = extent;
    target.acquired = semaphore;
    target.done = m_swapchain->renderDone(index);
    for (size_t i = 0; i < rects.size(); ++i) {
        target.rects[i] = {{rects[i].x, rects[i].y}, {rects[i].width, rects[i].height}};
    }
    m_router.update(float(dt));
    for (uint32_t p = 0; p < m_host->localPlayers(); ++p) {
        m_host->submitInput(p, toPlayerInput(m_router.take(p)));
    }
    m_host->frame(dt, rects, m_session ? m_session->remoteViews() : std::span<const RemoteView>(),
                  &target, keep);
    if (!m_swapchain->present(index, target.done)) m_resized = true;
    return true;
}

void WindowedPlay::finish() {
    m_host->finish([this](const render::CompletedFrame& f) {
        keepFrame(m_last, f, m_storage);
        if (m_session) m_session->onFrameComplete(f);
    });
    if (!m_host->telemetryPath().empty()) {
        std::printf("telemetry: %s\n", m_host->telemetryPath().c_str());
    }
}

int playWindowed(const PlayOptions& o) {
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_GAMECONTROLLER) != 0) {
        std::fprintf(stderr, "lantern play: SDL cannot start video (%s); use --headless\n",
                     SDL_GetError());
        return 1;
    }
    int rc = 0;
    {
        auto play = WindowedPlay::create(o);
        if (!play) {
            std::fprintf(stderr, "lantern play: %s\n", play.error().c_str());
            SDL_Quit();
            return 1;
        }
        if (o.host.local_players == 1) SDL_SetRelativeMouseMode(SDL_TRUE);
        auto previous = std::chrono::steady_clock::now();
        uint32_t drawn = 0;
        while ((*play)->running() && (o.frames == 0 || drawn < o.frames)) {
            (*play)->pollEvents();
            const auto now = std::chrono::steady_clock::now();
            const double dt = std::chrono::duration<double>(now - previous).count();
            previous = now;
            if ((*play)->step(dt))
                ++drawn;
            else
                SDL_Delay(16);  // minimised: no busy loop
        }
        (*play)->finish();
        std::printf("lantern play: %u frames in a window, %u local players\n", drawn,
                    o.host.local_players);
        const VkExtent2D extent = (*play)->swapchain().extent();
        const auto rects = splitLayout(o.host.local_players, extent.width, extent.height);
        if (!o.screenshot.empty()) {
            PlayOptions shot = o;
            shot.size = {extent.width, extent.height};
            rc = writeScreenshot(shot, (*play)->lastFrame(), rects);
        }
        if ((*play)->host().session().device().validationErrorCount() > 0) rc = 3;
    }
    SDL_Quit();
    return rc;
}

}  // namespace lantern::app
