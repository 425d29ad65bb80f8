// The one "open session" / "PIN" line and record (see Security.h).
#include "session/Security.h"

#include <cstdio>

namespace lantern::session {

void announceSecurity(const char* who, bool has_pin, telemetry::TelemetrySink* sink) {
    if (has_pin) {
        std::printf(
            "%s: PIN set: only peers with the same --pin get in, and every packet is encrypted\n",
            who);
        std::fflush(stdout);
    } else {
        std::fprintf(stderr,
                     "%s: no --pin: this session is open: anyone on the network can join, and "
                     "nothing is encrypted\n",
                     who);
    }
    if (sink) {
        sink->record("security",
                     {{"mode", has_pin ? "pin" : "open"}, {"encrypted", has_pin ? 1 : 0}});
    }
}

}  // namespace lantern::session
