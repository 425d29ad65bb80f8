// HostSession: connections, the handshake, input authority, parking and the periodic
// work. The frame path (encode, slices, send) is in HostStreams.cpp.
#include "session/HostSession.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <tuple>
#include <utility>

#include "net/Utf8.h"
#include "session/HostLink.h"
#include "session/InputWire.h"
#include "session/Security.h"
#include "session/TierCalibration.h"

namespace lantern::session {

namespace {

net::RejoinToken randomToken() {
    static thread_local std::random_device device;
    net::RejoinToken t{};
    for (size_t i = 0; i < t.size(); i += 4) {
        const uint32_t r = device();
        for (size_t b = 0; b < 4; ++b) t[i + b] = uint8_t(r >> (8 * b));
    }
    return t;
}

// The largest size within the host's view limit with the asked aspect: clamping each side
// on its own would stretch a wide window's picture.
std::pair<uint16_t, uint16_t> fitView(uint32_t w, uint32_t h, uint32_t max_w, uint32_t max_h) {
    const double f = std::min({1.0, double(max_w) / double(w), double(max_h) / double(h)});
    return {
        uint16_t(std::clamp<uint32_t>(uint32_t(double(w) * f + 0.5), net::kMinViewSide, max_w)),
        uint16_t(std::clamp<uint32_t>(uint32_t(double(h) * f + 0.5), net::kMinViewSide, max_h))};
}

}  // namespace

HostSession::HostSession(GameHost& game, const HostSessionDesc& desc)
    : m_game(game), m_desc(desc), m_seats(desc.max_peers) {}

Result<std::unique_ptr<HostSession>> HostSession::create(GameHost& game,
                                                         const HostSessionDesc& desc) {
    std::unique_ptr<HostSession> s(new HostSession(game, desc));
    s->m_telemetry = game.telemetry();
    // Before listening: the calibration frames must not compete with streaming.
    TierInPlayDesc td;
    td.calibrate = desc.calibrate_tier;
    td.forced = desc.forced_tier;
    td.known = desc.calibration ? &*desc.calibration : nullptr;
    auto tier = TierInPlay::choose(game, td);
    if (!tier) return makeError(tier.error());
    s->m_tier.emplace(std::move(*tier));
    s->m_drop_log = std::make_unique<telemetry::DropLog>(s->m_telemetry);
    net::TransportConfig config;
    config.role = net::TransportRole::Server;
    config.host = desc.bind;
    config.port = desc.port;
    // Spare slots: "full" is the host's answer (Refuse Full), never ENet's silence.
    config.max_peers = desc.max_peers + net::kSpareSlots;
    net::NetQueueLimits limits;
    limits.max_receive_per_second = net::kHostMaxReceivePerSecond;
    s->m_net = std::make_unique<net::NetThread>(config, &telemetry::steadyMicros, limits,
                                                net::SecurityConfig{desc.pin, desc.session});
    std::string error;
    if (!s->m_net->start(error)) {
        return makeError("cannot listen on " + desc.bind + ":" + std::to_string(desc.port) + ": " +
                         error);
    }
    stream::EncoderPoolDesc pool;
    pool.workers = desc.encoder_workers;
    pool.max_parts = desc.encoder_max_parts;
    s->m_pool = std::make_unique<stream::EncoderPool>(pool);
    s->m_sender = std::thread([raw = s.get()] { raw->senderLoop(); });
    if (s->m_telemetry && desc.record_role) {
        s->m_telemetry->record("role", {{"to", "host"},
                                        {"port", uint64_t(s->port())},
                                        {"max_peers", uint64_t(desc.max_peers)},
                                        {"max_kbps", uint64_t(desc.max_kbps)},
                                        {"encoder_workers", uint64_t(s->m_pool->workers())},
                                        {"encoder_max_parts", uint64_t(desc.encoder_max_parts)},
                                        {"reason", desc.role_reason},
                                        {"term", uint64_t(desc.term)}});
    }
    // The tier decision of the calibration run (DESIGN §7, §8), also when the owner
    // writes the role record.
    if (s->m_telemetry) s->m_tier->record(*s->m_telemetry);
    if (desc.announce_security) announceSecurity("lantern host", !desc.pin.empty(), s->m_telemetry);
    return s;
}

HostSession::~HostSession() {
    {
        std::lock_guard lock(m_links_mutex);
        for (auto& l : m_links) {
            if (l->welcomed)
                send(l->peer, net::Channel::Control, net::Bye{net::ByeReason::HostShutdown});
        }
    }
    m_running = false;
    if (m_sender.joinable()) m_sender.join();
    m_pool.reset();
    m_net->stop();
    m_drop_log->flush();
    if (m_telemetry) m_game.flushTelemetry();
}

HostSession::Link* HostSession::linkOf(net::PeerId peer) {
    for (auto& l : m_links)
        if (l->peer == peer) return l.get();
    return nullptr;
}

void HostSession::send(net::PeerId peer, net::Channel channel, const net::Message& message) {
    std::vector<uint8_t> bytes = net::encode(message);
    if (!bytes.empty()) m_net->send(peer, channel, std::move(bytes));
}

void HostSession::drop(const char* stage, const char* reason, net::PeerId peer, uint64_t frame) {
    m_drop_log->add(stage, reason, peer, frame, telemetry::steadyMicros());
}

void HostSession::kick(net::PeerId peer, const std::string& reason, bool already_cut) {
    m_guard.closing(peer);
    const Link* link = linkOf(peer);
    const std::string address = link ? link->address : "?";
    if (!already_cut) {
        // Tell an honest but broken peer why; a stranger just loses the connection.
        if (link && link->welcomed) {
            send(peer, net::Channel::Control, net::Bye{net::ByeReason::Kicked});
        } else {
            send(peer, net::Channel::Control,
                 net::Refuse{
                     net::RefuseReason::BadHello, net::kProtocolVersion,
                     net::truncateUtf8("disconnected: " + reason, net::kMaxRefuseTextBytes)});
        }
        m_net->disconnect(peer);
    }
    std::fprintf(stderr, "lantern host: disconnected peer %u (%s): %s\n", peer, address.c_str(),
                 reason.c_str());
    if (m_telemetry) {
        m_telemetry->record("peer_kicked", {{"conn", uint64_t(peer)},
                                            {"address", address},
                                            {"welcomed", link && link->welcomed ? 1 : 0},
                                            {"reason", reason}});
    }
}

void HostSession::pump(uint64_t now_us) {
    for (net::NetEvent& e : m_net->drainEvents()) handle(e, now_us);
    // After the whole batch: a Hello queued behind its Connect counts.
    for (const net::Kick& k : m_guard.sweep(now_us)) kick(k.peer, k.reason, false);
    m_drop_log->tick(now_us);
    expireSeats(now_us);
    if (now_us - m_last_periodic_us >= 250'000) {
        m_last_periodic_us = now_us;
        periodic(now_us);
    }
    // Pumped at ~2 kHz while the host waits for its frame slot: rebuild only on change.
    if (m_views_dirty) rebuildViews();
}

void HostSession::handle(net::NetEvent& e, uint64_t now_us) {
    if (e.kind == net::NetEvent::Kind::Connect) {
        auto link = std::make_unique<Link>();
        link->peer = e.peer;
        link->address = e.address;
        link->quality = stream::kDefaultQuality;
        m_guard.connected(e.peer, e.address, now_us);
        std::lock_guard lock(m_links_mutex);
        m_links.push_back(std::move(link));
        if (m_telemetry)
            m_telemetry->record("peer_connected",
                                {{"conn", uint64_t(e.peer)}, {"address", e.address}});
        return;
    }
    if (e.kind == net::NetEvent::Kind::Disconnect) {
        m_guard.closed(e.peer);
        dropLink(e.peer, e.reason == net::DisconnectReason::Bye ? "bye" : "timeout", now_us);
        return;
    }
    if (e.kind == net::NetEvent::Kind::Flood) {
        kick(e.peer, "flood: " + e.detail, true);  // the net thread already cut it
        return;
    }
    if (e.kind == net::NetEvent::Kind::AuthFailed) {
        refusedAuth(e);
        return;
    }
    Link* link = linkOf(e.peer);
    if (link == nullptr) return;
    if (e.kind == net::NetEvent::Kind::Dropped) {  // failed to open: forged, replayed, plain
        drop("receive", net::dropReasonName(e.drop), e.peer, 0);
        if (link->drops.record(e.drop, e.receive_us)) {
            std::fprintf(stderr, "lantern host: peer %u (%s): dropped a packet: %s\n", e.peer,
                         link->address.c_str(), net::dropReasonName(e.drop));
        }
        if (auto k = m_guard.malformed(e.peer, e.receive_us)) kick(k->peer, k->reason, false);
        return;
    }
    if (m_guard.isClosing(e.peer)) {  // refused or kicked: nothing it says counts now
        drop("receive", "closing", e.peer, 0);
        return;
    }
    net::Decoded d =
        net::decode(e.bytes, net::Direction::PeerToHost, e.channel, link->drops, e.receive_us);
    if (!d.ok) {
        drop("receive", net::dropReasonName(d.reason), e.peer, 0);
        if (auto k = m_guard.malformed(e.peer, e.receive_us)) {
            kick(k->peer, k->reason, false);
            return;
        }
        if (link->drops.logged_once && link->drops.last_log_us == e.receive_us) {
            std::fprintf(stderr, "lantern host: peer %u (%s): dropped a packet: %s\n", e.peer,
                         link->address.c_str(), d.error.c_str());
        }
        if (d.reason == net::DropReason::BadVersion && d.type == net::MessageType::Hello) {
            net::Refuse r{net::RefuseReason::VersionMismatch, net::kProtocolVersion,
                          "peer speaks " + std::to_string(d.peer_version) + ", host speaks " +
                              std::to_string(net::kProtocolVersion)};
            send(e.peer, net::Channel::Control, r);
            m_net->disconnect(e.peer);
            m_guard.closing(e.peer);
        }
        return;
    }
    if (!link->welcomed && !net::allowedBeforeWelcome(d.type, net::Direction::PeerToHost)) {
        drop("receive", "before_welcome", e.peer, 0);
        return;
    }
    handleMessage(*link, d, e.receive_us);
}

// The net thread refused the connection's PIN handshake (and closes it): say who and why.
void HostSession::refusedAuth(const net::NetEvent& e) {
    m_guard.closing(e.peer);
    std::fprintf(stderr, "lantern host: refused peer %u (%s): %s\n", e.peer, e.address.c_str(),
                 e.detail.c_str());
    if (m_telemetry) {
        m_telemetry->record("peer_refused", {{"conn", uint64_t(e.peer)},
                                             {"address", e.address},
                                             {"refuse", "auth_failed"},
                                             {"reason", e.detail}});
    }
}

void HostSession::handleMessage(Link& link, net::Decoded& d, uint64_t receive_us) {
    const uint64_t now = telemetry::steadyMicros();
    if (auto* hello = std::get_if<net::Hello>(&d.message)) {
        admit(link, *hello, now);
    } else if (auto* input = std::get_if<net::Input>(&d.message)) {
        applyInput(link, *input);
    } else if (auto* resize = std::get_if<net::Resize>(&d.message)) {
        const auto& limits = m_game.session().renderer().desc();
        net::Resize fitted = *resize;
        std::tie(fitted.view_width, fitted.view_height) =
            fitView(resize->view_width, resize->view_height, limits.max_width, limits.max_height);
        m_seats.resize(link.peer, fitted);
        m_views_dirty = true;
    } else if (auto* ping = std::get_if<net::Ping>(&d.message)) {
        send(link.peer, net::Channel::Telemetry,
             net::Pong{ping->id, ping->t0_us, receive_us, std::max(receive_us, now)});
    } else if (auto* pong = std::get_if<net::Pong>(&d.message)) {
        if (!link.pings.match(*pong, receive_us)) {
            drop("receive", "unmatched_pong", link.peer, 0);  // not an answer to our Ping
        } else if (link.clock.addSample(pong->t0_us, pong->t1_us, pong->t2_us, receive_us)) {
            link.rtt_us = uint32_t(std::min<int64_t>(link.clock.best()->rtt_us, UINT32_MAX));
        }
    } else if (auto* summary = std::get_if<net::TelemetrySummary>(&d.message)) {
        link.summary = *summary;
        link.summaries += 1;
        recordSummary(m_telemetry, link);
    } else if (std::holds_alternative<net::Bye>(d.message)) {
        link.said_bye = true;  // the Disconnect event follows and parks the seat
    } else if (auto* handover = std::get_if<net::Handover>(&d.message)) {
        applyHandover(link, *handover, now);
    }
}

void HostSession::admit(Link& link, const net::Hello& hello, uint64_t now_us) {
    if (link.welcomed) {
        drop("receive", "second_hello", link.peer, 0);
        return;
    }
    net::Admission a = m_seats.admit(link.peer, hello);
    if (a.kind == net::Admission::Kind::NewSeat) {
        const std::string name =
            hello.name.empty() ? "peer" + std::to_string(link.peer) : hello.name;
        const net::RejoinToken token = randomToken();
        // All of a split-screen peer's players or none: named like local split-screen
        // ("name", "name 2", ...), one token for the connection.
        std::vector<game::PlayerId> made;
        for (uint8_t i = 0; i < hello.local_players; ++i) {
            const game::PlayerId player =
                m_game.addRemotePlayer(i == 0 ? name : name + " " + std::to_string(i + 1));
            if (player == game::kNoPlayer) break;
            made.push_back(player);
        }
        if (made.size() < hello.local_players) {
            for (game::PlayerId p : made) m_game.removeRemotePlayer(p);
            a.kind = net::Admission::Kind::Refused;
            a.refuse = {net::RefuseReason::Full, net::kProtocolVersion,
                        hello.local_players > 1
                            ? "the game has no room for " + std::to_string(hello.local_players) +
                                  " more players"
                            : "the game is full"};
        } else {
            for (uint8_t i = 0; i < made.size(); ++i) {
                net::Seat& seat = m_seats.addSeat(link.peer, hello, made[i], token, i);
                if (i > 0) seat.name = name + " " + std::to_string(i + 1);
            }
            a.seat = m_seats.seatOf(link.peer);
        }
    } else if (a.kind == net::Admission::Kind::Rejoined ||
               a.kind == net::Admission::Kind::TookOver) {
        for (net::Seat* seat : m_seats.seatsOf(link.peer))
            seat->input_base = m_game.simulation().lastAppliedSequence(seat->player_id);
    }
    if (a.kind == net::Admission::Kind::TookOver) {
        // The peer came back on a new connection before the old one timed out here: the
        // seat is the new one's; the old connection is closed without parking anything.
        std::printf("lantern host: peer %u took over player %u from its old connection %u\n",
                    link.peer, a.seat->player_id, a.previous);
        if (Link* old = linkOf(a.previous)) {
            std::lock_guard lock(m_links_mutex);
            old->welcomed = false;
        }
        m_net->disconnect(a.previous);
        m_guard.closing(a.previous);
    }
    if (a.kind == net::Admission::Kind::Refused) {
        std::fprintf(stderr, "lantern host: refused peer %u (%s): %s\n", link.peer,
                     link.address.c_str(), a.refuse.text.c_str());
        send(link.peer, net::Channel::Control, a.refuse);
        m_net->disconnect(link.peer);
        m_guard.closing(link.peer);
        return;
    }
    const auto& limits = m_game.session().renderer().desc();
    net::Welcome w;
    w.player_id = a.seat->player_id;
    w.rejoin_token = a.seat->token;
    w.tick_rate_hz = 60;
    w.view = a.seat->view;
    std::tie(w.view_width, w.view_height) =
        fitView(a.seat->view_width, a.seat->view_height, limits.max_width, limits.max_height);
    const std::vector<net::Seat*> mine = m_seats.seatsOf(link.peer);
    for (net::Seat* seat : mine) {
        seat->view_width = w.view_width;
        seat->view_height = w.view_height;
        if (seat != a.seat) w.more.push_back({seat->player_id, seat->view});
    }
    {
        std::lock_guard lock(m_links_mutex);
        link.welcomed = true;
        link.player = w.player_id;
        link.view = w.view;
        link.players.clear();
        link.views.clear();
        for (const net::Seat* seat : mine) {
            link.players.push_back(seat->player_id);
            link.views.push_back(seat->view);
        }
        link.view_submit_us.fill(0);
        link.machine_id = hello.machine_id;
        link.host_score = hello.host_score;
        link.tables_sent.fill(false);
    }
    link.adaptive =
        net::AdaptiveQuality(adaptiveConfig(m_desc.max_kbps, w.view_width, w.view_height));
    link.quality = link.adaptive.current().settings.quality;
    send(link.peer, net::Channel::Control, w);
    m_guard.admitted(link.peer);
    m_views_dirty = true;
    const bool rejoined = a.kind != net::Admission::Kind::NewSeat;
    std::printf("lantern host: %s %s (peer %u, %s) as player %u, view %u at %ux%u%s\n",
                rejoined ? "rejoined" : "joined", a.seat->name.c_str(), link.peer,
                link.address.c_str(), w.player_id, w.view, w.view_width, w.view_height,
                w.more.empty()
                    ? ""
                    : (" with " + std::to_string(w.more.size()) + " more local players").c_str());
    std::fflush(stdout);
    if (m_telemetry) {
        m_telemetry->record("peer_joined",
                            {{"conn", uint64_t(link.peer)},
                             {"player", uint64_t(w.player_id)},
                             {"view", uint64_t(w.view)},
                             {"name", a.seat->name},
                             {"local_players", uint64_t(mine.size())},
                             {"width", uint64_t(w.view_width)},
                             {"height", uint64_t(w.view_height)},
                             {"rejoined", rejoined ? 1 : 0},
                             {"took_over", a.kind == net::Admission::Kind::TookOver ? 1 : 0},
                             {"at_us", now_us}});
    }
    chooseStandby();
    // A joiner sees who plays, and a standby its tokens, at once rather than within 500 ms.
    m_last_roster_us = 0;
}

// Authority: the seat comes from the connection, never from the message: the message's
// local index only picks among that connection's own seats. An index it does not have
// (a forged or confused peer) is dropped and counted; it reaches no other player.
void HostSession::applyInput(Link& link, const net::Input& input) {
    net::Seat* seat = m_seats.seatOf(link.peer, input.local_index);
    if (seat == nullptr) {
        if (m_seats.seatOf(link.peer) != nullptr) {
            link.forged_inputs += 1;
            drop("receive", "bad_local_index", link.peer, 0);
        }
        return;
    }
    for (const auto& fresh : m_seats.freshInputs(*seat, input))
        m_game.submitRemoteInput(seat->player_id,
                                 fromWireSample(fresh.game_sequence, fresh.sample));
    link.inputs += 1;
}

void HostSession::dropLink(net::PeerId peer, const char* reason, uint64_t now_us) {
    std::unique_ptr<Link> gone;
    {
        std::lock_guard lock(m_links_mutex);
        auto it = std::find_if(m_links.begin(), m_links.end(),
                               [&](const auto& l) { return l->peer == peer; });
        if (it == m_links.end()) return;
        gone = std::move(*it);
        m_links.erase(it);
    }
    m_views_dirty = true;
    if (peer == m_standby_peer) chooseStandby();
    if (!m_seats.park(peer, now_us)) return;
    std::printf("lantern host: peer %u left (%s); player %u parked for 10 s\n", peer, reason,
                gone->player);
    std::fflush(stdout);
    if (m_telemetry) {
        m_telemetry->record(
            "player_parked",
            {{"conn", uint64_t(peer)}, {"player", uint64_t(gone->player)}, {"reason", reason}});
    }
}

void HostSession::expireSeats(uint64_t now_us) {
    for (const net::Seat& s : m_seats.expire(now_us)) {
        m_game.removeRemotePlayer(s.player_id);
        std::printf("lantern host: player %u (%s) removed: not back within 10 s\n", s.player_id,
                    s.name.c_str());
        std::fflush(stdout);
        if (m_telemetry)
            m_telemetry->record("player_removed",
                                {{"player", uint64_t(s.player_id)}, {"name", s.name}});
    }
}

void HostSession::periodic(uint64_t now_us) {
    if (now_us - m_last_roster_us >= 500'000) sendMigrationState(now_us);
    for (auto& l : m_links) {
        if (!l->welcomed) continue;
        send(l->peer, net::Channel::Telemetry, l->pings.issue(now_us));
        // 500 ms windows: at a software renderer's 5-15 fps a shorter one holds too few
        // frames to tell the link from the render loop's own swings.
        if (now_us - l->window_start_us >= 450'000 || l->window_start_us == 0) adapt(*l, now_us);
    }
}

// The tier policy sees every view at its full size and the streaming controller's smallest
// scale; each remote view is then drawn at the smaller of its link's and the policy's.
void HostSession::rebuildViews() {
    m_views_dirty = false;
    m_remote_views.clear();
    m_view_peers.clear();
    // The local views (a windowed host's players) are drawn at full size, but they are
    // part of the frame the budget covers.
    const GameHost::LocalViewSizes& local = m_game.localViewSizes();
    tier::Workload work;
    work.views = local.count;
    uint64_t sum_w = local.sum_width, sum_h = local.sum_height;
    for (auto& l : m_links) {
        if (!l->welcomed) continue;
        for (const net::Seat* seat : m_seats.seatsOf(l->peer)) {
            ++work.views;
            sum_w += seat->view_width;
            sum_h += seat->view_height;
            work.stream_scale = std::min(work.stream_scale, double(l->scale));
        }
    }
    if (work.views > 0) {
        work.width = uint32_t(sum_w / work.views);
        work.height = uint32_t(sum_h / work.views);
    }
    const float tier_scale = float(m_tier->update(m_game, work, m_telemetry));
    // Streaming from now on: on a CPU device the rasterizer yields to the encoder and the net
    // thread (vk/CpuDriverThreads.h). Not before: calibration and warm-up keep their cores.
    if (work.views > local.count) m_game.session().device().yieldCpuRendering();
    for (auto& l : m_links) {
        if (!l->welcomed) continue;
        const float scale = std::min(l->scale, tier_scale);
        const auto scaled = [&](uint16_t side) {
            return std::max(16u, uint32_t(float(side) * scale + 0.5f) & ~1u);
        };
        for (const net::Seat* seat : m_seats.seatsOf(l->peer)) {
            m_remote_views.push_back(
                {seat->player_id, scaled(seat->view_width), scaled(seat->view_height)});
            m_view_peers.push_back(l->peer);
        }
    }
}

void HostSession::setMaxKbps(uint32_t max_kbps) {
    m_desc.max_kbps = max_kbps;
    for (auto& l : m_links) l->adaptive.setMaxKbps(max_kbps);
    if (m_telemetry) m_telemetry->record("config", {{"max_kbps", uint64_t(max_kbps)}});
}

std::string HostSession::statusLine() const {
    std::string out;
    char line[160];
    for (const auto& l : m_links) {
        if (!l->welcomed) continue;
        std::snprintf(line, sizeof line, "[peer %u: q%d x%.2f %.0f fps cap, rtt %.1f ms] ", l->peer,
                      l->quality, double(l->scale), double(l->fps_cap), double(l->rtt_us) / 1000.0);
        out += line;
    }
    return out;
}

}  // namespace lantern::session
