// Cpace: the PIN's password-authenticated key exchange (PROTOCOL.md, "Session security"),
// CPace (draft-irtf-cfrg-cpace) over ristretto255, built from libsodium's primitives.
//
// Both sides hash the PIN with the session name, the protocol version and both random
// connection nonces to a group element G (the generator), each sends y * G for a fresh
// random scalar y, and each computes K = y_mine * (y_theirs * G). K, and every key
// derived from it, needs a secret scalar: a listener who records the whole exchange can
// compute G for any PIN, but every PIN's G explains the recorded shares equally well
// (each share is some multiple of every generator), so nothing can be checked offline.
// A wrong PIN gives the two sides different K; the key confirmation tags (keyed by K)
// then differ, which costs an active guesser one online attempt per connection.
//
// Contract: pure functions and value types (no I/O, no clock, no threads beyond
// libsodium's own thread-safe randomness); any thread. Secrets live in the returned
// arrays; callers wipe them with wipe() when done.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "net/Messages.h"

namespace lantern::net {

using CpacePoint = std::array<uint8_t, 32>;   // a ristretto255 element, encoded
using CpaceScalar = std::array<uint8_t, 32>;  // a scalar mod the group order
using SessionKey = std::array<uint8_t, 32>;

// sodium_init, once per process; false only if libsodium cannot start (no randomness).
bool cryptoReady();

// Everything the generator is bound to. The session name is the host's (AuthReply).
struct CpaceContext {
    std::string pin;
    std::string session;
    uint16_t version = kProtocolVersion;
    AuthNonce client_nonce{};
    AuthNonce host_nonce{};
};

// G = ristretto255_from_hash(SHA-512(lv(DSI) lv(PIN) lv(zero pad) lv(CI) lv(sid))), with
// DSI "CPaceRistretto255", CI "lantern" + version + session, sid the two nonces.
CpacePoint cpaceGenerator(const CpaceContext& context);

struct CpaceShare {
    CpaceScalar secret{};  // y, random, never 0
    CpacePoint share{};    // y * G, sent
};
CpaceShare cpaceShare(const CpacePoint& generator);

// Keys of one connection: one AEAD key per direction and one confirmation key per side.
struct SessionKeys {
    SessionKey client_to_host{};
    SessionKey host_to_client{};
    SessionKey client_confirm{};
    SessionKey host_confirm{};
    bool operator==(const SessionKeys&) const = default;
};

// K = mine * theirs; ISK = SHA-512(lv("CPaceRistretto255_ISK") lv(sid) lv(K) lv(client
// share) lv(host share)); each key = BLAKE2b-256 keyed by ISK over its label. nullopt if
// `theirs` is not a valid element or K is the identity (a share chosen to force a known K).
std::optional<SessionKeys> cpaceKeys(const CpaceScalar& mine, const CpacePoint& theirs,
                                     const CpaceContext& context, const CpacePoint& client_share,
                                     const CpacePoint& host_share);

// Key confirmation: BLAKE2b-256 keyed by that side's confirmation key over the label and
// both shares. Only a holder of K can compute it.
AuthTag confirmTag(const SessionKey& key, bool from_client, const CpacePoint& client_share,
                   const CpacePoint& host_share);
bool tagsEqual(const AuthTag& a, const AuthTag& b);  // constant time

void wipe(std::array<uint8_t, 32>& secret);  // a scalar or a key
void wipe(SessionKeys& keys);

// Random bytes from libsodium (for nonces).
void randomBytes(uint8_t* out, size_t size);

}  // namespace lantern::net
