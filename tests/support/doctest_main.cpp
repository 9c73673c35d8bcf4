// The doctest main of every test executable, with a guard: a run that executes no test case fails.
// ctest runs one test case per entry (doctest_discover_tests: --test-case=<name>); a name that
// CMake splits into several filters (it contains ';') or any other mismatch would otherwise run
// nothing and pass. A listener counts the test cases that start; queries (--list-test-cases,
// --help, --count, …) are left alone.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>

namespace {

int g_test_cases_started = 0;

struct CountingListener : doctest::IReporter {
  explicit CountingListener(const doctest::ContextOptions&) {}
  void report_query(const doctest::QueryData&) override {}
  void test_run_start() override {}
  void test_run_end(const doctest::TestRunStats&) override {}
  void test_case_start(const doctest::TestCaseData& data) override {
    ++g_test_cases_started;
    if (std::strchr(data.m_name, ';') != nullptr) {
      std::fprintf(stderr, "doctest_main: test case name contains ';' (ctest cannot select it): %s\n", data.m_name);
      g_test_cases_started = -1000000;  // fail the run
    }
  }
  void test_case_reenter(const doctest::TestCaseData&) override {}
  void test_case_end(const doctest::CurrentTestCaseStats&) override {}
  void test_case_exception(const doctest::TestCaseException&) override {}
  void subcase_start(const doctest::SubcaseSignature&) override {}
  void subcase_end() override {}
  void log_assert(const doctest::AssertData&) override {}
  void log_message(const doctest::MessageData&) override {}
  void test_case_skipped(const doctest::TestCaseData&) override {}
};

REGISTER_LISTENER("holdfast_counting", 1, CountingListener);

}  // namespace

int main(int argc, char** argv) {
  doctest::Context context(argc, argv);
  const int result = context.run();
  if (context.shouldExit()) return result;  // a query (--list-test-cases, --help, --count, …)
  if (result != 0) return result;
  if (g_test_cases_started <= 0) {
    std::fprintf(stderr, "doctest_main: %s\n",
                 g_test_cases_started < 0 ? "a test case name contains ';'"
                                          : "no test case ran: the filter matched nothing (a name split by CMake?)");
    return 3;
  }
  return 0;
}
