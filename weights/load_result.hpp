#pragma once
// What loading a weights file gives: a complete, checked model or a message.
#include <memory>
#include <string>

#include "../engine/model.hpp"
#include "../io/status.hpp"

namespace deixis::weights {

/// Either `model` is set (complete, immutable, shareable across threads) or
/// `error` says which file and what is wrong with it. Never half-loaded.
struct LoadResult {
  std::shared_ptr<const ModelWeights> model;
  std::string error;
  explicit operator bool() const noexcept { return model != nullptr; }
  /// The same outcome in the library's one convention (io/status.hpp).
  Status status() const { return model ? Status::ok() : Status::error(error); }
};

inline LoadResult load_error(const std::string& source, const std::string& what) {
  LoadResult r;
  r.error = source + ": " + what;
  return r;
}

}  // namespace deixis::weights
