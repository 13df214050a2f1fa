// A minimal test harness: CHECK counts failures and prints where; main returns their number.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace jacomp_test
{
  inline int & failures()
  {
    static int count = 0;
    return count;
  }

  struct Case
  {
    const char * name;
    std::function<void()> run;
  };

  inline std::vector<Case> & cases()
  {
    static std::vector<Case> all;
    return all;
  }

  struct Register
  {
    Register(const char * name, std::function<void()> run) { cases().push_back({name, std::move(run)}); }
  };

  inline int run_all()
  {
    int passed = 0, failed = 0;
    for (const Case & test : cases())
    {
      const int before = failures();
      test.run();
      const bool ok = failures() == before;
      std::printf("%s %s\n", ok ? "PASS" : "FAIL", test.name);
      (ok ? passed : failed) += 1;
    }
    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
  }
} // namespace jacomp_test

#define JACOMP_CONCAT2(a, b) a##b
#define JACOMP_CONCAT(a, b) JACOMP_CONCAT2(a, b)
#define TEST_CASE(name)                                                                            \
  static void JACOMP_CONCAT(test_, __LINE__)();                                                    \
  static jacomp_test::Register JACOMP_CONCAT(register_, __LINE__)(name, JACOMP_CONCAT(test_, __LINE__)); \
  static void JACOMP_CONCAT(test_, __LINE__)()

#define CHECK(condition)                                                                           \
  do                                                                                               \
  {                                                                                                \
    if (!(condition))                                                                              \
    {                                                                                              \
      std::printf("  %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #condition);                  \
      ++jacomp_test::failures();                                                                   \
    }                                                                                              \
  } while (0)

#define CHECK_CLOSE(a, b, tolerance)                                                               \
  do                                                                                               \
  {                                                                                                \
    const double jacomp_error_ = ((a) - (b)).cwiseAbs().maxCoeff();                                \
    if (!(jacomp_error_ <= (tolerance)))                                                           \
    {                                                                                              \
      std::printf("  %s:%d: |%s - %s| = %g > %g\n", __FILE__, __LINE__, #a, #b, jacomp_error_, double(tolerance)); \
      ++jacomp_test::failures();                                                                   \
    }                                                                                              \
  } while (0)
