// `lantern report FILE.jsonl... [--html OUT.html]`: telemetry files -> table (+ page).
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/Commands.h"
#include "telemetry/Report.h"

namespace lantern::app {

int reportCommand(int argc, char** argv) {
    std::vector<std::filesystem::path> files;
    std::string html_path;
    for (int i = 2; i < argc; ++i) {
        if (std::strcmp(argv[i], "--html") == 0) {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "lantern report: --html needs a file name\n");
                return 2;
            }
            html_path = argv[++i];
        } else if (argv[i][0] == '-' && argv[i][1] == '-') {
            std::fprintf(stderr, "lantern report: unknown flag '%s'\n", argv[i]);
            return 2;
        } else {
            files.emplace_back(argv[i]);
        }
    }
    if (files.empty()) {
        std::fprintf(stderr, "usage: lantern report FILE.jsonl... [--html OUT.html]\n");
        return 2;
    }
    auto report = telemetry::loadReport(files);
    if (!report.ok()) {
        std::fprintf(stderr, "lantern report: %s\n", report.error().c_str());
        return 1;
    }
    // Skipped lines are expected (a process killed mid-line) but must not go unnoticed.
    for (const std::string& s : report->skipped) std::fprintf(stderr, "%s\n", s.c_str());
    if (!report->skipped.empty()) {
        std::fprintf(stderr, "lantern report: skipped %zu of %llu lines\n", report->skipped.size(),
                     static_cast<unsigned long long>(report->lines));
    }
    std::fputs(telemetry::formatTable(*report).c_str(), stdout);
    if (!html_path.empty()) {
        std::ofstream out(html_path, std::ios::binary);
        out << telemetry::renderHtml(*report);
        if (!out.flush()) {
            std::fprintf(stderr, "lantern report: %s: cannot write\n", html_path.c_str());
            return 1;
        }
        std::printf("wrote %s\n", html_path.c_str());
    }
    return 0;
}

}  // namespace lantern::app
