#include "telemetry/Report.h"

#include "telemetry/ReportCollect.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <tuple>

namespace lantern::telemetry {

using nlohmann::json;

double percentile(std::vector<double> values, double p) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<size_t>(std::floor(rank));
    const size_t hi = std::min(lo + 1, values.size() - 1);
    const double frac = rank - static_cast<double>(lo);
    return values[lo] + (values[hi] - values[lo]) * frac;
}

double lowOnePercent(std::vector<double> values) {
    if (values.empty()) return 0.0;
    const size_t worst = (values.size() + 99) / 100;
    // Larger is worse for a frame time, so the "low" (of frame rate) is the top end.
    std::nth_element(values.begin(), values.begin() + static_cast<ptrdiff_t>(worst - 1),
                     values.end(), std::greater<>());
    const double sum =
        std::accumulate(values.begin(), values.begin() + static_cast<ptrdiff_t>(worst), 0.0);
    return sum / static_cast<double>(worst);
}

bool isFrameTimeLike(const std::string& field) {
    auto ends_with = [&](const char* suffix) { return field.ends_with(suffix); };
    return ends_with("frame_ms") || field == "input_to_photon_ms" || ends_with("latency_ms") ||
           field == "age_ms";
}

FieldStats fieldStats(const std::vector<Sample>& samples, bool frame_time_like) {
    FieldStats s;
    s.count = samples.size();
    s.frame_time_like = frame_time_like;
    if (samples.empty()) return s;
    std::vector<double> values;
    values.reserve(samples.size());
    for (const Sample& sample : samples) values.push_back(sample.value);
    s.p50 = percentile(values, 50);
    s.p95 = percentile(values, 95);
    s.p99 = percentile(values, 99);
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    s.min = *lo;
    s.max = *hi;
    s.mean =
        std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
    if (frame_time_like) s.low_1pct = lowOnePercent(std::move(values));
    return s;
}

namespace {

using DropKey = std::tuple<std::string, std::string, std::string>;  // frame kind, stage, reason

struct Loader {
    Report& report;
    std::map<DropKey, uint64_t> drops;

    // Returns an empty string when the line was used, else why it was skipped.
    std::string addLine(const std::string& line, uint64_t& first_t_us,
                        std::vector<std::pair<std::vector<Sample>*, size_t>>& added,
                        FileRecords& records) {
        json j = json::parse(line, nullptr, false);
        if (j.is_discarded()) return "not JSON (garbage or a truncated line)";
        if (!j.is_object()) return "not a JSON object";
        const auto kind_it = j.find("kind");
        const auto t_it = j.find("t_us");
        if (kind_it == j.end() || !kind_it->is_string()) return "no string `kind`";
        if (t_it == j.end() || !t_it->is_number_unsigned()) return "no unsigned `t_us`";
        const std::string kind = kind_it->get<std::string>();
        const uint64_t t_us = t_it->get<uint64_t>();
        first_t_us = std::min(first_t_us, t_us);
        ++report.records_per_kind[kind];
        collectRecord(records, j);
        for (const auto& [key, value] : j.items()) {
            if (key == "t_us" || !value.is_number()) continue;
            auto& samples = report.series[kind][key];
            added.push_back({&samples, samples.size()});
            samples.push_back({t_us, value.get<double>()});
        }
        if (kind == "drop") {
            const std::string role = j.value("role", "");
            const std::string fallback = role == "peer" ? "peer_frame" : "host_view_frame";
            auto text = [&](const char* key, const std::string& otherwise) {
                const auto it = j.find(key);
                return it != j.end() && it->is_string() ? it->get<std::string>() : otherwise;
            };
            // One record counts `count` drops (DropLog aggregates per second); older files
            // have one record per drop.
            const auto count_it = j.find("count");
            const uint64_t count = count_it != j.end() && count_it->is_number_unsigned()
                                       ? count_it->get<uint64_t>()
                                       : 1;
            drops[{text("frame_kind", fallback), text("stage", "?"), text("reason", "?")}] += count;
        }
        return {};
    }

    Result<void> addFile(const std::filesystem::path& path) {
        std::ifstream in(path, std::ios::binary);
        if (!in) return makeError(path.string() + ": cannot open");
        std::string line;
        uint64_t line_number = 0;
        uint64_t first_t_us = UINT64_MAX;
        // Samples this file added, rebased afterwards: each process's monotonic clock
        // has its own epoch, so times are only comparable within one file.
        std::vector<std::pair<std::vector<Sample>*, size_t>> added;
        FileRecords records;
        records.path = path;
        while (std::getline(in, line)) {
            ++line_number;
            if (line.empty()) continue;
            ++report.lines;
            const std::string why = addLine(line, first_t_us, added, records);
            if (!why.empty()) {
                report.skipped.push_back(path.string() + ":" + std::to_string(line_number) +
                                         ": skipped: " + why);
            }
        }
        for (const auto& [samples, index] : added) (*samples)[index].t_us -= first_t_us;
        report.files.push_back(std::move(records));
        return {};
    }

    void finishDrops() {
        for (const auto& [key, count] : drops) {
            DropRate d;
            std::tie(d.frame_kind, d.stage, d.reason) = key;
            d.drops = count;
            const auto it = report.records_per_kind.find(d.frame_kind);
            d.frames = it == report.records_per_kind.end() ? 0 : it->second;
            d.rate =
                d.frames == 0 ? 0.0 : static_cast<double>(count) / static_cast<double>(d.frames);
            report.drops.push_back(d);
        }
    }
};

}  // namespace

Result<Report> loadReport(const std::vector<std::filesystem::path>& files) {
    Report report;
    Loader loader{report, {}};
    for (const auto& path : files) {
        if (auto ok = loader.addFile(path); !ok) return makeError(ok.error());
    }
    loader.finishDrops();
    return report;
}

Result<void> writeTextFile(const std::filesystem::path& path, const std::string& text) {
    FILE* out = std::fopen(path.c_str(), "wb");
    if (out == nullptr) return makeError(path.string() + ": cannot write: " + std::strerror(errno));
    const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
    const int saved = errno;
    if (std::fclose(out) != 0 || !written)
        return makeError(path.string() +
                         ": cannot write: " + std::strerror(written ? errno : saved));
    return {};
}

std::string formatTable(const Report& report) {
    std::string out;
    char line[256];
    std::snprintf(line, sizeof(line), "%-20s %-22s %8s %10s %10s %10s %10s %10s\n", "kind", "field",
                  "n", "p50", "p95", "p99", "1% low", "max");
    out += line;
    for (const auto& [kind, fields] : report.series) {
        for (const auto& [field, samples] : fields) {
            const FieldStats s = fieldStats(samples, isFrameTimeLike(field));
            char low[32] = "-";
            if (s.frame_time_like) std::snprintf(low, sizeof(low), "%.3f", s.low_1pct);
            std::snprintf(line, sizeof(line), "%-20s %-22s %8zu %10.3f %10.3f %10.3f %10s %10.3f\n",
                          kind.c_str(), field.c_str(), s.count, s.p50, s.p95, s.p99, low, s.max);
            out += line;
        }
    }
    if (!report.drops.empty()) {
        std::snprintf(line, sizeof(line), "\n%-16s %-14s %-20s %8s %8s %8s\n", "frame kind",
                      "stage", "reason", "drops", "frames", "rate");
        out += line;
        for (const DropRate& d : report.drops) {
            std::snprintf(line, sizeof(line), "%-16s %-14s %-20s %8llu %8llu %7.3f%%\n",
                          d.frame_kind.c_str(), d.stage.c_str(), d.reason.c_str(),
                          static_cast<unsigned long long>(d.drops),
                          static_cast<unsigned long long>(d.frames), d.rate * 100.0);
            out += line;
        }
    }
    return out;
}

}  // namespace lantern::telemetry
