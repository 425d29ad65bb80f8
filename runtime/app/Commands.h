// The `lantern` subcommands. Each returns the process exit code and prints its own
// errors (one line naming the file/field/flag and the reason). Main thread.
#pragma once

#include <optional>
#include <string>

namespace lantern::app {

int runCli(int argc, char** argv);
int capsCommand(int argc, char** argv);
int renderCommand(int argc, char** argv);
int benchCommand(int argc, char** argv);
int demoCommand(int argc, char** argv);
int playCommand(int argc, char** argv);
int reportCommand(int argc, char** argv);
int hostCommand(int argc, char** argv);
int joinCommand(int argc, char** argv);
// `bench --election`'s flags as BenchCommand read them (BenchElection.cpp runs it).
struct ElectionBenchLine {
    uint32_t runs = 5, peers = 3;
    std::optional<std::string> size;  // WxH, checked by the bench
    std::string out;                  // empty: lantern-runs/bench-election-TIME
    std::string netns;                // a lab made by tools/netns-lab.sh; empty: loopback
};
int benchElectionCommand(const ElectionBenchLine& line, bool as_json);

// Raises glibc's mmap and trim thresholds: lavapipe 22 otherwise page-faults on every
// frame's large allocations (32 ms -> 11 ms measured for a 51 k-triangle frame).
void tuneMallocForSoftwareVulkan();

}  // namespace lantern::app
