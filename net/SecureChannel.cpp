// AEAD framing and the replay window (see SecureChannel.h).
#include "net/SecureChannel.h"

#include <sodium.h>

namespace lantern::net {
namespace {

using Nonce = std::array<uint8_t, crypto_aead_chacha20poly1305_IETF_NPUBBYTES>;
static_assert(crypto_aead_chacha20poly1305_IETF_ABYTES == kSealTagBytes);
static_assert(crypto_aead_chacha20poly1305_IETF_KEYBYTES == sizeof(SessionKey));

// channel u8 | direction u8 | 0 0 | counter u64 LE: unique per key, and a packet moved to
// another channel or direction fails its tag.
Nonce nonceOf(Channel channel, SealDirection direction, uint64_t counter) {
    Nonce n{};
    n[0] = uint8_t(channel);
    n[1] = uint8_t(direction);
    for (int i = 0; i < 8; ++i) n[4 + i] = uint8_t(counter >> (8 * i));
    return n;
}

}  // namespace

ReplayWindow::Verdict ReplayWindow::check(uint64_t counter) const {
    if (counter == 0) return Verdict::TooOld;  // never sent
    if (counter > m_top) return Verdict::Fresh;
    if (m_top - counter >= kBits) return Verdict::TooOld;
    return bit(counter) ? Verdict::Duplicate : Verdict::Fresh;
}

void ReplayWindow::accept(uint64_t counter) {
    if (counter > m_top) {
        // Slide: the slots of the counters skipped over are free again.
        if (counter - m_top >= kBits) {
            m_bits.fill(0);
        } else {
            for (uint64_t c = m_top + 1; c <= counter; ++c)
                m_bits[(c % kBits) / 64] &= ~(uint64_t(1) << (c % 64));
        }
        m_top = counter;
    }
    m_bits[(counter % kBits) / 64] |= uint64_t(1) << (counter % 64);
}

std::vector<uint8_t> PacketSealer::seal(Channel channel, std::span<const uint8_t> plaintext) {
    const uint64_t counter = m_next[size_t(channel)]++;
    std::vector<uint8_t> out(kSealCounterBytes + plaintext.size() + kSealTagBytes);
    for (size_t i = 0; i < kSealCounterBytes; ++i) out[i] = uint8_t(counter >> (8 * i));
    const Nonce nonce = nonceOf(channel, m_direction, counter);
    unsigned long long written = 0;
    crypto_aead_chacha20poly1305_ietf_encrypt(out.data() + kSealCounterBytes, &written,
                                              plaintext.data(), plaintext.size(), nullptr, 0,
                                              nullptr, nonce.data(), m_key.data());
    out.resize(kSealCounterBytes + size_t(written));
    return out;
}

Opened PacketOpener::open(Channel channel, std::span<const uint8_t> packet) {
    Opened r;
    if (packet.size() < kSealCounterBytes + kSealTagBytes || size_t(channel) >= kChannelCount) {
        r.reason = DropReason::Forged;
        return r;
    }
    uint64_t counter = 0;
    for (size_t i = 0; i < kSealCounterBytes; ++i) counter |= uint64_t(packet[i]) << (8 * i);
    ReplayWindow& window = m_windows[size_t(channel)];
    if (window.check(counter) != ReplayWindow::Verdict::Fresh) {
        r.reason = DropReason::Replayed;
        return r;
    }
    const Nonce nonce = nonceOf(channel, m_direction, counter);
    const auto cipher = packet.subspan(kSealCounterBytes);
    r.plaintext.resize(cipher.size() - kSealTagBytes);
    unsigned long long written = 0;
    if (crypto_aead_chacha20poly1305_ietf_decrypt(r.plaintext.data(), &written, nullptr,
                                                  cipher.data(), cipher.size(), nullptr, 0,
                                                  nonce.data(), m_key.data()) != 0) {
        r.plaintext.clear();
        r.reason = DropReason::Forged;
        return r;
    }
    r.plaintext.resize(size_t(written));
    window.accept(counter);  // only an authentic packet moves the window
    return r;
}

}  // namespace lantern::net
