#pragma once
// The readable JSON weights format (weights/README.md): format name and
// version, hand, architecture sizes, parameter count, and named tensors with
// shapes and row-major data. Needs nlohmann-json.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../io/json_text.hpp"
#include "assemble.hpp"
#include "format_header.hpp"
#include "tensor_layout.hpp"

namespace deixis::weights {

inline constexpr const char* kJsonFormatName = "deixis-weights";

/// Parses a JSON weights document. `source` names it in errors.
inline LoadResult parse_json_weights(const std::string& text, const std::string& source) {
  using nlohmann::json;
  json doc;
  JsonLimits limits;
  limits.max_depth = 8;  // the format nests four levels
  if (const Status parsed = parse_json_text(text, source, doc, limits); !parsed) {
    LoadResult r;
    r.error = parsed.message();
    return r;
  }
  if (!doc.is_object()) return load_error(source, "top level is not a JSON object");
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    static const char* known[] = {"format", "version", "handedness", "architecture", "parameter_count",
                                  "tensors", "about", "provenance"};
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) return load_error(source, "unknown key '" + it.key() + "'");
  }
  const auto string_at = [&](const char* key) -> std::string {
    auto it = doc.find(key);
    return it != doc.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  if (string_at("format") != kJsonFormatName)
    return load_error(source, std::string("\"format\" is not \"") + kJsonFormatName + "\"");
  auto version = doc.find("version");
  if (version == doc.end() || !version->is_number_integer() || version->get<long long>() != kFormatVersion)
    return load_error(source, "\"version\" is missing or not " + std::to_string(kFormatVersion));
  const std::string hand_name = string_at("handedness");
  if (hand_name != "right" && hand_name != "left")
    return load_error(source, "\"handedness\" must be \"right\" or \"left\"");
  auto arch = doc.find("architecture");
  if (arch == doc.end() || !arch->is_object()) return load_error(source, "\"architecture\" is missing");
  for (const ArchitectureField& f : kArchitecture) {
    auto v = arch->find(std::string(f.name));
    if (v == arch->end() || !v->is_number_integer())
      return load_error(source, "architecture." + std::string(f.name) + " is missing");
    if (v->get<long long>() != f.value)
      return load_error(source, "architecture." + std::string(f.name) + " = " + std::to_string(v->get<long long>()) +
                                    ", this network has " + std::to_string(f.value));
  }
  if (arch->size() != kArchitecture.size()) return load_error(source, "architecture has unknown fields");
  auto count = doc.find("parameter_count");
  if (count != doc.end() && (!count->is_number_integer() || count->get<long long>() != kParameterCount))
    return load_error(source, "\"parameter_count\" is not " + std::to_string(kParameterCount));
  auto list = doc.find("tensors");
  if (list == doc.end() || !list->is_array()) return load_error(source, "\"tensors\" is missing or not an array");
  std::vector<NamedTensor> tensors;
  tensors.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& item = (*list)[i];
    const std::string where = "tensors[" + std::to_string(i) + "]";
    if (!item.is_object()) return load_error(source, where + " is not an object");
    auto name = item.find("name");
    auto shape = item.find("shape");
    auto data = item.find("data");
    if (name == item.end() || !name->is_string()) return load_error(source, where + " has no \"name\"");
    NamedTensor t;
    t.name = name->get<std::string>();
    const std::string what = where + " ('" + t.name + "')";
    if (item.size() != 3) return load_error(source, what + " has keys other than name, shape, data");
    if (shape == item.end() || !shape->is_array()) return load_error(source, what + " has no \"shape\"");
    for (const json& d : *shape) {
      if (!d.is_number_integer() || d.get<long long>() < 1 || d.get<long long>() > 4096)
        return load_error(source, what + " has a bad dimension in \"shape\"");
      t.shape.push_back(static_cast<int>(d.get<long long>()));
    }
    if (data == item.end() || !data->is_array()) return load_error(source, what + " has no \"data\"");
    t.data.reserve(data->size());
    for (std::size_t k = 0; k < data->size(); ++k) {
      const json& v = (*data)[k];
      if (!v.is_number()) return load_error(source, what + " data[" + std::to_string(k) + "] is not a number");
      t.data.push_back(v.get<float>());
    }
    tensors.push_back(std::move(t));
  }
  return assemble_model(tensors, hand_name == "right" ? Hand::right : Hand::left, source);
}

/// The JSON document of a model; floats printed with 9 significant digits,
/// enough to read back bit for bit.
inline std::string json_weights_text(const ModelWeights& model, const std::string& about = {}) {
  ModelWeights copy = model;  // tensor_views needs a mutable model; reading only
  const auto views = tensor_views(copy);
  std::string s = "{\n  \"format\": \"" + std::string(kJsonFormatName) + "\",\n  \"version\": " +
                  std::to_string(kFormatVersion) + ",\n  \"handedness\": \"" +
                  (model.trained_hand == Hand::right ? "right" : "left") + "\",\n  \"architecture\": {";
  for (std::size_t k = 0; k < kArchitecture.size(); ++k)
    s += std::string(k ? ", " : "") + "\"" + std::string(kArchitecture[k].name) + "\": " +
         std::to_string(kArchitecture[k].value);
  s += "},\n  \"parameter_count\": " + std::to_string(kParameterCount) + ",\n";
  if (!about.empty()) s += "  \"about\": " + nlohmann::json(about).dump() + ",\n";
  s += "  \"tensors\": [\n";
  char buf[32];
  for (std::size_t i = 0; i < views.size(); ++i) {
    const TensorView& v = views[i];
    s += "    {\"name\": \"" + std::string(v.name) + "\", \"shape\": " + shape_string(v) + ", \"data\": [";
    for (int k = 0; k < v.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v.at(k)));
      s += (k ? ", " : "") + std::string(buf);
    }
    s += i + 1 < views.size() ? "]},\n" : "]}\n";
  }
  s += "  ]\n}\n";
  return s;
}

}  // namespace deixis::weights
