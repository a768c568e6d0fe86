#include "vive_config.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "../io/json_text.hpp"
#include <zlib.h>

namespace deixis::devices {

ConfigAssembler::Step ConfigAssembler::add_chunk(ByteView r, ParseError* error) {
  auto fail = [&](ParseError e) {
    if (error) *error = e;
    return Step::failed;
  };
  if (done_) return Step::done;
  if (r.size < 2) return fail(ParseError::truncated);
  if (r[0] != 0x11) return fail(ParseError::wrong_id);
  if (r.size > 65) return fail(ParseError::oversized);
  const std::size_t n = r[1];
  if (n == 0) {
    done_ = true;
    return Step::done;
  }
  if (2 + n > r.size) return fail(ParseError::bad_field);
  if (compressed_.size() + n > kMaxCompressedBytes) return fail(ParseError::oversized);
  compressed_.insert(compressed_.end(), r.data + 2, r.data + 2 + n);
  if (error) *error = ParseError::none;
  return Step::need_more;
}

std::string inflate_zlib(ByteView in, std::string& out, std::size_t max_out) {
  out.clear();
  if (in.size == 0) return "empty configuration stream";
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) return "zlib initialisation failed";
  zs.next_in = const_cast<Bytef*>(in.data);
  zs.avail_in = static_cast<uInt>(in.size);
  char buf[16384];
  int rc = Z_OK;
  while (rc == Z_OK) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof(buf);
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) break;
    out.append(buf, sizeof(buf) - zs.avail_out);
    if (out.size() > max_out) {
      inflateEnd(&zs);
      return "configuration inflates to more than " + std::to_string(max_out) + " bytes";
    }
    if (rc == Z_OK && zs.avail_in == 0 && zs.avail_out != 0) {
      rc = Z_BUF_ERROR;
      break;
    }
  }
  const std::size_t consumed = in.size - zs.avail_in;
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) {
    return std::string("configuration zlib stream is ") +
           (rc == Z_BUF_ERROR ? "truncated" : "corrupt") + " (at byte " + std::to_string(consumed) + " of " +
           std::to_string(in.size) + ")";
  }
  return {};
}

namespace {

using nlohmann::json;

bool read_vec3(const json& j, Eigen::Vector3d& v) {
  if (!j.is_array() || j.size() != 3) return false;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number()) return false;
    const double x = j[i].get<double>();
    if (!std::isfinite(x)) return false;
    v[static_cast<Eigen::Index>(i)] = x;
  }
  return true;
}

bool read_vec3_list(const json& j, std::vector<Eigen::Vector3d>& out) {
  if (!j.is_array()) return false;
  out.clear();
  for (const auto& e : j) {
    Eigen::Vector3d v;
    if (!read_vec3(e, v)) return false;
    out.push_back(v);
  }
  return true;
}

std::string string_or_empty(const json& obj, const char* key) {
  auto it = obj.find(key);
  if (it != obj.end() && it->is_string()) return it->get<std::string>();
  return {};
}

}  // namespace

std::optional<ViveConfig> parse_config_json(const std::string& text, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return std::optional<ViveConfig>{};
  };
  // Strict JSON (io/json_text.hpp): no duplicate keys, at most 16 levels (the format has 4).
  json j;
  JsonLimits limits;
  limits.max_depth = 16;
  limits.max_bytes = std::size_t(1) << 20;
  if (const Status parsed = parse_json_text(text, "configuration", j, limits); !parsed) return fail(parsed.message());
  if (!j.is_object()) return fail("configuration JSON is not an object");

  ViveConfig c;
  c.model_number = string_or_empty(j, "model_number");
  if (c.model_number.empty()) c.model_number = string_or_empty(j, "model_name");
  c.serial = string_or_empty(j, "device_serial_number");
  c.device_class = string_or_empty(j, "device_class");
  // USB ids are 16 bits: compared as JSON numbers, so 2^32 + 0x28de is not read as 0x28de.
  for (const auto& [key, field] : {std::pair<const char*, int*>{"device_vid", &c.device_vid}, {"device_pid", &c.device_pid}}) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number_integer()) continue;
    if (!(*it >= 0 && *it <= 0xffff)) return fail(std::string(key) + " = " + printable(it->dump()) + " is not a 16-bit USB id");
    *field = it->get<int>();
  }

  auto lc = j.find("lighthouse_config");
  if (lc != j.end()) {
    if (!lc->is_object()) return fail("lighthouse_config is not an object");
    if (auto p = lc->find("modelPoints"); p != lc->end() && !read_vec3_list(*p, c.sensor_positions))
      return fail("lighthouse_config.modelPoints is not a list of 3-vectors");
    if (auto n = lc->find("modelNormals"); n != lc->end() && !read_vec3_list(*n, c.sensor_normals))
      return fail("lighthouse_config.modelNormals is not a list of 3-vectors");
    if (auto m = lc->find("channelMap"); m != lc->end()) {
      if (!m->is_array()) return fail("lighthouse_config.channelMap is not a list");
      for (const auto& e : *m) {
        if (!e.is_number_integer()) return fail("lighthouse_config.channelMap holds a non-integer");
        if (!(e >= 0 && e <= 255)) return fail("lighthouse_config.channelMap holds " + printable(e.dump()) + " (0 to 255)");
        c.channel_map.push_back(e.get<int>());
      }
    }
    if (!c.sensor_normals.empty() && c.sensor_normals.size() != c.sensor_positions.size())
      return fail("lighthouse_config has " + std::to_string(c.sensor_positions.size()) + " points but " +
                  std::to_string(c.sensor_normals.size()) + " normals");
  }

  // Newer devices keep the calibration in an "imu" object, older ones at top level.
  const json* imu = &j;
  if (auto it = j.find("imu"); it != j.end() && it->is_object()) imu = &*it;
  struct Field {
    const char* key;
    Eigen::Vector3d* dst;
  } fields[] = {{"acc_scale", &c.imu.acc_scale},
                {"acc_bias", &c.imu.acc_bias_mps2},
                {"gyro_scale", &c.imu.gyro_scale},
                {"gyro_bias", &c.imu.gyro_bias_radps}};
  for (const auto& f : fields) {
    auto it = imu->find(f.key);
    if (it == imu->end()) continue;
    if (!read_vec3(*it, *f.dst)) return fail(std::string("IMU calibration '") + f.key + "' is not a finite 3-vector");
  }
  // Frames placed by plus_x / plus_z / position (head, imu); ignored unless all three are finite 3-vectors.
  for (auto [key, dst] : {std::pair<const char*, ViveConfig::Axes*>{"head", &c.head}, {"imu", &c.imu_axes}}) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_object()) continue;
    ViveConfig::Axes a;
    auto px = it->find("plus_x"), pz = it->find("plus_z"), pos = it->find("position");
    if (px == it->end() || pz == it->end() || pos == it->end()) continue;
    if (!read_vec3(*px, a.plus_x) || !read_vec3(*pz, a.plus_z) || !read_vec3(*pos, a.position))
      return fail(std::string("'") + key + "' frame is not made of finite 3-vectors");
    a.present = a.plus_x.norm() > 0.5 && a.plus_z.norm() > 0.5;
    if (a.present) *dst = a;
  }
  // First-generation devices (2016 headset and controller) give the same two
  // frames as poses in the model frame, "trackref_from_head" / "_imu": qx qy
  // qz qw px py pz. The headset's IMU is turned 180 deg about z there, which
  // its at-rest accelerometer confirms against the light (devices/README.md).
  for (auto [key, dst] : {std::pair<const char*, ViveConfig::Axes*>{"trackref_from_head", &c.head},
                          {"trackref_from_imu", &c.imu_axes}}) {
    auto it = j.find(key);
    if (it == j.end() || dst->present) continue;
    double v[7];
    bool ok = it->is_array() && it->size() == 7;
    for (std::size_t i = 0; ok && i < 7; ++i) {
      ok = (*it)[i].is_number() && std::isfinite((*it)[i].get<double>());
      if (ok) v[i] = (*it)[i].get<double>();
    }
    const Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);
    if (!ok || std::fabs(q.norm() - 1.0) > 1e-3)
      return fail(std::string("'") + key + "' is not 7 finite numbers with a unit quaternion (qx qy qz qw px py pz)");
    const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
    dst->plus_x = r.col(0);
    dst->plus_z = r.col(2);
    dst->position = Eigen::Vector3d(v[4], v[5], v[6]);
    dst->present = true;
  }
  if (error) error->clear();
  return c;
}

std::optional<ViveConfig> parse_config_stream(ByteView compressed, std::string* error) {
  std::string text;
  const std::string why = inflate_zlib(compressed, text);
  if (!why.empty()) {
    if (error) *error = why;
    return std::nullopt;
  }
  return parse_config_json(text, error);
}

std::vector<int> ViveConfig::model_sensor_of_raw_channel(int sensors) const {
  std::vector<int> out(64, -1);
  if (channel_map.empty()) {
    for (int k = 0; k < sensors && k < static_cast<int>(out.size()); ++k) out[static_cast<std::size_t>(k)] = k;
    return out;
  }
  for (std::size_t k = 0; k < channel_map.size() && static_cast<int>(k) < sensors; ++k) {
    const int raw = channel_map[k];
    if (raw >= 0 && raw < static_cast<int>(out.size())) out[static_cast<std::size_t>(raw)] = static_cast<int>(k);
  }
  return out;
}

}  // namespace deixis::devices
