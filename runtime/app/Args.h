// Args: one subcommand's command line on Debian's CLI11 (libcli11-dev): the command
// declares its options with their types, ranges, defaults and help, then parse() reads
// argv. `--help`/`-h` prints the command's own usage (exit 0); errors name the flag and
// the reason in our words, as before CLI11: "--port 70000: must be between 0 and 65535",
// "--port 'x': not a whole number", "--size needs a value", "unknown argument '--bogus'",
// "--name: control character U+0009 ...; it must be printable UTF-8 text".
//
// Contract: declare every option, then call parse() once; each target is written by
// parse() only when its option is given (so it keeps the default it held, which --help
// shows), and must outlive parse(). A single-valued option given twice keeps the last.
// An option with empty help is a test hook: accepted, not listed. Main thread.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/Result.h"

namespace lantern::app {

class Args {
public:
    // `command`: "host"; `synopsis`: the usage line after "lantern "; `about`: what it does.
    Args(const std::string& command, const std::string& synopsis, const std::string& about);
    ~Args();
    Args(const Args&) = delete;
    Args& operator=(const Args&) = delete;

    void flag(const std::string& name, bool& out, const std::string& help);
    // --name VALUE; `type` names the value in --help (DIR, FILE, WxH).
    void value(const std::string& name, std::string& out, const std::string& type,
               const std::string& help);
    void value(const std::string& name, std::optional<std::string>& out, const std::string& type,
               const std::string& help);
    void values(const std::string& name, std::vector<std::string>& out, const std::string& type,
                const std::string& help);  // repeated --name VALUE, in order
    void number(const std::string& name, uint32_t& out, uint32_t lo, uint32_t hi,
                const std::string& help);
    // --name TEXT that will be shown to other people (a player name): strict UTF-8 and no
    // control characters (tab, newline, escape ...), else an error naming the flag. The
    // wire would refuse it later, silently for the user (PROTOCOL.md, "Framing": text).
    void text(const std::string& name, std::string& out, const std::string& help);
    // Positional operands (`lantern report FILE...`), `type` as --help shows them.
    void operands(std::vector<std::string>& out, const std::string& type, const std::string& help);
    // Text after the options in --help (exit status, examples).
    void footer(const std::string& text);

    // Reads argv[first..]. false: go on. true: --help printed the usage to stdout (the
    // command exits 0). An error naming the flag and the reason (the command prints it
    // with its name and exits 2).
    Result<bool> parse(int argc, char** argv, int first);
    std::string usage() const;  // what --help prints

private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

struct Size {
    uint32_t width = 0;
    uint32_t height = 0;
};
Result<Size> parseSize(const std::string& text, const std::string& flag);

}  // namespace lantern::app
