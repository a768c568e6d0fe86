#pragma once
// The built-in default model: the project's own trained weights
// (weights/deixis-default.bin), compiled in as a byte array by
// weights/embed.py so that no file is needed at run time.
#include "binary_format.hpp"

#if defined(__has_include)
#if __has_include("default_weights_data.hpp")
#include "default_weights_data.hpp"
#define DEIXIS_HAS_DEFAULT_WEIGHTS 1
#endif
#endif

namespace deixis::weights {

inline constexpr bool has_default_model() noexcept {
#ifdef DEIXIS_HAS_DEFAULT_WEIGHTS
  return true;
#else
  return false;
#endif
}

/// Parses the embedded image (checked like any file: magic, CRC, names,
/// shapes, values). Call once and share the result.
inline LoadResult load_default_model() {
#ifdef DEIXIS_HAS_DEFAULT_WEIGHTS
  return parse_binary_weights(kDefaultModelBinary, sizeof(kDefaultModelBinary), "built-in default weights");
#else
  return load_error("built-in default weights", "this build has none; pass a weights file");
#endif
}

}  // namespace deixis::weights
