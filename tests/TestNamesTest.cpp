// Every ctest entry runs one doctest case by name (doctest_discover_tests), and that
// name passes through CMake and then doctest's filter before it selects the case:
// CMake cuts a name at `;` (its list separator) and reads `[`/`]` as bracket
// arguments, and doctest's --test-case takes `,` as a separator (doctestAddTests
// escapes it: checked below by a round trip), `*` and `?` as wildcards and `\` as an
// escape. A mangled name matches nothing; doctest then runs
// nothing and exits 0 (TestMain now fails such a run). This once hid eight cases
// that had never run. The names checked are the ones ctest gets: the binary's own
// --list-test-cases output, parsed the way doctestAddTests.cmake parses it.
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace {

struct Listing {
    std::vector<std::string> names;
    int exit_code = -1;
};

// This very binary, run again through the shell with other arguments (resolved here:
// in the shell, /proc/self/exe would be the shell).
std::string selfCommand(const std::string& arguments) {
    return "'" + std::filesystem::read_symlink("/proc/self/exe").string() + "' " + arguments;
}

int exitCodeOf(int status) {
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// What doctestAddTests.cmake sees: one name a line between the separator lines.
Listing listCases() {
    Listing listing;
    FILE* pipe = popen(selfCommand("--list-test-cases 2>&1").c_str(), "r");
    REQUIRE(pipe != nullptr);
    std::string output;
    char buffer[4096];
    for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) output.append(buffer, n);
    listing.exit_code = exitCodeOf(pclose(pipe));
    size_t start = 0;
    while (start < output.size()) {
        size_t end = output.find('\n', start);
        if (end == std::string::npos) end = output.size();
        const std::string line = output.substr(start, end - start);
        start = end + 1;
        const bool separator = line.find_first_not_of('=') == std::string::npos;
        if (separator || line.rfind("[doctest] ", 0) == 0) continue;
        listing.names.push_back(line);
    }
    return listing;
}

// Why `name` cannot pass through CMake and doctest's filter unchanged; empty if it can.
// `,` is the one special character allowed: doctestAddTests.cmake escapes it as `\,`
// and doctest unescapes that; the round-trip case below proves it for every name.
std::string nameProblem(std::string_view name) {
    if (name.empty()) return "an empty name";
    if (name.front() == ' ' || name.back() == ' ') return "leading or trailing space";
    for (const char c : name) {
        if (static_cast<unsigned char>(c) < 0x20) return "a control character";
        if (std::string_view(";*?[]\\").find(c) != std::string_view::npos)
            return std::string("the character '") + c + "'";
    }
    // Parentheses and braces are fine in pairs; an unbalanced one is a typo that ctest's
    // -R regular expressions (and readers) trip over.
    for (const auto& [open, close] : {std::pair{'(', ')'}, std::pair{'{', '}'}}) {
        int depth = 0;
        for (const char c : name) {
            depth += c == open ? 1 : c == close ? -1 : 0;
            if (depth < 0) break;
        }
        if (depth != 0) return std::string("an unbalanced '") + open + close + "'";
    }
    return {};
}

// For the shell: 'name', with any ' in it closed, escaped and reopened.
std::string shellQuoted(const std::string& text) {
    std::string out = "'";
    for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

// How many cases doctest selects with --test-case=`filter`, as --count reports it.
int casesSelectedBy(const std::string& filter) {
    FILE* pipe =
        popen(selfCommand(shellQuoted("--test-case=" + filter) + " --count 2>&1").c_str(), "r");
    REQUIRE(pipe != nullptr);
    std::string output;
    char buffer[1024];
    for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) output.append(buffer, n);
    pclose(pipe);
    const std::string_view key = "passing the current filters: ";
    const size_t at = output.find(key);
    return at == std::string::npos ? -1 : std::atoi(output.c_str() + at + key.size());
}

}  // namespace

TEST_CASE("test names: no case name holds a character CMake or doctest treats specially") {
    const Listing listing = listCases();
    REQUIRE(listing.exit_code == 0);
    CHECK(listing.names.size() > 100);
    std::map<std::string, int> seen;
    for (const std::string& name : listing.names) {
        CAPTURE(name);
        CHECK(nameProblem(name) == "");
        CHECK(++seen[name] == 1);  // two cases of one name would share one ctest entry
    }
}

TEST_CASE("test names: a name with a comma, escaped as ctest passes it, selects exactly its case") {
    const Listing listing = listCases();
    REQUIRE(listing.exit_code == 0);
    size_t with_comma = 0;
    for (const std::string& name : listing.names) {
        if (name.find(',') == std::string::npos) continue;
        ++with_comma;
        std::string escaped;  // exactly doctestAddTests.cmake's string(REPLACE "," "\\,")
        for (const char c : name) escaped += c == ',' ? std::string("\\,") : std::string(1, c);
        CAPTURE(name);
        CHECK(casesSelectedBy(escaped) == 1);
    }
    CHECK(with_comma > 0);  // else this case proves nothing
}

TEST_CASE("test names: the checker refuses each special character and unbalanced brackets") {
    for (const char* bad : {"a; b", "a * b", "a?", "a [b] c", "back\\slash", "f(x", "f)x(", "a {b",
                            " lead", "trail ", "tab\there"}) {
        CAPTURE(bad);
        CHECK(nameProblem(bad) != "");
    }
    CHECK(nameProblem("stream session: a 90 degree turn (fast) {ok}") == "");
}

TEST_CASE("test main: a filter that matches no case fails the run, one that matches passes") {
    const int none =
        std::system(selfCommand("--test-case=no-such-case-exists > /dev/null 2>&1").c_str());
    CHECK(exitCodeOf(none) == 1);
    const int one = std::system(
        selfCommand("\"--test-case=test names: the checker refuses each special character and "
                    "unbalanced brackets\" > /dev/null 2>&1")
            .c_str());
    CHECK(exitCodeOf(one) == 0);
    // Queries still exit 0: ctest's discovery lists the cases this way.
    const int query = std::system(selfCommand("--count > /dev/null 2>&1").c_str());
    CHECK(exitCodeOf(query) == 0);
}
