#pragma once
// The readable JSON weights format (weights/README.md): format name and
// version, hand, architecture sizes, parameter count, and named tensors with
// shapes and row-major data. Needs nlohmann-json.
#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../io/json_text.hpp"
#include "assemble.hpp"
#include "format_header.hpp"
#include "tensor_layout.hpp"

namespace deixis::weights {

inline constexpr const char* kJsonFormatName = "deixis-weights";

/// Parses a JSON weights document. `source` names it in errors, which also
/// name the key or tensor (its name and index) and the problem.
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
    if (!ok) return load_error(source, "unknown key '" + printable(it.key()) + "'");
  }
  // The optional fields have one type each, so a misplaced value is not carried along.
  if (auto a = doc.find("about"); a != doc.end() && !a->is_string())
    return load_error(source, "\"about\" must be a string (free text)");
  if (auto p = doc.find("provenance"); p != doc.end() && !p->is_object())
    return load_error(source, "\"provenance\" must be an object");
  const auto string_at = [&](const char* key) -> std::string {
    auto it = doc.find(key);
    return it != doc.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  if (string_at("format") != kJsonFormatName)
    return load_error(source, std::string("\"format\" is not \"") + kJsonFormatName + "\"");
  auto version = doc.find("version");
  // Compared as JSON values: a huge number must not wrap onto 1.
  if (version == doc.end() || !version->is_number_integer() || *version != nlohmann::json(kFormatVersion))
    return load_error(source, "\"version\" is " + (version == doc.end() ? std::string("missing") : printable(version->dump())) +
                                  ", this build reads " + std::to_string(kFormatVersion));
  const std::string hand_name = string_at("handedness");
  if (hand_name != "right" && hand_name != "left")
    return load_error(source, "\"handedness\" must be \"right\" or \"left\"");
  auto arch = doc.find("architecture");
  if (arch == doc.end() || !arch->is_object()) return load_error(source, "\"architecture\" is missing");
  for (const ArchitectureField& f : kArchitecture) {
    auto v = arch->find(std::string(f.name));
    if (v == arch->end() || !v->is_number_integer())
      return load_error(source, "architecture." + std::string(f.name) + " is missing or not a whole number");
    if (*v != nlohmann::json(f.value))
      return load_error(source, "architecture." + std::string(f.name) + " = " + printable(v->dump()) +
                                    ", this network has " + std::to_string(f.value));
  }
  for (auto it = arch->begin(); it != arch->end(); ++it) {
    bool known = false;
    for (const ArchitectureField& f : kArchitecture) known = known || it.key() == f.name;
    if (!known) return load_error(source, "architecture has an unknown field '" + printable(it.key()) + "'");
  }
  auto count = doc.find("parameter_count");
  if (count != doc.end() && (!count->is_number_integer() || *count != nlohmann::json(kParameterCount)))
    return load_error(source, "\"parameter_count\" is " + printable(count->dump()) + ", the network has " +
                                  std::to_string(kParameterCount));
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
    const std::string what = where + " ('" + printable(t.name) + "')";
    for (auto k = item.begin(); k != item.end(); ++k)
      if (k.key() != "name" && k.key() != "shape" && k.key() != "data")
        return load_error(source, what + " has an unknown key '" + printable(k.key()) + "' (name, shape, data)");
    if (shape == item.end() || !shape->is_array()) return load_error(source, what + " has no \"shape\"");
    if (shape->empty() || shape->size() > 3) return load_error(source, what + " has a \"shape\" of rank " + std::to_string(shape->size()) + " (1 to 3)");
    for (std::size_t k = 0; k < shape->size(); ++k) {
      const json& d = (*shape)[k];
      // Read as signed, 2^64-1 would be -1: negatives are told apart first.
      const bool positive = d.is_number_unsigned() || (d.is_number_integer() && d.get<long long>() > 0);
      if (!positive || d.get<unsigned long long>() < 1 || d.get<unsigned long long>() > 4096)
        return load_error(source, what + " shape[" + std::to_string(k) + "] = " + printable(d.dump()) +
                                      " is not a dimension (1 to 4096)");
      t.shape.push_back(static_cast<int>(d.get<unsigned long long>()));
    }
    if (data == item.end() || !data->is_array()) return load_error(source, what + " has no \"data\"");
    t.data.reserve(data->size());
    for (std::size_t k = 0; k < data->size(); ++k) {
      const json& v = (*data)[k];
      if (!v.is_number()) return load_error(source, what + " data[" + std::to_string(k) + "] is not a number");
      // Converting a double beyond float's range is undefined behaviour: refuse it first.
      const double x = v.get<double>();
      if (!(std::fabs(x) <= static_cast<double>(FLT_MAX)))
        return load_error(source, what + " data[" + std::to_string(k) + "] = " + printable(v.dump()) +
                                      " is out of range for a 32-bit float (beyond +-3.4e38)");
      t.data.push_back(static_cast<float>(x));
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
