// GameHost: one machine's game: the simulation, its local players and their views,
// drawn by the multi-view renderer in one frame. Contract: main thread only (it owns
// the simulation and drives the render thread's objects, which here is the same
// thread). Time is passed in: frame() advances the fixed 60 Hz clock by the real
// seconds given and renders with the interpolated state. Bots, when asked for, feed
// every local player from a seed, so a headless run is deterministic.
// Migration: a GameHost may be built ahead (a warm standby, on a helper thread that hands
// it over whole before the main thread uses it), then restoreSnapshot() replaces its game
// with the old host's and setLocalPlayers() says which of the restored players sit here.
// Telemetry: its own file (telemetry_dir), or a sink the caller owns (`telemetry`: one
// file per process across role changes).
#pragma once

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "game/BotInput.h"
#include "game/FixedClock.h"
#include "game/Simulation.h"
#include "image/Image.h"
#include "session/RenderSession.h"
#include "session/SplitLayout.h"
#include "telemetry/TelemetrySink.h"

namespace lantern::session {

struct GameHostDesc {
    uint32_t local_players = 1;      // 0: a dedicated host (thin peers only)
    uint32_t remote_views = 0;       // thin-peer players the renderer must have views for
    uint32_t max_view_width = 1280;  // per-view targets are allocated once at this size
    uint32_t max_view_height = 720;
    bool bots = false;
    uint64_t bot_seed = 1;
    std::filesystem::path content_dir;  // holds scene.gltf and props.gltf
    vk::DeviceDesc device;
    render::RendererDesc renderer;        // shading options (views and sizes are set from above)
    std::filesystem::path telemetry_dir;  // empty: no telemetry file (unless `telemetry`)
    telemetry::Role role = telemetry::Role::Local;
    telemetry::TelemetrySink* telemetry = nullptr;  // borrowed, outlives the host; wins
    std::vector<std::string> local_names;           // "P1", "P2"... where empty
    uint32_t warmup_frames = 0;                     // frames rendered (and thrown away) by create()
    // One throw-away frame at create, so no shown frame waits for shader compiles
    // (Renderer::warmUp). Off only where a test counts frames from the first one drawn.
    bool warm_up = true;
    // `--primary rt`: the ReSTIR tiers' G-buffer by camera rays (RenderToggles::rt_primary;
    // refused where the renderer cannot), and every view's lens (`--lens`; a fisheye is drawn
    // only at those tiers).
    bool rt_primary = false;
    render::Lens lens;
};

// A thin peer's player drawn this frame at the size the host streams it.
struct RemoteView {
    game::PlayerId player = game::kNoPlayer;
    uint32_t width = 0, height = 0;
};

// Who each view of a rendered frame belongs to, kept until that frame completes.
struct FrameViews {
    uint64_t frame = ~uint64_t(0);
    uint32_t tick = 0;
    uint32_t local_views = 0;  // views [0, local_views) are the local players'
    struct Owner {
        game::PlayerId player = game::kNoPlayer;
        uint32_t input_sequence = 0;  // the player's newest input the frame shows
    };
    std::vector<Owner> owners;  // per view index
};

class GameHost {
public:
    static Result<std::unique_ptr<GameHost>> create(const GameHostDesc& desc);

    // A local player's input (keyboard, controller); ignored while bots play.
    void submitInput(uint32_t local_player, const game::PlayerInput& input);
    // Advances the game by `real_seconds`, then records and submits one frame of every
    // local view at `rects` (one per local player), copied into `present` if given.
    void frame(double real_seconds, std::span<const ViewRect> rects,
               const render::PresentTarget* present, const render::FrameCallback& on_complete);
    // Same, plus one view per thin-peer player after the local ones. With remote views the
    // frame shows the latest tick (no interpolation), so a frame that says it includes
    // input s shows all of s (DESIGN §4: input-to-photon from the header's sequence).
    void frame(double real_seconds, std::span<const ViewRect> rects,
               std::span<const RemoteView> remote, const render::PresentTarget* present,
               const render::FrameCallback& on_complete);
    // Thin-peer players: join (kNoPlayer when the game is full), input, leave.
    game::PlayerId addRemotePlayer(const std::string& name);
    bool submitRemoteInput(game::PlayerId player, const game::PlayerInput& input);
    bool removeRemotePlayer(game::PlayerId player);
    // Migration: the old host's game replaces this one (refused: nothing changes). Every
    // restored player becomes remote until setLocalPlayers() claims some.
    game::Status restoreSnapshot(std::span<const uint8_t> bytes);
    // These players (already in the game) play on this machine, in this order; local
    // players not listed become remote. Bots follow them when bots play.
    void setLocalPlayers(const std::vector<game::PlayerId>& players);
    game::PlayerId addLocalPlayer(const std::string& name);
    const std::vector<game::PlayerId>& localPlayerIds() const { return m_players; }
    const std::vector<game::PlayerId>& remotePlayerIds() const { return m_remote; }
    // The owners of a frame's views while it is in flight or just completed.
    const FrameViews* viewsOf(uint64_t frame) const;
    telemetry::TelemetrySink* telemetry() { return m_sink; }
    // Points telemetry at another sink (the process's), e.g. after a warm-up built the host
    // without one; nullptr: none.
    void setTelemetry(telemetry::TelemetrySink* sink) { m_sink = sink; }

    RenderSession& session() { return *m_session; }
    game::Simulation& simulation() { return m_sim; }
    uint32_t localPlayers() const { return static_cast<uint32_t>(m_players.size()); }
    const game::FrameDescription& lastDescription() const { return m_description; }
    // Completes the frame whose slot the next frame() reuses (with one frame in flight:
    // the previous one). A loop calls it before it takes in input, so the input that
    // arrived while the device was busy makes the next frame, not the one after.
    void prepareFrame(const render::FrameCallback& on_complete);
    // Completes every frame in flight (recording their telemetry) and flushes the file.
    void finish(const render::FrameCallback& on_complete);
    // The telemetry file, empty when none is written.
    std::filesystem::path telemetryPath() const;
    void flushTelemetry();

    double warmUpMs() const { return m_warm_up_ms; }  // 0: no warm-up frame was drawn

    // The local views of the last frame (the tier policy's workload counts them too).
    struct LocalViewSizes {
        uint32_t count = 0;
        uint64_t sum_width = 0, sum_height = 0;
    };
    const LocalViewSizes& localViewSizes() const { return m_local_sizes; }

private:
    GameHost() = default;
    void warmUp();
    void runTicks(uint32_t ticks);
    void buildContent(std::span<const RemoteView> remote);
    void addRequest(game::PlayerId player, uint32_t width, uint32_t height, bool readback,
                    FrameViews& views);
    void recordCompleted(const render::CompletedFrame& frame);

    std::unique_ptr<RenderSession> m_session;
    std::unique_ptr<telemetry::TelemetrySink> m_telemetry;  // owned, if created here
    telemetry::TelemetrySink* m_sink = nullptr;             // the one written to
    bool m_use_bots = false;
    uint64_t m_bot_seed = 1;
    game::Simulation m_sim;
    game::FixedClock m_clock;
    std::vector<game::PlayerId> m_players;  // local
    std::vector<game::PlayerId> m_remote;
    std::array<FrameViews, 4> m_frame_views;  // ring by frame number
    std::vector<game::BotInput> m_bots;
    std::array<uint32_t, 3> m_meshes{};  // game::MeshKind → scene mesh
    double m_time = 0.0;
    double m_warm_up_ms = 0.0;
    LocalViewSizes m_local_sizes;
    render::Lens m_lens;  // every view's
    // Reused every frame.
    game::FrameDescription m_description;
    std::vector<render::ViewRequest> m_requests;
    std::vector<render::DynamicInstance> m_instances;
    std::vector<gpu::LightGpu> m_lights;
    std::vector<std::string> m_hud;
};

// The last frame's views composed into one split-screen picture (for --screenshot).
Image8 composeViews(const render::CompletedFrame& frame, std::span<const ViewRect> rects,
                    uint32_t width, uint32_t height);

}  // namespace lantern::session
