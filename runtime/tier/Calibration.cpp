#include "tier/Calibration.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

namespace lantern::tier {

namespace {

using nlohmann::json;

constexpr const char* kSchema = "lantern.calibration/1";

uint64_t fnv1a(uint64_t h, const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return (h ^ 0xff) * 0x100000001b3ull;  // a separator, so "ab"+"c" != "a"+"bc"
}

json sampleJson(const CostSample& s) {
    return {{"tier", tierName(s.tier)},
            {"views", s.views},
            {"width", s.width},
            {"height", s.height},
            {"median_ms", s.median_ms}};
}

std::optional<CostSample> sampleFrom(const json& j) {
    if (!j.is_object()) return std::nullopt;
    const auto tier = tierFromName(j.value("tier", ""));
    const double t = j.value("median_ms", -1.0);
    const uint32_t v = j.value("views", 0u), w = j.value("width", 0u), h = j.value("height", 0u);
    if (!tier || !(t > 0.0) || v == 0 || w == 0 || h == 0) return std::nullopt;
    return CostSample{*tier, v, w, h, t};
}

}  // namespace

std::vector<TierCost> Calibration::costs() const {
    std::vector<TierCost> out;
    for (Tier t : kAllTiers) {
        bool any = false;
        for (const auto& s : samples) any = any || s.tier == t;
        if (any) out.push_back(fitCost(t, samples));
    }
    return out;
}

CalibrationCache::CalibrationCache(std::filesystem::path dir) : m_dir(std::move(dir)) {}

std::filesystem::path CalibrationCache::file(const CalibrationKey& key) const {
    uint64_t h = 0xcbf29ce484222325ull;
    h = fnv1a(h, key.device);
    h = fnv1a(h, std::to_string(key.vendor_id) + ":" + std::to_string(key.device_id));
    char name[64];
    std::snprintf(name, sizeof name, "calibration-%016llx.json", (unsigned long long)h);
    return m_dir / name;
}

CacheLookup CalibrationCache::load(const CalibrationKey& key) const {
    const auto path = file(key);
    std::ifstream in(path);
    if (!in) return {std::nullopt, "no cache file " + path.string()};
    const json j = json::parse(in, nullptr, false);
    if (!j.is_object() || j.value("schema", "") != kSchema)
        return {std::nullopt, path.string() + " is not a " + kSchema + " file"};
    const std::string driver = j.value("driver", ""), build = j.value("build", "");
    if (driver != key.driver)
        return {std::nullopt, "driver changed: " + driver + " -> " + key.driver};
    if (build != key.build) return {std::nullopt, "build changed: " + build + " -> " + key.build};
    Calibration c;
    c.key = key;
    c.frames = j.value("frames", 0u);
    if (j.contains("samples") && j["samples"].is_array()) {
        for (const auto& s : j["samples"])
            if (auto sample = sampleFrom(s)) c.samples.push_back(*sample);
    }
    if (c.samples.empty()) return {std::nullopt, path.string() + " has no valid samples"};
    return {std::move(c), "cached in " + path.string()};
}

Result<void> CalibrationCache::store(const Calibration& c) const {
    std::error_code ec;
    std::filesystem::create_directories(m_dir, ec);
    json samples = json::array();
    for (const auto& s : c.samples) samples.push_back(sampleJson(s));
    json costs = json::array();
    for (const auto& t : c.costs())
        costs.push_back({{"tier", tierName(t.tier)},
                         {"per_view_ms", t.per_view_ms},
                         {"per_mpix_ms", t.per_mpix_ms}});
    const json j = {{"schema", kSchema},
                    {"device", c.key.device},
                    {"vendor_id", c.key.vendor_id},
                    {"device_id", c.key.device_id},
                    {"driver", c.key.driver},
                    {"build", c.key.build},
                    {"frames", c.frames},
                    {"samples", samples},
                    {"costs", costs}};
    const auto path = file(c.key);
    // One temporary per process: hosts started together may all be calibrating.
    const auto tmp = path.string() + "." + std::to_string(getpid()) + ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) return makeError(tmp + ": cannot write the calibration cache");
        out << j.dump(2) << "\n";
        if (!out) return makeError(tmp + ": write failed");
    }
    std::filesystem::rename(tmp, path, ec);
    if (ec) return makeError(path.string() + ": " + ec.message());
    return {};
}

std::filesystem::path defaultCacheDir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        return std::filesystem::path(x) / "lantern";
    if (const char* h = std::getenv("HOME"); h && *h)
        return std::filesystem::path(h) / ".cache" / "lantern";
    return std::filesystem::path(".lantern-cache");
}

uint32_t rateSteps(double frame_ms) {
    if (!(frame_ms > 0.0) || !std::isfinite(frame_ms)) return 0;
    const double steps = std::floor(8.0 * std::log2(std::max(1000.0 / frame_ms, 1.0)));
    return uint32_t(std::clamp(steps, 0.0, double(kMaxRateSteps)));
}

uint32_t composeScore(uint32_t rate_steps, Tier best) {
    return 1 + kRungsPerStep * std::min(rate_steps, kMaxRateSteps) + uint32_t(best);
}

ScoreResult scoreFromCalibration(const Capabilities& caps, const std::vector<TierCost>& costs) {
    ScoreResult r;
    const auto possible = possibleTiers(caps);
    if (!possible[0].possible) {
        r.reason = "cannot host: " + possible[0].reason;
        return r;
    }
    const double budget = 1000.0 / targetFps(caps.kind);
    const double mpix = 2.0 * 640 * 360 / 1e6;
    const auto costOf = [&](Tier t) -> const TierCost* {
        for (const auto& k : costs)
            if (k.tier == t) return &k;
        return nullptr;
    };
    // The rate on the fixed workload at raster: every tier builds on it, and it is what
    // another machine's score measured too (a CPU device's affordable rays must not make
    // it outrank a GPU with several times its frame rate).
    const TierCost* raster = costOf(Tier::Raster);
    if (!raster || raster->predict(2, mpix) <= 0.0) {
        r.reason = "raster not calibrated";
        return r;
    }
    r.frame_ms = raster->predict(2, mpix);
    for (uint32_t ti = kTierCount; ti-- > 1;) {
        const TierCost* c = costOf(kAllTiers[ti]);
        if (!possible[ti].possible || !c) continue;
        const double pred = c->predict(2, mpix);
        if (pred <= 0.0 || pred > budget) continue;
        r.tier = kAllTiers[ti];
        r.tier_ms = pred;
        break;
    }
    if (r.tier == Tier::Raster) r.tier_ms = r.frame_ms;
    r.score = composeScore(rateSteps(r.frame_ms), r.tier);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "raster %.1f ms for 2 views at 640x360; best affordable %s %.1f ms (budget "
                  "%.1f ms)",
                  r.frame_ms, tierName(r.tier), r.tier_ms, budget);
    r.reason = buf;
    return r;
}

}  // namespace lantern::tier
