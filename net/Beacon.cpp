// Beacon.cpp: framing of the discovery datagram and strict UTF-8. See Beacon.h.
#include "net/Beacon.h"

#include <array>

namespace lantern::net {
namespace {

DecodedBeacon failed(DecodedBeacon d, DropReason reason, std::string error) {
    d.ok = false;
    d.reason = reason;
    d.error = "beacon" + std::move(error);
    return d;
}

uint32_t readLe(std::span<const uint8_t> b, size_t at, int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint32_t(b[at + size_t(i)]) << (8 * i);
    return v;
}

}  // namespace

const char* beaconRoleName(BeaconRole role) {
    switch (role) {
        case BeaconRole::Discovering:
            return "discovering";
        case BeaconRole::Electing:
            return "electing";
        case BeaconRole::Host:
            return "host";
        case BeaconRole::Peer:
            return "peer";
    }
    return "invalid";
}

std::string Ipv4Endpoint::ipText() const {
    return std::to_string(ip >> 24) + "." + std::to_string((ip >> 16) & 0xFF) + "." +
           std::to_string((ip >> 8) & 0xFF) + "." + std::to_string(ip & 0xFF);
}

std::string Ipv4Endpoint::text() const {
    return ipText() + ":" + std::to_string(port);
}

std::vector<uint8_t> encodeBeacon(const Beacon& beacon) {
    Writer w;
    uint32_t magic = kBeaconMagic;
    uint16_t version = kProtocolVersion;
    w.u32(magic, "magic");
    w.u16(version, "version");
    // The Writer only reads its argument; serialize takes a non-const ref so that one
    // function serves both directions.
    serialize(w, const_cast<Beacon&>(beacon));
    if (!w.ok() || w.bytes().size() > kMaxBeaconBytes) return {};
    return std::move(w.bytes());
}

DecodedBeacon decodeBeacon(std::span<const uint8_t> bytes) {
    DecodedBeacon d;
    const std::string size = std::to_string(bytes.size()) + " bytes";
    if (bytes.size() < kBeaconHeaderBytes)
        return failed(d, DropReason::Truncated, ": " + size + ", need 6 for magic and version");
    if (readLe(bytes, 0, 4) != kBeaconMagic)
        return failed(d, DropReason::BadMagic, ": bad magic (not LNBC)");
    d.peer_version = uint16_t(readLe(bytes, 4, 2));
    // The version is checked before any length: a later version may lay beacons out anew.
    if (d.peer_version != kProtocolVersion)
        return failed(d, DropReason::BadVersion,
                      ": protocol version " + std::to_string(d.peer_version) +
                          " received, this build speaks " + std::to_string(kProtocolVersion));
    if (bytes.size() > kMaxBeaconBytes)
        return failed(d, DropReason::TooLarge, ": " + size + ", max 108");
    if (bytes.size() < kMinBeaconBytes)
        return failed(d, DropReason::Truncated, ": " + size + ", need at least 44");
    Reader r(bytes.subspan(kBeaconHeaderBytes));
    serialize(r, d.beacon);
    if (!r.ok()) return failed(std::move(d), r.reason(), "." + r.error());
    if (!r.atEnd())
        return failed(std::move(d), DropReason::TrailingBytes,
                      ": " + std::to_string(r.remaining()) + " bytes left unread");
    d.ok = true;
    return d;
}

}  // namespace lantern::net
