// doctest's main for lantern_tests; each module's tests live in their own file.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
