// Counters that every report parser keeps: bad input is counted, never thrown.
#pragma once

#include <cstdint>

namespace deixis::devices {

/// Why a report (or part of one) was rejected.
enum class ParseError : std::uint8_t {
  none = 0,
  truncated,      ///< shorter than its layout
  oversized,      ///< longer than any valid report of that id
  wrong_id,       ///< first byte is not a report id this parser handles
  bad_field,      ///< a field is out of its valid range (e.g. a length past the payload)
  unknown_event,  ///< an event type whose size is unknown, so the rest cannot be read
};

const char* to_string(ParseError e);

/// Running totals for one parser instance.
struct ParseStats {
  std::uint64_t accepted = 0;  ///< reports fully decoded
  std::uint64_t rejected = 0;  ///< reports (or messages) dropped with an error
  ParseError last_error = ParseError::none;

  void reject(ParseError e) {
    ++rejected;
    last_error = e;
  }
};

}  // namespace deixis::devices
