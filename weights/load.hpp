#pragma once
// Loading a weights file of either format, told apart by content.
#include <string>
#include <vector>

#include "binary_format.hpp"
#include "file_io.hpp"
#include "json_format.hpp"

namespace deixis::weights {

inline LoadResult load_weights_file(const std::string& path) {
  std::vector<unsigned char> bytes;
  std::string error;
  if (!read_file_bytes(path, bytes, error)) {
    LoadResult r;
    r.error = error;
    return r;
  }
  if (has_binary_magic(bytes.data(), bytes.size())) return parse_binary_weights(bytes.data(), bytes.size(), path);
  std::size_t k = 0;
  while (k < bytes.size() && (bytes[k] == ' ' || bytes[k] == '\t' || bytes[k] == '\n' || bytes[k] == '\r')) ++k;
  if (k < bytes.size() && bytes[k] == '{')
    return parse_json_weights(std::string(bytes.begin(), bytes.end()), path);
  return load_error(path, "neither a deixis JSON nor a deixis binary weights file");
}

inline bool save_binary_weights(const ModelWeights& model, const std::string& path, std::string& error) {
  const auto image = binary_weights_image(model);
  return write_file_atomically(path, image.data(), image.size(), error);
}

inline bool save_json_weights(const ModelWeights& model, const std::string& path, std::string& error) {
  const std::string text = json_weights_text(model);
  return write_file_atomically(path, text.data(), text.size(), error);
}

}  // namespace deixis::weights
