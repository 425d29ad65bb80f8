#include "telemetry/Jsonl.h"

#include <algorithm>
#include <fstream>

namespace lantern::telemetry {

std::string parseRecordLine(const std::string& line, nlohmann::json& out) {
    out = nlohmann::json::parse(line, nullptr, false);
    if (out.is_discarded()) return "not JSON (garbage or a truncated line)";
    if (!out.is_object()) return "not a JSON object";
    const auto kind = out.find("kind");
    const auto t = out.find("t_us");
    if (kind == out.end() || !kind->is_string()) return "no string `kind`";
    if (t == out.end() || !t->is_number_unsigned()) return "no unsigned `t_us`";
    return {};
}

Result<JsonlFile> readJsonlFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(path.string() + ": cannot open");
    JsonlFile file;
    file.path = path;
    std::string line;
    uint64_t number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty()) continue;
        ++file.lines;
        nlohmann::json value;
        const std::string why = parseRecordLine(line, value);
        if (!why.empty()) {
            file.skipped.push_back(path.string() + ":" + std::to_string(number) +
                                   ": skipped: " + why);
            continue;
        }
        file.records.push_back({number, std::move(value)});
    }
    return file;
}

std::vector<nlohmann::json> readRecords(const std::filesystem::path& path) {
    std::vector<nlohmann::json> out;
    auto file = readJsonlFile(path);
    if (!file) return out;
    out.reserve(file->records.size());
    for (auto& r : file->records) out.push_back(std::move(r.value));
    return out;
}

std::vector<nlohmann::json> recordsOfKind(const std::vector<nlohmann::json>& records,
                                          const std::string& kind) {
    std::vector<nlohmann::json> out;
    for (const auto& r : records)
        if (r.value("kind", "") == kind) out.push_back(r);
    return out;
}

std::vector<std::filesystem::path> telemetryFilesIn(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("telemetry-", 0) == 0 && e.path().extension() == ".jsonl")
            out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace lantern::telemetry
