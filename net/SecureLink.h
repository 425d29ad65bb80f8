// SecureLink: one connection's security (PROTOCOL.md, "Session security"), the state
// machine the net thread runs for each ENet peer: an open link (no PIN: messages pass
// as they are), or the CPace handshake (net/Cpace.h) and then every packet sealed
// (net/SecureChannel.h).
//
//   client                                   host
//    |-- AuthStart(client nonce) -------------->|
//    |<-- AuthReply(host nonce, session, Y_h) --|  G = hash(PIN, session, version, nonces)
//    |-- AuthFinish(Y_c, client tag) ---------->|  both: K, keys; host checks the tag
//    |<-- AuthConfirm(host tag) ----------------|  or Refuse(AuthFailed, "wrong PIN")
//    |== sealed: Hello, Welcome, ... ==========|
//
// Mismatches are refused with a reason for both sides: a peer without a PIN (its first
// message is a plain Hello) at a host with one, a peer with a PIN at an open host (its
// AuthStart), a wrong PIN (the tag), another session's name, a broken message.
//
// Contract: pure (no I/O, no clock); randomness from libsodium. Owned by one thread (the
// net thread). Secrets are wiped when the link is destroyed.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "net/Cpace.h"
#include "net/SecureChannel.h"

namespace lantern::net {

struct SecurityConfig {
    std::string pin;  // empty: an open session (no handshake, nothing sealed)
    // Host: its session name, sent in AuthReply and bound into the generator. Client: the
    // session it expects ("" takes the host's: `lantern join`).
    std::string session;
};

// What one received packet led to.
struct LinkStep {
    bool deliver = false;            // `plaintext` is a message for the owner
    std::vector<uint8_t> plaintext;  // (decoded by Wire.h as usual)
    std::vector<uint8_t> reply;      // a plain handshake packet (or Refuse) to send on control
    bool established = false;        // the handshake just completed: sealed from now on
    // Non-empty: the handshake failed; the owner closes the connection (after `reply`, the
    // host's Refuse). `failure` is this side's words, naming the reason.
    std::string failure;
    bool wrong_guess = false;            // the failure may be a PIN guess: the host rate-limits it
    DropReason drop = DropReason::None;  // dropped and counted (Forged, Replayed, ...)
};

class SecureLink {
public:
    enum class State : uint8_t { Open, Handshake, Established, Failed };

    static SecureLink host(const SecurityConfig& config);
    static SecureLink client(const SecurityConfig& config);
    SecureLink(SecureLink&&) noexcept;
    SecureLink& operator=(SecureLink&&) noexcept;
    ~SecureLink();

    // Client with a PIN: the AuthStart to send on connect; empty otherwise.
    std::vector<uint8_t> start();
    LinkStep receive(Channel channel, std::span<const uint8_t> bytes);
    // The packet to send for `plaintext`: itself when open, sealed when established;
    // nullopt during (or after a failed) handshake: nothing unsealed leaves a PIN link.
    std::optional<std::vector<uint8_t>> seal(Channel channel, std::span<const uint8_t> plaintext);

    State state() const;
    bool secured() const;  // a PIN link (whatever its state)
    // A Refuse(AuthFailed, text) to send in the clear (the host's refusals).
    static std::vector<uint8_t> refusal(const std::string& text);

private:
    struct Impl;
    explicit SecureLink(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m;
};

const char* linkStateName(SecureLink::State state);

// A PIN is 4 to 12 ASCII digits. Empty when `pin` is one; else why not, without echoing it
// ("4 to 12 digits, got 3 characters", "only digits 0-9, character 2 is not one").
inline constexpr size_t kMinPinDigits = 4;
inline constexpr size_t kMaxPinDigits = 12;
std::string pinProblem(const std::string& pin);

}  // namespace lantern::net
