#include "FixedClock.h"

#include <algorithm>
#include <cmath>

namespace lantern::game {

FixedClock::FixedClock(double tick_seconds, uint32_t max_ticks_per_advance)
    : m_tick_seconds(tick_seconds > 0.0 ? tick_seconds : kDefaultTickSeconds),
      m_max_ticks(std::max(max_ticks_per_advance, 1u)) {}

uint32_t FixedClock::advance(double real_seconds) {
    // NaN and negative count as nothing; an hour bounds what one call can drop.
    real_seconds = (real_seconds > 0.0) ? std::min(real_seconds, 3600.0) : 0.0;
    m_accumulator += real_seconds;
    const double whole = std::floor(m_accumulator / m_tick_seconds);
    // What is left below one tick stays below one tick whatever rounding did, so alpha
    // stays < 1.
    const double fraction = m_accumulator - whole * m_tick_seconds;
    m_accumulator = (fraction > 0.0 && fraction < m_tick_seconds) ? fraction : 0.0;
    const double ticks = std::min(whole, static_cast<double>(m_max_ticks));
    m_dropped_seconds += (whole - ticks) * m_tick_seconds;
    m_total_ticks += static_cast<uint64_t>(ticks);
    return static_cast<uint32_t>(ticks);
}

float FixedClock::alpha() const {
    const float a = static_cast<float>(m_accumulator / m_tick_seconds);
    return std::clamp(a, 0.0f, std::nextafter(1.0f, 0.0f));
}

}  // namespace lantern::game
