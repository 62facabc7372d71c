// The MCU side of plantar_test.hpp: runs every registered PT_TEST, reports over semihosting,
// and returns the number of failed tests (the ELF's exit code; 0 = all passed). No heap, no
// stdio: numbers are formatted here.
#include <cmath>
#include <cstdint>

#include "plantar/hw/mcu/semihost.hpp"
#include "plantar_test.hpp"

namespace plantar::test {
namespace {

bool g_current_failed = false;

using hw::mcu::semihost_write;

void write_int(long long value) {
  char buf[24];
  char* p = buf + sizeof(buf);
  *--p = '\0';
  const bool negative = value < 0;
  unsigned long long magnitude = negative ? 0ull - static_cast<unsigned long long>(value)
                                          : static_cast<unsigned long long>(value);
  do {
    *--p = static_cast<char>('0' + static_cast<int>(magnitude % 10u));
    magnitude /= 10u;
  } while (magnitude != 0u);
  if (negative) {
    *--p = '-';
  }
  semihost_write(p);
}

// Scientific notation with 9 significant digits: enough to read a failed tolerance check.
void write_double(double value) {
  if (std::isnan(value)) {
    semihost_write("nan");
    return;
  }
  if (std::isinf(value)) {
    semihost_write(value > 0 ? "inf" : "-inf");
    return;
  }
  if (value == 0.0) {
    semihost_write("0");
    return;
  }
  if (value < 0) {
    semihost_write("-");
    value = -value;
  }
  int exponent = static_cast<int>(std::floor(std::log10(value)));
  auto mantissa = static_cast<long long>(std::llround(value / std::pow(10.0, exponent - 8)));
  if (mantissa >= 1000000000LL) {  // rounding carried into a tenth digit
    mantissa /= 10;
    ++exponent;
  }
  char digits[16];
  char* p = digits + sizeof(digits);
  *--p = '\0';
  for (int i = 0; i < 9; ++i) {
    *--p = static_cast<char>('0' + static_cast<int>(mantissa % 10));
    mantissa /= 10;
    if (i == 7) {
      *--p = '.';
    }
  }
  semihost_write(p);
  semihost_write("e");
  write_int(exponent);
}

void write_location(const char* file, int line) {
  semihost_write(file);
  semihost_write(":");
  write_int(line);
  semihost_write(": failure: ");
  g_current_failed = true;
}

}  // namespace

Case*& case_list_head() {
  static Case* head = nullptr;
  return head;
}

Case*& case_list_tail() {
  static Case* tail = nullptr;
  return tail;
}

void fail_bool(const char* file, int line, const char* expr, bool expected) {
  write_location(file, line);
  semihost_write(expr);
  semihost_write(expected ? " is false, expected true\n" : " is true, expected false\n");
}

void fail_cmp(const char* file, int line, const char* expr, double a, double b) {
  write_location(file, line);
  semihost_write(expr);
  semihost_write(" with ");
  write_double(a);
  semihost_write(" and ");
  write_double(b);
  semihost_write("\n");
}

void fail_near(const char* file, int line, const char* expr, double a, double b, double tol) {
  write_location(file, line);
  semihost_write(expr);
  semihost_write(": ");
  write_double(a);
  semihost_write(" vs ");
  write_double(b);
  semihost_write(", |diff| = ");
  write_double(std::fabs(a - b));
  semihost_write(" > ");
  write_double(tol);
  semihost_write("\n");
}

}  // namespace plantar::test

int main() {
  using plantar::hw::mcu::semihost_write;
  using plantar::test::Case;
  int run = 0;
  int failed = 0;
  for (Case* c = plantar::test::case_list_head(); c != nullptr; c = c->next) {
    plantar::test::g_current_failed = false;
    semihost_write("[ RUN      ] ");
    semihost_write(c->suite);
    semihost_write(".");
    semihost_write(c->name);
    semihost_write("\n");
    c->fn();
    ++run;
    failed += plantar::test::g_current_failed ? 1 : 0;
    semihost_write(plantar::test::g_current_failed ? "[  FAILED  ] " : "[       OK ] ");
    semihost_write(c->suite);
    semihost_write(".");
    semihost_write(c->name);
    semihost_write("\n");
  }
  semihost_write("[==========] ");
  plantar::test::write_int(run);
  semihost_write(" tests ran on " PLANTAR_MCU_TARGET_NAME ", ");
  plantar::test::write_int(failed);
  semihost_write(" failed\n");
  return failed;
}
