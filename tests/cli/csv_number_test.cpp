// cli/csv_number.hpp against the C library's own reading of the same text
// (strtod) and against the limits of a double: what is accepted, what each
// refusal is called, and that printing reads back bit for bit.
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "cli/csv_number.hpp"

using namespace deixis::cli;

namespace {
NumberProblem problem(const std::string& text) {
  double v = 0;
  return parse_decimal(text, v);
}
double value(const std::string& text) {
  double v = 0;
  REQUIRE(parse_decimal(text, v) == NumberProblem::none);
  return v;
}
}  // namespace

TEST_CASE("plain decimal numbers read as strtod reads them", "[cli][csv]") {
  for (const char* t : {"0", "-0", "+1", "1.", ".5", "-.5", "1e3", "1E+3", "2.5e-3", "0001.2500", "1765800000.123456",
                        "-179.99999999999997", "3.4028234663852886e38", "2.2250738585072014e-308"}) {
    INFO(t);
    CHECK(value(t) == std::strtod(t, nullptr));
  }
  CHECK(std::signbit(value("-0")));
}

TEST_CASE("each kind of near miss is named", "[cli][csv]") {
  CHECK(problem("") == NumberProblem::empty);
  for (const char* t : {"abc", "-", "+", ".", "e3", "1e", "1e+", "1.2.3", "1,5", "--1", "1 2", "1f", "١"})
    CHECK(problem(t) == NumberProblem::not_a_number);
  for (const char* t : {"0x1p3", "-0X10", "0x1.8p-2", "0x"}) CHECK(problem(t) == NumberProblem::hexadecimal);
  for (const char* t : {"inf", "-Inf", "+INFINITY", "nan", "NaN", "-nan"}) CHECK(problem(t) == NumberProblem::not_finite);
  for (const char* t : {"1e309", "-1e400", "1.8e308"}) CHECK(problem(t) == NumberProblem::overflow);
  for (const char* t : {"1e-400", "-2e-330"}) CHECK(problem(t) == NumberProblem::underflow);
  for (const char* t : {"1e-310", "-4.9e-324", "2.2e-308"}) CHECK(problem(t) == NumberProblem::subnormal);
  CHECK(problem(std::string(kMaxNumberChars, '1')) != NumberProblem::too_long);
  CHECK(problem(std::string(kMaxNumberChars + 1, '1')) == NumberProblem::too_long);
  // The message says which, never "not a number" for a number out of range.
  CHECK(number_problem_text(NumberProblem::overflow, "1e400").find("too large") != std::string::npos);
  CHECK(number_problem_text(NumberProblem::subnormal, "1e-310").find("not a number") == std::string::npos);
}

TEST_CASE("printed numbers read back bit for bit", "[cli][csv]") {
  std::mt19937_64 rng(15);
  const auto round_trip = [](auto v) {
    std::string s;
    append_cell(s, v);
    REQUIRE(s[0] == ',');
    double back = 0;
    REQUIRE(parse_decimal(s.substr(1), back) == NumberProblem::none);
    using T = decltype(v);
    const T again = static_cast<T>(back);
    return std::memcmp(&again, &v, sizeof v) == 0;
  };
  for (int k = 0; k < 20000; ++k) {
    std::uint64_t bits = rng();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    if (!std::isfinite(d) || std::fpclassify(d) == FP_SUBNORMAL) continue;
    CHECK(round_trip(d));
    float f = static_cast<float>(rng() % 2000000) / 1000.0f - 1000.0f;
    CHECK(round_trip(f));
  }
  for (double d : {DBL_MAX, -DBL_MAX, DBL_MIN, 1765800000.123456, 1.0 / 30.0}) CHECK(round_trip(d));
  for (float f : {FLT_MAX, FLT_MIN, 1.0f / 3.0f, -0.0f}) CHECK(round_trip(f));
}
