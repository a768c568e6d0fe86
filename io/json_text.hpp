#pragma once
// JSON text to a document, strictly and without exceptions, for every JSON
// file deixis reads (weights, skeletons, rooms, rigs, configs). Beyond plain
// nlohmann-json: a duplicate key is an error (not "last one wins"), nesting
// deeper than a limit is refused before it costs memory, a number that
// overflows a double is refused ("out of range"), and every error names the
// source, line and column in printable text. Needs nlohmann-json (its SAX
// interface); the includer links it.
#include <cstddef>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "printable_text.hpp"
#include "status.hpp"

namespace deixis {

/// Limits of parse_json_text; the defaults cover every file format of deixis.
struct JsonLimits {
  int max_depth = 32;                          ///< nested objects/arrays
  std::size_t max_bytes = std::size_t(64) << 20;
};

/// "line L, column C" (1-based) of a byte offset in `text`.
inline std::string text_position(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

namespace detail {

// Walks the text for nlohmann's lexer and remembers the last byte it read, so
// that an error of ours (duplicate key, depth) can name its line and column.
struct TrackingIterator {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  const char* at = nullptr;
  const char** last_read = nullptr;

  reference operator*() const {
    *last_read = at;
    return *at;
  }
  TrackingIterator& operator++() {
    ++at;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++at;
    return old;
  }
  bool operator==(const TrackingIterator& o) const { return at == o.at; }
  bool operator!=(const TrackingIterator& o) const { return at != o.at; }
};

// A SAX handler building the document, with the checks above. nlohmann's
// parser reports its own errors (syntax, number overflow) to parse_error
// with the byte offset, and never throws when the handler returns false.
class StrictJsonBuilder {
 public:
  using json = nlohmann::json;
  StrictJsonBuilder(json& root, int max_depth) : root_(root), max_depth_(max_depth) {}

  bool null() { return put(nullptr); }
  bool boolean(bool v) { return put(v); }
  bool number_integer(json::number_integer_t v) { return put(v); }
  bool number_unsigned(json::number_unsigned_t v) { return put(v); }
  bool number_float(json::number_float_t v, const json::string_t&) { return put(v); }
  bool string(json::string_t& v) { return put(v); }
  bool binary(json::binary_t&) { return fail("binary values are not JSON text"); }
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& k) {
    json& object = *stack_.back();
    if (object.contains(k)) return fail("duplicate key '" + printable(k) + "'");
    key_ = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) {
    error_position_ = position;
    // nlohmann's message starts "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    std::string what = e.what();
    const std::size_t colon = what.find(": ");
    message_ = colon == std::string::npos ? what : what.substr(colon + 2);
    if (e.id == 406) {
      // "[json.exception.out_of_range.406] number overflow parsing '1e400'"
      const std::size_t q = what.find('\'');
      const std::string number = q == std::string::npos ? std::string() : what.substr(q + 1, what.size() - q - 2);
      message_ = "number " + printable(number) + " is out of range (beyond +-1.8e308, the largest double)";
      out_of_range_ = true;
    }
    return false;
  }

  const std::string& message() const noexcept { return message_; }
  std::size_t error_position() const noexcept { return error_position_; }
  bool own_error() const noexcept { return own_error_; }
  bool out_of_range() const noexcept { return out_of_range_; }

 private:
  bool put(json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return true;
    }
    json& top = *stack_.back();
    if (top.is_object()) {
      top[key_] = std::move(v);
    } else {
      top.push_back(std::move(v));
    }
    return true;
  }
  json* slot_for(json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json& top = *stack_.back();
    if (top.is_object()) {
      top[key_] = std::move(v);
      return &top[key_];
    }
    top.push_back(std::move(v));
    return &top.back();
  }
  bool open(json v) {
    if (static_cast<int>(stack_.size()) >= max_depth_)
      return fail("nested deeper than " + std::to_string(max_depth_) + " levels");
    stack_.push_back(slot_for(std::move(v)));
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }
  bool fail(std::string m) {
    own_error_ = true;
    message_ = std::move(m);
    return false;
  }

  json& root_;
  int max_depth_;
  std::vector<json*> stack_;
  std::string key_;
  std::string message_;
  std::size_t error_position_ = 0;
  bool own_error_ = false;
  bool out_of_range_ = false;
};

}  // namespace detail

/// Parses `text`; `source` (a file name) begins every error message.
inline Status parse_json_text(const std::string& text, const std::string& source, nlohmann::json& out,
                              const JsonLimits& limits = {}) {
  if (text.size() > limits.max_bytes)
    return Status::error(source + ": larger than the limit of " + std::to_string(limits.max_bytes) + " bytes");
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF && static_cast<unsigned char>(text[1]) == 0xBB &&
      static_cast<unsigned char>(text[2]) == 0xBF)
    return Status::error(source + ": starts with a UTF-8 byte-order mark; save it without one");
  nlohmann::json doc;
  detail::StrictJsonBuilder builder(doc, limits.max_depth);
  // The lexer reads byte by byte; our checks run as each event arrives.
  const char* last_read = text.data();
  const detail::TrackingIterator first{text.data(), &last_read}, last{text.data() + text.size(), &last_read};
  const bool ok = nlohmann::json::sax_parse(first, last, &builder, nlohmann::json::input_format_t::json, true);
  if (!ok) {
    if (builder.own_error())
      return Status::error(source + ": " + text_position(text, static_cast<std::size_t>(last_read - text.data())) +
                           ": " + builder.message());
    const std::size_t at = builder.error_position() > 0 ? builder.error_position() - 1 : 0;
    if (builder.out_of_range()) return Status::error(source + ": " + text_position(text, at) + ": " + builder.message());
    return Status::error(source + ": " + text_position(text, at) + ": not valid JSON: " + printable(builder.message(), 160));
  }
  out = std::move(doc);
  return Status::ok();
}

}  // namespace deixis
