#include "session/GameHost.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "render/SceneLighting.h"
#include "scene/SceneMerge.h"
#include "vk/Device.h"

namespace lantern::session {

namespace {

constexpr const char* kMeshNames[3] = {"avatar", "firefly", "lantern"};

render::Camera toCamera(const game::ViewCamera& c) {
    render::Camera camera;
    camera.eye = c.eye;
    camera.target = c.target;
    camera.yfov_degrees = c.vertical_fov_degrees;
    camera.znear = 0.05f;
    camera.zfar = 250.0f;
    return camera;
}

}  // namespace

Result<std::unique_ptr<GameHost>> GameHost::create(const GameHostDesc& desc) {
    std::unique_ptr<GameHost> host(new GameHost());
    RenderSessionDesc session;
    session.scene = desc.content_dir / "scene.gltf";
    session.props = desc.content_dir / "props.gltf";
    session.device = desc.device;
    session.renderer = desc.renderer;
    session.renderer.max_views =
        std::clamp(desc.local_players + desc.remote_views, 1u, uint32_t(LANTERN_MAX_VIEWS));
    session.renderer.max_width = desc.max_view_width;
    session.renderer.max_height = desc.max_view_height;
    auto created = RenderSession::create(session);
    if (!created) return makeError(created.error());
    host->m_session = std::move(created.value());
    if (desc.rt_primary) {
        render::Renderer& renderer = host->m_session->renderer();
        if (!renderer.rtPrimaryAvailable())
            return makeError(std::string("--primary rt: needs ray tracing and restir-di: ") +
                             (renderer.restirBlocker().empty() ? "no RT G-buffer pass"
                                                               : renderer.restirBlocker()));
        render::RenderToggles toggles = renderer.toggles();
        toggles.rt_primary = true;
        renderer.setToggles(toggles);
    }
    host->m_lens = desc.lens;
    for (size_t kind = 0; kind < 3; ++kind) {
        const int32_t mesh = findMesh(host->m_session->scene(), kMeshNames[kind]);
        if (mesh < 0) {
            return makeError(session.props.string() + ": meshes: no mesh named '" +
                             kMeshNames[kind] + "' (the game draws it every frame)");
        }
        host->m_meshes[kind] = static_cast<uint32_t>(mesh);
    }
    host->m_sink = desc.telemetry;
    if (!desc.telemetry && !desc.telemetry_dir.empty()) {
        telemetry::SinkDesc sink;
        sink.directory = desc.telemetry_dir;
        sink.peer_id = (uint64_t(getpid()) << 32) ^ uint64_t(telemetry::steadyMicros());
        sink.role = desc.role;
        auto created_sink = telemetry::TelemetrySink::create(sink);
        if (!created_sink) return makeError("--telemetry-dir: " + created_sink.error());
        host->m_telemetry = std::move(created_sink.value());
        host->m_sink = host->m_telemetry.get();
    }
    game::GameConfig config;
    config.seed = game::kDefaultArenaSeed;  // the arena content/ was generated from
    host->m_sim = game::Simulation(config);
    host->m_use_bots = desc.bots;
    host->m_bot_seed = desc.bot_seed;
    for (uint32_t i = 0; i < std::min(desc.local_players, 4u); ++i) {
        const bool named = i < desc.local_names.size() && !desc.local_names[i].empty();
        host->addLocalPlayer(named ? desc.local_names[i] : "P" + std::to_string(i + 1));
    }
    if (desc.warm_up) host->warmUp();
    // lavapipe compiles a pipeline at its first use (seconds for the arena): a warm host
    // has drawn a frame of each kind it will draw (local and read back) before it is used.
    // Every view is drawn the same way and read back, so one small view warms them all.
    if (desc.warmup_frames > 0) {
        const RemoteView remote{game::kNoPlayer, 64, 64};
        for (uint32_t i = 0; i < desc.warmup_frames; ++i)
            host->frame(0.0, {}, std::span<const RemoteView>(&remote, 1), nullptr, nullptr);
        host->m_session->renderer().flush(nullptr);
    }
    return host;
}

void GameHost::warmUp() {
    m_sim.describe(1.0f, m_description);
    buildContent({});
    render::FrameContent content;
    content.instances = m_instances;
    content.lights = m_lights;
    auto& renderer = m_session->renderer();
    m_warm_up_ms = renderer.warmUp(content);
    m_session->savePipelineCache();
    if (m_sink) {
        m_sink->record("warm_up", {{"ms", m_warm_up_ms},
                                   {"frames_in_flight", uint64_t(renderer.framesInFlight())}});
    }
}

game::PlayerId GameHost::addLocalPlayer(const std::string& name) {
    if (m_players.size() >= 4) return game::kNoPlayer;
    const game::PlayerId id = m_sim.joinPlayer(name);
    if (id == game::kNoPlayer) return id;
    m_players.push_back(id);
    if (m_use_bots) m_bots.emplace_back(m_bot_seed * 7919 + (m_players.size() - 1));
    return id;
}

game::Status GameHost::restoreSnapshot(std::span<const uint8_t> bytes) {
    game::Status s = m_sim.restoreSnapshot(bytes);
    if (!s) return s;
    m_players.clear();
    m_bots.clear();
    m_remote.clear();
    for (const game::Player& p : m_sim.state().players) m_remote.push_back(p.id);
    // Frames in flight show the old game: their owners no longer exist.
    for (FrameViews& v : m_frame_views) v.frame = ~uint64_t(0);
    return s;
}

void GameHost::setLocalPlayers(const std::vector<game::PlayerId>& players) {
    m_players.clear();
    m_bots.clear();
    for (game::PlayerId id : players) {
        if (m_players.size() >= 4 || m_sim.findPlayer(id) == nullptr) continue;
        m_players.push_back(id);
        if (m_use_bots) m_bots.emplace_back(m_bot_seed * 7919 + (m_players.size() - 1));
    }
    std::erase_if(m_remote, [&](game::PlayerId id) {
        return std::find(m_players.begin(), m_players.end(), id) != m_players.end();
    });
    for (const game::Player& p : m_sim.state().players) {
        const bool local = std::find(m_players.begin(), m_players.end(), p.id) != m_players.end();
        const bool remote = std::find(m_remote.begin(), m_remote.end(), p.id) != m_remote.end();
        if (!local && !remote) m_remote.push_back(p.id);
    }
}

void GameHost::submitInput(uint32_t local_player, const game::PlayerInput& input) {
    if (!m_bots.empty() || local_player >= m_players.size()) return;
    m_sim.submitInput(m_players[local_player], input);
}

void GameHost::runTicks(uint32_t ticks) {
    for (uint32_t t = 0; t < ticks; ++t) {
        for (size_t i = 0; i < m_bots.size(); ++i) {
            m_sim.submitInput(m_players[i], m_bots[i].next(game::sightFor(m_sim, m_players[i])));
        }
        m_sim.tick();
    }
}

game::PlayerId GameHost::addRemotePlayer(const std::string& name) {
    const game::PlayerId id = m_sim.joinPlayer(name);
    if (id != game::kNoPlayer) m_remote.push_back(id);
    return id;
}

bool GameHost::submitRemoteInput(game::PlayerId player, const game::PlayerInput& input) {
    if (std::find(m_remote.begin(), m_remote.end(), player) == m_remote.end()) return false;
    return m_sim.submitInput(player, input);
}

bool GameHost::removeRemotePlayer(game::PlayerId player) {
    auto it = std::find(m_remote.begin(), m_remote.end(), player);
    if (it == m_remote.end()) return false;
    m_remote.erase(it);
    return m_sim.leavePlayer(player);
}

const FrameViews* GameHost::viewsOf(uint64_t frame) const {
    const FrameViews& v = m_frame_views[frame % m_frame_views.size()];
    return v.frame == frame ? &v : nullptr;
}

void GameHost::buildContent(std::span<const RemoteView> remote) {
    m_instances.clear();
    // View v's player, local players first: a first-person player's own body and lantern
    // would fill their view.
    std::vector<game::PlayerId> owners(m_players.begin(), m_players.end());
    for (const RemoteView& r : remote) owners.push_back(r.player);
    uint32_t first_person_views = 0;
    for (size_t i = 0; i < owners.size(); ++i) {
        for (const auto& c : m_description.cameras) {
            if (c.player == owners[i] && c.first_person) first_person_views |= 1u << i;
        }
    }
    for (const auto& inst : m_description.instances) {
        uint32_t hidden = 0;
        for (size_t i = 0; i < owners.size(); ++i) {
            if (((first_person_views >> i) & 1u) != 0 && inst.owner == owners[i]) hidden |= 1u << i;
        }
        m_instances.push_back({m_meshes[static_cast<size_t>(inst.mesh)], inst.transform, inst.tint,
                               inst.mesh != game::MeshKind::Firefly, hidden, inst.key});
    }
    m_lights.clear();
    for (const auto& light : m_description.lights) {
        LightData point;
        point.type = LightType::Point;
        point.position = light.position;
        point.color = light.colour;
        point.intensity = light.intensity_cd;
        point.range = light.range;
        m_lights.push_back(render::toGpuLight(point));
    }
}

std::filesystem::path GameHost::telemetryPath() const {
    return m_sink ? m_sink->path() : std::filesystem::path();
}

void GameHost::prepareFrame(const render::FrameCallback& on_complete) {
    m_session->renderer().prepareNextFrame([&](const render::CompletedFrame& f) {
        recordCompleted(f);
        if (on_complete) on_complete(f);
    });
}

void GameHost::finish(const render::FrameCallback& on_complete) {
    m_session->renderer().flush([&](const render::CompletedFrame& f) {
        recordCompleted(f);
        if (on_complete) on_complete(f);
    });
    flushTelemetry();
}

void GameHost::flushTelemetry() {
    if (m_sink) m_sink->flush();
}

// Per view and frame, as DESIGN §8 asks of a host: GPU passes from timestamps.
void GameHost::recordCompleted(const render::CompletedFrame& f) {
    if (!m_sink || !f.timings.valid) return;
    const auto& t = f.timings;
    for (size_t v = 0; v < t.forward_ms.size(); ++v) {
        m_sink->record("host_view_frame", {{"frame", f.frame},
                                           {"view", uint64_t(v)},
                                           {"gpu_shadow_ms", t.shadow_ms},
                                           {"gpu_forward_ms", t.forward_ms[v]},
                                           {"gpu_tonemap_ms", t.tonemap_ms[v]},
                                           {"gpu_readback_ms", t.readback_ms[v]},
                                           {"gpu_frame_ms", t.gpu_total_ms},
                                           {"record_ms", t.cpu_record_ms}});
    }
}

void GameHost::frame(double real_seconds, std::span<const ViewRect> rects,
                     const render::PresentTarget* present,
                     const render::FrameCallback& on_complete) {
    frame(real_seconds, rects, {}, present, on_complete);
}

void GameHost::addRequest(game::PlayerId player, uint32_t width, uint32_t height, bool readback,
                          FrameViews& views) {
    const auto& limits = m_session->renderer().desc();
    const auto cam = std::find_if(m_description.cameras.begin(), m_description.cameras.end(),
                                  [&](const game::ViewCamera& c) { return c.player == player; });
    render::ViewRequest r;
    if (cam != m_description.cameras.end()) r.camera = toCamera(*cam);
    r.camera.lens = m_lens;
    r.width = std::clamp(width, 16u, limits.max_width);
    r.height = std::clamp(height, 16u, limits.max_height);
    r.readback = readback;
    r.view_id = player != game::kNoPlayer ? player : render::kNoViewId;  // stable: history key
    m_requests.push_back(r);
    views.owners.push_back({player, cam != m_description.cameras.end() ? cam->input_sequence : 0u});
    const auto hud = std::find_if(m_description.hud.begin(), m_description.hud.end(),
                                  [&](const game::HudLine& h) { return h.player == player; });
    m_hud.push_back(hud != m_description.hud.end() ? hud->text : std::string());
}

void GameHost::frame(double real_seconds, std::span<const ViewRect> rects,
                     std::span<const RemoteView> remote, const render::PresentTarget* present,
                     const render::FrameCallback& on_complete) {
    const auto sim_start = std::chrono::steady_clock::now();
    const uint32_t ticks = m_clock.advance(real_seconds);
    runTicks(ticks);
    m_time += real_seconds;
    const float alpha = remote.empty() ? std::clamp(m_clock.alpha(), 0.0f, 1.0f) : 1.0f;
    m_sim.describe(alpha, m_description);
    buildContent(remote);
    m_requests.clear();
    m_hud.clear();
    const uint64_t frame_id = m_session->renderer().nextFrame();
    FrameViews& views = m_frame_views[frame_id % m_frame_views.size()];
    views.frame = frame_id;
    views.tick = uint32_t(m_description.tick);
    views.owners.clear();
    for (size_t i = 0; i < m_players.size() && i < rects.size(); ++i)
        addRequest(m_players[i], rects[i].width, rects[i].height, true, views);
    views.local_views = uint32_t(m_requests.size());
    m_local_sizes = {};
    for (const render::ViewRequest& r : m_requests) {
        ++m_local_sizes.count;
        m_local_sizes.sum_width += r.width;
        m_local_sizes.sum_height += r.height;
    }
    for (const RemoteView& r : remote) addRequest(r.player, r.width, r.height, true, views);
    render::FrameContent content;
    content.present = present;
    content.instances = m_instances;
    content.lights = m_lights;
    content.time_seconds = static_cast<float>(m_time);
    content.hud = m_hud;
    const double sim_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sim_start)
            .count();
    m_session->renderer().render(
        m_requests,
        [&](const render::CompletedFrame& f) {
            recordCompleted(f);
            if (on_complete) on_complete(f);
        },
        content);
    if (m_sink) {
        m_sink->record("host_frame", {{"frame", frame_id},
                                      {"tick", m_description.tick},
                                      {"ticks_run", uint64_t(ticks)},
                                      {"sim_and_record_ms", sim_ms},
                                      {"views", uint64_t(m_requests.size())},
                                      {"remote_views", uint64_t(remote.size())},
                                      {"rt_frames", m_session->renderer().rtFramesRecorded()}});
    }
}

Image8 composeViews(const render::CompletedFrame& frame, std::span<const ViewRect> rects,
                    uint32_t width, uint32_t height) {
    Image8 out;
    out.width = width;
    out.height = height;
    out.rgba.assign(size_t(width) * height * 4, 0);
    for (size_t p = 3; p < out.rgba.size(); p += 4) out.rgba[p] = 255;
    for (const auto& view : frame.images) {
        if (view.view >= rects.size()) continue;
        const ViewRect& r = rects[view.view];
        const uint32_t w = std::min(view.width, r.width), h = std::min(view.height, r.height);
        for (uint32_t y = 0; y < h; ++y) {
            std::memcpy(&out.rgba[(size_t(r.y + int32_t(y)) * width + size_t(r.x)) * 4],
                        view.rgba + size_t(y) * view.width * 4, size_t(w) * 4);
        }
    }
    return out;
}

}  // namespace lantern::session
