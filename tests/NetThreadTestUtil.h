// Helpers for tests that drive a real NetThread on loopback: poll its events until a
// predicate holds (wall-clock limit: these tests run real sockets), and find events by kind.
#pragma once

#include <chrono>
#include <thread>
#include <vector>

#include "net/NetThread.h"

namespace lantern::net::test {

// Polls `net` into `seen` until `done(seen)` or the time limit.
template <class Pred>
bool waitFor(NetThread& net, std::vector<NetEvent>& seen, Pred done,
             std::chrono::milliseconds limit = std::chrono::milliseconds(3000)) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
        NetEvent e;
        while (net.poll(e)) seen.push_back(std::move(e));
        if (done(seen)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return done(seen);
}

inline const NetEvent* findKind(const std::vector<NetEvent>& seen, NetEvent::Kind kind) {
    for (const NetEvent& e : seen)
        if (e.kind == kind) return &e;
    return nullptr;
}

inline auto hasKind(NetEvent::Kind kind) {
    return [kind](const std::vector<NetEvent>& s) { return findKind(s, kind) != nullptr; };
}

}  // namespace lantern::net::test
