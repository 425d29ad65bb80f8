// ctest runs each doctest case by name (doctest_discover_tests), and CMake cuts a name at
// ';' (its list separator): the cut name matches no case, doctest runs nothing and the
// test "passes". This found eight cases that had never run; it keeps it from recurring.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

TEST_CASE("test names: no case name holds a character ctest cannot pass through") {
    const std::filesystem::path dir = std::filesystem::path(LANTERN_SOURCE_DIR) / "tests";
    const std::regex test_case("TEST_CASE\\(\"([^\"]*)\"");
    size_t cases = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".cpp") continue;
        std::ifstream in(e.path());
        std::string line;
        while (std::getline(in, line)) {
            std::smatch m;
            if (!std::regex_search(line, m, test_case)) continue;
            ++cases;
            const std::string name = m[1];
            CAPTURE(e.path().filename().string());
            CAPTURE(name);
            CHECK(name.find(';') == std::string::npos);
            CHECK(name.find('\\') == std::string::npos);
        }
    }
    CHECK(cases > 100);
}
