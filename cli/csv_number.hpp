#pragma once
// Numbers in the CLI's CSV files and options, in and out. In: plain decimal
// text only ([+-]digits[.digits][e[+-]digits]), told apart from every near
// miss so a message can say what is wrong: hexadecimal, inf/nan, too large
// for a double, too small (rounds to zero or to a subnormal), too long, or
// not a number at all. Out: the shortest text that reads back to the same
// float or double (std::to_chars), so nothing is lost in a round trip
// (Unix-epoch times keep their sub-millisecond digits). Locale-independent,
// no allocation beyond the caller's string.
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

namespace deixis::cli {

enum class NumberProblem {
  none,
  empty,
  not_a_number,
  hexadecimal,
  not_finite,  ///< inf, infinity, nan (any case, any sign)
  overflow,    ///< beyond the largest double
  underflow,   ///< nonzero but rounds to zero
  subnormal,   ///< nonzero and below the smallest normal double (2.2e-308)
  too_long,
};

/// A cell longer than this is refused: no measurement needs more digits.
inline constexpr std::size_t kMaxNumberChars = 64;

namespace detail {
inline bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }
inline bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  return true;
}
}  // namespace detail

/// Parses `text` (already trimmed) into `out`; `none` on success.
inline NumberProblem parse_decimal(std::string_view text, double& out) noexcept {
  if (text.empty()) return NumberProblem::empty;
  if (text.size() > kMaxNumberChars) return NumberProblem::too_long;
  std::string_view body = text;
  if (body[0] == '+' || body[0] == '-') body.remove_prefix(1);
  if (detail::iequals(body, "inf") || detail::iequals(body, "infinity") || detail::iequals(body, "nan"))
    return NumberProblem::not_finite;
  if (body.size() > 1 && body[0] == '0' && (body[1] == 'x' || body[1] == 'X')) return NumberProblem::hexadecimal;
  // The grammar, checked by hand: from_chars alone would stop early and leave the rest unread.
  std::size_t i = 0, mantissa_digits = 0;
  while (i < body.size() && detail::is_digit(body[i])) ++i, ++mantissa_digits;
  if (i < body.size() && body[i] == '.') {
    ++i;
    while (i < body.size() && detail::is_digit(body[i])) ++i, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return NumberProblem::not_a_number;
  if (i < body.size() && (body[i] == 'e' || body[i] == 'E')) {
    ++i;
    if (i < body.size() && (body[i] == '+' || body[i] == '-')) ++i;
    std::size_t exponent_digits = 0;
    while (i < body.size() && detail::is_digit(body[i])) ++i, ++exponent_digits;
    if (exponent_digits == 0) return NumberProblem::not_a_number;
  }
  if (i != body.size()) return NumberProblem::not_a_number;
  // from_chars takes no '+'; the sign is put back by hand.
  const char* first = text[0] == '+' ? text.data() + 1 : text.data();
  const auto r = std::from_chars(first, text.data() + text.size(), out, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range || r.ec == std::errc()) {
    if (r.ec == std::errc::result_out_of_range) {
      // Tell overflow from underflow: strtod on a bounded copy (this is the error path only).
      char copy[kMaxNumberChars + 1];
      text.copy(copy, text.size());
      copy[text.size()] = '\0';
      const double v = std::strtod(copy, nullptr);
      if (std::isinf(v)) return NumberProblem::overflow;
      return v == 0.0 ? NumberProblem::underflow : NumberProblem::subnormal;
    }
    if (r.ptr != text.data() + text.size()) return NumberProblem::not_a_number;
    if (!std::isfinite(out)) return NumberProblem::overflow;
    if (std::fpclassify(out) == FP_SUBNORMAL) return NumberProblem::subnormal;
    return NumberProblem::none;
  }
  return NumberProblem::not_a_number;
}

/// What is wrong with `shown` (the cell as printable text, quotes added here).
inline std::string number_problem_text(NumberProblem p, const std::string& shown) {
  const std::string q = "'" + shown + "'";
  switch (p) {
    case NumberProblem::none: return q + " is a number";
    case NumberProblem::empty: return q + " is not a number (the cell is empty)";
    case NumberProblem::not_a_number: return q + " is not a number";
    case NumberProblem::hexadecimal: return q + " is hexadecimal; numbers are decimal only";
    case NumberProblem::not_finite: return q + " is not finite";
    case NumberProblem::overflow: return q + " is out of range: too large for a double";
    case NumberProblem::underflow: return q + " is out of range: too small for a double (it rounds to 0; write 0)";
    case NumberProblem::subnormal:
      return q + " is out of range: below the smallest normal double, 2.2e-308 (write 0)";
    case NumberProblem::too_long:
      return "a number of more than " + std::to_string(kMaxNumberChars) + " characters";
  }
  return q + " is not a number";
}

/// Appends "," and the shortest text that reads back as `v` exactly.
inline void append_cell(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out += ',';
  out.append(buf, r.ptr);
}
inline void append_cell(std::string& out, double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out += ',';
  out.append(buf, r.ptr);
}

/// True when `cell` is a plain decimal number (the options' parser).
inline bool parse_number(const std::string& cell, double& out) noexcept {
  return parse_decimal(cell, out) == NumberProblem::none;
}

}  // namespace deixis::cli
