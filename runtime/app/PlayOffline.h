// The offline `lantern play` loops (no discovery, no network). Main thread.
#pragma once

#include "session/Play.h"

namespace lantern::app {

// K frames with a fixed 1/60 s step, offscreen; exit code (3 on validation errors).
int playOfflineHeadless(const session::PlayOptions& options);
// In an SDL window until it closes (or K frames); exit code.
int playOfflineWindowed(const session::PlayOptions& options);

}  // namespace lantern::app
