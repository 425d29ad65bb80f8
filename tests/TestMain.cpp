// doctest's main for lantern_tests; each module's tests live in their own file.
//
// A run that executes no test case fails. doctest itself exits 0 when its filter
// matches nothing, and ctest passes a case name through CMake's list handling and
// doctest's filter syntax (`,` separates filters, `*` `?` are wildcards, `\` escapes):
// a name mangled on that way matches nothing and the entry "passed" without running a
// single assertion (TestNamesTest keeps such names out; this catches what slips by).
// Query runs (--list-test-cases, --help, --count, ...) are left alone: ctest's
// discovery uses them.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>

namespace {

// How many cases really started (subcases re-enter a case; they do not count again).
unsigned g_cases_run = 0;

// A listener sees every event the reporters see and prints nothing itself.
struct CaseCounter : doctest::IReporter {
    explicit CaseCounter(const doctest::ContextOptions& /*options*/) {}
    void report_query(const doctest::QueryData& /*data*/) override {}
    void test_run_start() override {}
    void test_run_end(const doctest::TestRunStats& /*stats*/) override {}
    void test_case_start(const doctest::TestCaseData& /*data*/) override { ++g_cases_run; }
    void test_case_reenter(const doctest::TestCaseData& /*data*/) override {}
    void test_case_end(const doctest::CurrentTestCaseStats& /*stats*/) override {}
    void test_case_exception(const doctest::TestCaseException& /*e*/) override {}
    void subcase_start(const doctest::SubcaseSignature& /*signature*/) override {}
    void subcase_end() override {}
    void log_assert(const doctest::AssertData& /*data*/) override {}
    void log_message(const doctest::MessageData& /*data*/) override {}
    void test_case_skipped(const doctest::TestCaseData& /*data*/) override {}
};

REGISTER_LISTENER("lantern_case_counter", 1, CaseCounter);

}  // namespace

int main(int argc, char** argv) {
    doctest::Context context(argc, argv);
    const int result = context.run();
    if (context.shouldExit()) return result;  // a query: nothing was meant to run
    if (g_cases_run == 0) {
        std::fprintf(stderr,
                     "lantern_tests: no test case matched the filters, so nothing was tested; "
                     "failing (a ctest entry must run at least one case)\n");
        return result != 0 ? result : 1;
    }
    return result;
}
