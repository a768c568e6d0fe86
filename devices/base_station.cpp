#include "base_station.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "io/file_io.hpp"

namespace deixis::devices {

namespace {

// libsurvive's configuration: JSON-like entries, braces optional at the top,
// commas optional between entries. Values are strings, arrays of values, or
// objects; numbers appear as strings or bare.
struct Value {
  enum class Kind { scalar, array, object } kind = Kind::scalar;
  std::string text;
  std::vector<Value> items;
  std::vector<std::pair<std::string, Value>> members;
  int line = 0;
};

class Reader {
 public:
  explicit Reader(const std::string& t) : t_(t) {}

  Status entries(std::vector<std::pair<std::string, Value>>& out, char close) {
    for (;;) {
      skip();
      if (at_end()) return close ? fail("missing '}'") : Status::ok();
      if (t_[i_] == close) {
        ++i_;
        return Status::ok();
      }
      if (t_[i_] == ',') {
        ++i_;
        continue;
      }
      if (!close && t_[i_] == '{' && out.empty() && depth_ == 0) {  // optional enclosing braces
        ++i_;
        ++depth_;
        Status s = entries(out, '}');
        --depth_;
        if (!s) return s;
        continue;
      }
      std::string key;
      if (Status s = string(key); !s) return s;
      skip();
      if (at_end() || t_[i_] != ':') return fail("expected ':' after \"" + key + "\"");
      ++i_;
      Value v;
      if (Status s = value(v); !s) return s;
      out.emplace_back(std::move(key), std::move(v));
    }
  }

 private:
  bool at_end() const { return i_ >= t_.size(); }
  Status fail(const std::string& what) const { return Status::error("line " + std::to_string(line_) + ": " + what); }
  void skip() {
    while (!at_end() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\r' || t_[i_] == '\n')) {
      if (t_[i_] == '\n') ++line_;
      ++i_;
    }
  }
  Status string(std::string& out) {
    skip();
    if (at_end() || t_[i_] != '"') return fail("expected a quoted key or value");
    const std::size_t start = ++i_;
    while (!at_end() && t_[i_] != '"' && t_[i_] != '\n') ++i_;
    if (at_end() || t_[i_] != '"') return fail("unterminated string");
    out = t_.substr(start, i_ - start);
    ++i_;
    return Status::ok();
  }
  Status value(Value& v) {
    skip();
    v.line = line_;
    if (at_end()) return fail("missing value");
    if (++depth_ > 8) return fail("nested too deeply");
    Status s;
    if (t_[i_] == '"') {
      s = string(v.text);
    } else if (t_[i_] == '[') {
      v.kind = Value::Kind::array;
      ++i_;
      for (;;) {
        skip();
        if (at_end()) {
          s = fail("missing ']'");
          break;
        }
        if (t_[i_] == ']') {
          ++i_;
          break;
        }
        if (t_[i_] == ',') {
          ++i_;
          continue;
        }
        Value item;
        if (s = value(item); !s) break;
        v.items.push_back(std::move(item));
      }
    } else if (t_[i_] == '{') {
      v.kind = Value::Kind::object;
      ++i_;
      s = entries(v.members, '}');
    } else {
      const std::size_t start = i_;
      while (!at_end() && std::string(",]}\n\r \t").find(t_[i_]) == std::string::npos) ++i_;
      v.text = t_.substr(start, i_ - start);
      if (v.text.empty()) s = fail("unexpected '" + std::string(1, t_[i_]) + "'");
    }
    --depth_;
    return s;
  }

  const std::string& t_;
  std::size_t i_ = 0;
  int line_ = 1;
  int depth_ = 0;
};

bool to_number(const Value& v, double& out) {
  if (v.kind != Value::Kind::scalar || v.text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(v.text.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}

const Value* member(const Value& obj, const std::string& key) {
  for (const auto& m : obj.members)
    if (m.first == key) return &m.second;
  return nullptr;
}

Status numbers(const Value& obj, const std::string& station, const std::string& key, std::size_t n, double* out,
               bool& present) {
  const Value* v = member(obj, key);
  present = v != nullptr;
  if (!v) return Status::ok();
  const std::string where = "line " + std::to_string(v->line) + ": " + station + "." + key;
  if (v->kind != Value::Kind::array || v->items.size() != n)
    return Status::error(where + ": expected " + std::to_string(n) + " numbers");
  for (std::size_t k = 0; k < n; ++k)
    if (!to_number(v->items[k], out[k])) return Status::error(where + "[" + std::to_string(k) + "] is not a finite number");
  return Status::ok();
}

Status parse_station(const std::string& name, const Value& obj, BaseStation& s) {
  const std::string where = "line " + std::to_string(obj.line) + ": " + name;
  if (obj.kind != Value::Kind::object) return Status::error(where + " is not an object");
  // "lighthouseN" (digits only, checked by the caller) gives the index unless
  // "index" says otherwise; both are checked before any conversion to int
  // (a number beyond int is undefined behaviour, found by fuzz_base_stations).
  const std::string digits = name.substr(10);
  int number = 0;
  for (char c : digits.substr(0, 4)) number = number * 10 + (c - '0');
  if (number > 255) return Status::error(where + ": station number beyond 255");
  s.index = number;
  double x = 0;
  if (const Value* v = member(obj, "index"); v && to_number(*v, x)) {
    if (x < 0 || x > 255) return Status::error(where + ".index is not a number 0..255");
    s.index = static_cast<int>(x);
  }
  if (const Value* v = member(obj, "mode")) {
    if (!to_number(*v, x) || x < 0 || x > 255) return Status::error(where + ".mode is not a number 0..255");
    s.channel = static_cast<int>(x);
  }
  if (const Value* v = member(obj, "id")) {
    // Written signed or unsigned depending on the libsurvive version.
    if (!to_number(*v, x) || x < -2147483648.0 || x > 4294967295.0)
      return Status::error(where + ".id is not a 32-bit number");
    s.id = static_cast<std::uint32_t>(static_cast<std::int64_t>(x) & 0xffffffffll);
  }
  double pose[7];
  bool present = false;
  if (Status st = numbers(obj, name, "pose", 7, pose, present); !st) return st;
  bool position_set = true;
  if (const Value* v = member(obj, "PositionSet"); v && to_number(*v, x)) position_set = x != 0;
  if (present && position_set) {
    Eigen::Quaterniond q(pose[3], pose[4], pose[5], pose[6]);  // stored w x y z
    if (!(q.norm() > 0.5 && q.norm() < 1.5)) return Status::error(where + ".pose: quaternion is not near unit length");
    s.station_world.rotation = q.normalized();
    s.station_world.position = {pose[0], pose[1], pose[2]};
    s.has_pose = true;
  }
  static const char* const keys[] = {"fcalphase",  "fcaltilt",      "fcalcurve",   "fcalgibpha",
                                     "fcalgibmag", "fcalogeephase", "fcalogeemag"};
  int found = 0;
  for (int k = 0; k < 7; ++k) {
    double two[2] = {0, 0};
    if (Status st = numbers(obj, name, keys[k], 2, two, present); !st) return st;
    if (!present) continue;
    ++found;
    for (std::size_t axis = 0; axis < 2; ++axis) {
      SweepCalibration& c = s.calibration[axis];
      double* fields[] = {&c.phase,           &c.tilt,       &c.curve,         &c.gibbous_phase,
                          &c.gibbous_magnitude, &c.ogee_phase, &c.ogee_magnitude};
      *fields[k] = two[axis];
    }
  }
  bool ootx_set = found > 0;
  if (const Value* v = member(obj, "OOTXSet"); v && to_number(*v, x)) ootx_set = ootx_set && x != 0;
  s.has_calibration = ootx_set;
  return Status::ok();
}

}  // namespace

Result<std::vector<BaseStation>> parse_libsurvive_config(const std::string& text) {
  Result<std::vector<BaseStation>> out;
  std::vector<std::pair<std::string, Value>> top;
  Reader reader(text);
  if (Status s = reader.entries(top, 0); !s) {
    out.status = s;
    return out;
  }
  for (const auto& [key, v] : top) {
    if (key.rfind("lighthouse", 0) != 0 || key.size() <= 10 ||
        key.find_first_not_of("0123456789", 10) != std::string::npos)
      continue;
    BaseStation s;
    if (Status st = parse_station(key, v, s); !st) {
      out.status = st;
      return out;
    }
    out.value.push_back(s);
  }
  std::sort(out.value.begin(), out.value.end(),
            [](const BaseStation& a, const BaseStation& b) { return a.index < b.index; });
  return out;
}

Result<std::vector<BaseStation>> load_libsurvive_config(const std::string& path) {
  std::string text;
  if (Status s = deixis::read_file(path, text, std::size_t(1) << 20); !s) return {{}, s};
  Result<std::vector<BaseStation>> r = parse_libsurvive_config(text);
  r.status = r.status.prefixed(path + ": ");
  return r;
}

const BaseStation* find_station(const std::vector<BaseStation>& stations, int channel) {
  for (const BaseStation& s : stations)
    if (s.channel == channel) return &s;
  return nullptr;
}

}  // namespace deixis::devices
