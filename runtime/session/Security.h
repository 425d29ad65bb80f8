// Security: what a process says about its session's protection (DESIGN §5), once: with a
// PIN, a stdout line and a `security` record {mode: "pin"}; without one, a stderr line
// that the session is open (anyone on the network may join, nothing is encrypted) and a
// `security` record {mode: "open"}. The PIN itself is never written anywhere.
// Main thread; `sink` may be null (no record).
#pragma once

#include "telemetry/TelemetrySink.h"

namespace lantern::session {

// `who`: the line's prefix ("lantern host", "lantern join", "lantern play").
void announceSecurity(const char* who, bool has_pin, telemetry::TelemetrySink* sink);

}  // namespace lantern::session
