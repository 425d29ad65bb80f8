// CPace over ristretto255 from libsodium (see Cpace.h and PROTOCOL.md "Session security").
#include "net/Cpace.h"

#include <sodium.h>

#include <mutex>
#include <string_view>
#include <vector>

namespace lantern::net {
namespace {

constexpr std::string_view kDsi = "CPaceRistretto255";
constexpr std::string_view kIskDsi = "CPaceRistretto255_ISK";
constexpr size_t kHashBlockBytes = 128;  // SHA-512's input block: CPace's s_in_bytes

// CPace's prepend_len: the length as LEB128, then the bytes.
void appendLv(std::vector<uint8_t>& out, const uint8_t* data, size_t size) {
    size_t n = size;
    do {
        uint8_t b = uint8_t(n & 0x7F);
        n >>= 7;
        if (n != 0) b |= 0x80;
        out.push_back(b);
    } while (n != 0);
    out.insert(out.end(), data, data + size);
}
void appendLv(std::vector<uint8_t>& out, std::string_view s) {
    appendLv(out, reinterpret_cast<const uint8_t*>(s.data()), s.size());
}
template <size_t N>
void appendLv(std::vector<uint8_t>& out, const std::array<uint8_t, N>& a) {
    appendLv(out, a.data(), N);
}
size_t lvSize(size_t size) {
    size_t prefix = 1;
    for (size_t n = size >> 7; n != 0; n >>= 7) ++prefix;
    return prefix + size;
}

std::array<uint8_t, 64> sha512(const std::vector<uint8_t>& bytes) {
    std::array<uint8_t, 64> out{};
    crypto_hash_sha512(out.data(), bytes.data(), bytes.size());
    return out;
}

// The session id: both nonces, the client's first.
std::vector<uint8_t> sessionId(const CpaceContext& c) {
    std::vector<uint8_t> sid(c.client_nonce.begin(), c.client_nonce.end());
    sid.insert(sid.end(), c.host_nonce.begin(), c.host_nonce.end());
    return sid;
}

// The channel identifier: what else both sides must agree on.
std::string channelId(const CpaceContext& c) {
    std::string ci = "lantern";
    ci.push_back(char(c.version & 0xFF));
    ci.push_back(char(c.version >> 8));
    ci += c.session;
    return ci;
}

SessionKey deriveKey(const std::array<uint8_t, 64>& isk, std::string_view label) {
    SessionKey key{};
    crypto_generichash(key.data(), key.size(), reinterpret_cast<const uint8_t*>(label.data()),
                       label.size(), isk.data(), isk.size());
    return key;
}

}  // namespace

bool cryptoReady() {
    static std::once_flag once;
    static bool ok = false;
    std::call_once(once, [] { ok = sodium_init() >= 0; });
    return ok;
}

CpacePoint cpaceGenerator(const CpaceContext& context) {
    std::vector<uint8_t> in;
    appendLv(in, kDsi);
    appendLv(in, context.pin);
    // Zero padding so that the PIN ends in the first hash block (CPace's generator_string).
    const size_t used = lvSize(kDsi.size()) + lvSize(context.pin.size()) + 1;
    const std::vector<uint8_t> zpad(used < kHashBlockBytes ? kHashBlockBytes - used : 0, 0);
    appendLv(in, zpad.data(), zpad.size());
    appendLv(in, channelId(context));
    const std::vector<uint8_t> sid = sessionId(context);
    appendLv(in, sid.data(), sid.size());
    std::array<uint8_t, 64> hash = sha512(in);
    sodium_memzero(in.data(), in.size());  // it holds the PIN
    CpacePoint g{};
    crypto_core_ristretto255_from_hash(g.data(), hash.data());
    sodium_memzero(hash.data(), hash.size());
    return g;
}

CpaceShare cpaceShare(const CpacePoint& generator) {
    cryptoReady();
    CpaceShare s;
    // scalar_random never returns 0; scalarmult fails only for an identity result, which a
    // hashed generator is not (retry anyway rather than send the identity).
    do {
        crypto_core_ristretto255_scalar_random(s.secret.data());
    } while (crypto_scalarmult_ristretto255(s.share.data(), s.secret.data(), generator.data()) !=
             0);
    return s;
}

std::optional<SessionKeys> cpaceKeys(const CpaceScalar& mine, const CpacePoint& theirs,
                                     const CpaceContext& context, const CpacePoint& client_share,
                                     const CpacePoint& host_share) {
    if (crypto_core_ristretto255_is_valid_point(theirs.data()) != 1) return std::nullopt;
    std::array<uint8_t, 32> k{};
    // Fails (non-zero) when the product is the identity.
    if (crypto_scalarmult_ristretto255(k.data(), mine.data(), theirs.data()) != 0)
        return std::nullopt;
    std::vector<uint8_t> in;
    appendLv(in, kIskDsi);
    const std::vector<uint8_t> sid = sessionId(context);
    appendLv(in, sid.data(), sid.size());
    appendLv(in, k);
    appendLv(in, client_share);
    appendLv(in, host_share);
    std::array<uint8_t, 64> isk = sha512(in);
    sodium_memzero(in.data(), in.size());
    sodium_memzero(k.data(), k.size());
    SessionKeys keys;
    keys.client_to_host = deriveKey(isk, "lantern aead client->host");
    keys.host_to_client = deriveKey(isk, "lantern aead host->client");
    keys.client_confirm = deriveKey(isk, "lantern confirm client");
    keys.host_confirm = deriveKey(isk, "lantern confirm host");
    sodium_memzero(isk.data(), isk.size());
    return keys;
}

AuthTag confirmTag(const SessionKey& key, bool from_client, const CpacePoint& client_share,
                   const CpacePoint& host_share) {
    std::vector<uint8_t> in;
    appendLv(in, std::string_view(from_client ? "client confirms" : "host confirms"));
    appendLv(in, client_share);
    appendLv(in, host_share);
    AuthTag tag{};
    crypto_generichash(tag.data(), tag.size(), in.data(), in.size(), key.data(), key.size());
    return tag;
}

bool tagsEqual(const AuthTag& a, const AuthTag& b) {
    return sodium_memcmp(a.data(), b.data(), a.size()) == 0;
}

void wipe(std::array<uint8_t, 32>& secret) {
    sodium_memzero(secret.data(), secret.size());
}

void wipe(SessionKeys& keys) {
    wipe(keys.client_to_host);
    wipe(keys.host_to_client);
    wipe(keys.client_confirm);
    wipe(keys.host_confirm);
}

void randomBytes(uint8_t* out, size_t size) {
    cryptoReady();
    randombytes_buf(out, size);
}

}  // namespace lantern::net
