// Args: the command line as a list of flags and values, with errors that name the
// flag. Plain data, main thread.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/Result.h"
#include "session/SplitLayout.h"

namespace lantern::app {

class Args {
public:
    Args(int argc, char** argv, int first);
    bool flag(const std::string& name);       // --name present (consumed)
    bool has(const std::string& name) const;  // --name or --name=... present (not consumed)
    std::optional<std::string> value(const std::string& name);  // --name VALUE
    std::vector<std::string> values(const std::string& name);   // repeated --name VALUE
    Result<uint32_t> number(const std::string& name, uint32_t fallback, uint32_t lo, uint32_t hi);
    // --name TEXT that will be shown to other people (a player name): strict UTF-8 and no
    // control characters (tab, newline, escape ...), else an error naming the flag. The
    // wire would refuse it later, silently for the user (PROTOCOL.md, "Framing": text).
    Result<std::string> text(const std::string& name, std::string fallback);
    // Anything not consumed: an error naming the first unknown argument.
    Result<void> finish() const;
    const std::string& error() const { return m_error; }

private:
    std::vector<std::string> m_args;
    std::vector<bool> m_used;
    std::string m_error;
};

using Size = session::Size;
Result<Size> parseSize(const std::string& text, const std::string& flag);

}  // namespace lantern::app
