// Dual-target test macros: one test source runs under GoogleTest on the host and under a tiny
// heap-free runner on the MCU (QEMU), with the same expected values.
//
//   PT_TEST(Suite, Name) { PT_EXPECT_NEAR(a, b, tol); PT_ASSERT_TRUE(ok); }
//
// On the host the macros are GoogleTest's. On the MCU (PLANTAR_MCU defined) each PT_TEST
// registers itself in a static intrusive list; tests/support/mcu_test_main.cpp runs them all,
// prints failures over semihosting and exits with the number of failed tests (0 = pass).
// PT_ON_MCU is a constexpr bool so tests can shrink sample counts for the emulator.
#pragma once

#if !defined(PLANTAR_MCU)

#include <gtest/gtest.h>

namespace plantar::test {
inline constexpr bool kOnMcu = false;
}  // namespace plantar::test

#define PT_TEST(suite, name) TEST(suite, name)
#define PT_EXPECT_TRUE(c) EXPECT_TRUE(c)
#define PT_EXPECT_FALSE(c) EXPECT_FALSE(c)
#define PT_EXPECT_EQ(a, b) EXPECT_EQ(a, b)
#define PT_EXPECT_NE(a, b) EXPECT_NE(a, b)
#define PT_EXPECT_LE(a, b) EXPECT_LE(a, b)
#define PT_EXPECT_LT(a, b) EXPECT_LT(a, b)
#define PT_EXPECT_GE(a, b) EXPECT_GE(a, b)
#define PT_EXPECT_GT(a, b) EXPECT_GT(a, b)
#define PT_EXPECT_NEAR(a, b, tol) EXPECT_NEAR(a, b, tol)
#define PT_ASSERT_TRUE(c) ASSERT_TRUE(c)
#define PT_ASSERT_NEAR(a, b, tol) ASSERT_NEAR(a, b, tol)

#else  // PLANTAR_MCU

namespace plantar::test {

inline constexpr bool kOnMcu = true;

using TestFn = void (*)();

struct Case {
  const char* suite;
  const char* name;
  TestFn fn;
  Case* next;
};

// Head and tail of the registration list (static storage, no heap).
Case*& case_list_head();
Case*& case_list_tail();

struct Registrar {
  explicit Registrar(Case& c) {
    if (case_list_tail() == nullptr) {
      case_list_head() = &c;
    } else {
      case_list_tail()->next = &c;
    }
    case_list_tail() = &c;
  }
};

// Failure reporting (mcu_test_main.cpp). Each marks the running test as failed.
void fail_bool(const char* file, int line, const char* expr, bool expected);
void fail_cmp(const char* file, int line, const char* expr, double a, double b);
void fail_near(const char* file, int line, const char* expr, double a, double b, double tol);

template <typename A, typename B>
inline bool near(const A& a, const B& b, double tol) {
  const double d = static_cast<double>(a) - static_cast<double>(b);
  return (d <= tol) && (-d <= tol);  // false for NaN, as GoogleTest's EXPECT_NEAR
}

}  // namespace plantar::test

#define PT_TEST(suite, name)                                                                    \
  static void pt_fn_##suite##_##name();                                                         \
  static ::plantar::test::Case pt_case_##suite##_##name{#suite, #name, &pt_fn_##suite##_##name, \
                                                        nullptr};                               \
  static const ::plantar::test::Registrar pt_reg_##suite##_##name{pt_case_##suite##_##name};    \
  static void pt_fn_##suite##_##name()

#define PT_CHECK_BOOL_(c, expected, on_fail)                        \
  do {                                                              \
    if (static_cast<bool>(c) != (expected)) {                       \
      ::plantar::test::fail_bool(__FILE__, __LINE__, #c, expected); \
      on_fail;                                                      \
    }                                                               \
  } while (0)
#define PT_CHECK_CMP_(a, op, b)                                                                    \
  do {                                                                                             \
    const auto pt_a_ = (a);                                                                        \
    const auto pt_b_ = (b);                                                                        \
    if (!(pt_a_ op pt_b_)) {                                                                       \
      ::plantar::test::fail_cmp(__FILE__, __LINE__, #a " " #op " " #b, static_cast<double>(pt_a_), \
                                static_cast<double>(pt_b_));                                       \
    }                                                                                              \
  } while (0)
#define PT_CHECK_NEAR_(a, b, tol, on_fail)                                                    \
  do {                                                                                        \
    const auto pt_a_ = (a);                                                                   \
    const auto pt_b_ = (b);                                                                   \
    if (!::plantar::test::near(pt_a_, pt_b_, static_cast<double>(tol))) {                     \
      ::plantar::test::fail_near(__FILE__, __LINE__, #a " ~ " #b, static_cast<double>(pt_a_), \
                                 static_cast<double>(pt_b_), static_cast<double>(tol));       \
      on_fail;                                                                                \
    }                                                                                         \
  } while (0)

#define PT_EXPECT_TRUE(c) PT_CHECK_BOOL_(c, true, (void)0)
#define PT_EXPECT_FALSE(c) PT_CHECK_BOOL_(c, false, (void)0)
#define PT_EXPECT_EQ(a, b) PT_CHECK_CMP_(a, ==, b)
#define PT_EXPECT_NE(a, b) PT_CHECK_CMP_(a, !=, b)
#define PT_EXPECT_LE(a, b) PT_CHECK_CMP_(a, <=, b)
#define PT_EXPECT_LT(a, b) PT_CHECK_CMP_(a, <, b)
#define PT_EXPECT_GE(a, b) PT_CHECK_CMP_(a, >=, b)
#define PT_EXPECT_GT(a, b) PT_CHECK_CMP_(a, >, b)
#define PT_EXPECT_NEAR(a, b, tol) PT_CHECK_NEAR_(a, b, tol, (void)0)
#define PT_ASSERT_TRUE(c) PT_CHECK_BOOL_(c, true, return )
#define PT_ASSERT_NEAR(a, b, tol) PT_CHECK_NEAR_(a, b, tol, return )

#endif  // PLANTAR_MCU
