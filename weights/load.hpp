#pragma once
// Loading a weights file of either format, told apart by content.
#include <string>
#include <vector>

#include "binary_format.hpp"
#include "../io/file_io.hpp"
#include "json_format.hpp"

namespace deixis::weights {

inline LoadResult load_weights_file(const std::string& path) {
  std::vector<unsigned char> bytes;
  if (const Status read = read_file(path, bytes); !read) {
    LoadResult r;
    r.error = read.message();
    return r;
  }
  if (has_binary_magic(bytes.data(), bytes.size())) return parse_binary_weights(bytes.data(), bytes.size(), path);
  std::size_t k = 0;
  while (k < bytes.size() && (bytes[k] == ' ' || bytes[k] == '\t' || bytes[k] == '\n' || bytes[k] == '\r')) ++k;
  if (k < bytes.size() && bytes[k] == '{')
    return parse_json_weights(std::string(bytes.begin(), bytes.end()), path);
  return load_error(path, "neither a deixis JSON nor a deixis binary weights file");
}

inline Status save_binary_weights(const ModelWeights& model, const std::string& path) {
  const auto image = binary_weights_image(model);
  return write_file_atomically(path, image.data(), image.size());
}

inline Status save_json_weights(const ModelWeights& model, const std::string& path) {
  return write_file_atomically(path, json_weights_text(model));
}

}  // namespace deixis::weights
