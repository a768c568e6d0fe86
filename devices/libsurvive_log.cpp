#include "libsurvive_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "../io/printable_text.hpp"

namespace deixis::devices {

bool looks_like_libsurvive_log(const std::string& text) {
  const std::string head = text.substr(0, text.find('\n'));
  for (const char c : head)
    if ((c < 0x20 || c > 0x7e) && c != '\t' && c != '\r') return false;
  std::istringstream in(head);
  std::string time, a, b;
  if (!(in >> time >> a >> b)) return false;
  char* end = nullptr;
  std::strtod(time.c_str(), &end);
  return end != time.c_str() && *end == '\0';
}

std::string parse_libsurvive_log(const std::string& text, LibsurviveLog& out) {
  out = LibsurviveLog{};
  // libsurvive ends every event with a newline: a last line without one was
  // cut off (a copy or a recording stopped mid-write), and its numbers may be
  // cut too. A cut exactly at a line end cannot be told from a complete log.
  if (!text.empty() && text.back() != '\n') {
    const std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
    return "line " + std::to_string(lines) + ": the log ends in the middle of a line (truncated)";
  }
  std::map<std::string, std::size_t> index;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    ++out.lines;
    std::istringstream ls(line);
    std::string time, device, type;
    if (!(ls >> time >> device >> type)) {
      if (line.find_first_not_of(" \t\r") != std::string::npos) ++out.ignored_lines;
      continue;
    }
    const std::string where_line = "line " + std::to_string(out.lines);
    auto read_pose = [&](LibsurvivePose& p) {
      double v[7];
      for (double& x : v)
        if (!(ls >> x) || !std::isfinite(x)) return false;
      p.position = {v[0], v[1], v[2]};
      p.rotation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
      if (!(p.rotation.norm() > 0.5 && p.rotation.norm() < 1.5)) return false;
      p.rotation.normalize();
      p.time_s = std::strtod(time.c_str(), nullptr);
      return std::isfinite(p.time_s);
    };
    if (type == "LH_POSE") {
      LibsurvivePose p;
      long long id = 0;
      char* end = nullptr;
      p.channel = static_cast<int>(std::strtol(device.c_str(), &end, 10));
      if (*end != '\0' || !read_pose(p) || !(ls >> id)) return where_line + ": expected '<channel> LH_POSE x y z qw qx qy qz id'";
      p.id = static_cast<std::uint32_t>(id & 0xffffffffll);
      out.lighthouse_poses.push_back(p);
      continue;
    }
    if (type != "CONFIG" && type != "W" && type != "Y" && type != "B" && type != "POSE") {
      ++out.ignored_lines;
      continue;
    }
    auto it = index.find(device);
    if (it == index.end()) {
      // Codenames are ASCII words (WM0, T20, HMD); they are printed and written to JSON.
      for (const char c : device)
        if (c < 0x21 || c > 0x7e)
          return "line " + std::to_string(out.lines) + ": device name '" + printable(device) + "' is not printable ASCII";
      it = index.emplace(device, out.devices.size()).first;
      LibsurviveDeviceLog fresh;
      fresh.codename = device;
      out.devices.push_back(std::move(fresh));
    }
    LibsurviveDeviceLog& d = out.devices[it->second];
    const std::string where = "line " + std::to_string(out.lines);
    if (type == "CONFIG") {
      std::string json;
      std::getline(ls, json);
      std::string why;
      d.config = parse_config_json(json, &why);
      if (!d.config) return where + ": " + device + " CONFIG: " + why;
    } else if (type == "W") {
      LibsurviveSweep s;
      long long ticks = -1;
      if (!(ls >> s.channel >> s.sensor >> ticks) || ticks < 0 || ticks > 0xffffffffll || s.sensor < 0 ||
          s.channel < 0)
        return where + ": expected 'W channel sensor ticks'";
      s.ticks = static_cast<std::uint32_t>(ticks);
      s.time_s = std::strtod(time.c_str(), nullptr);
      d.sweeps.push_back(s);
    } else if (type == "B") {
      LibsurviveAngle a;
      long long ticks = -1;
      if (!(ls >> a.channel >> a.sensor >> ticks >> a.plane >> a.angle) || ticks < 0 || ticks > 0xffffffffll ||
          !std::isfinite(a.angle))
        return where + ": expected 'B channel sensor ticks plane angle'";
      a.ticks = static_cast<std::uint32_t>(ticks);
      d.angles.push_back(a);
    } else if (type == "POSE") {
      LibsurvivePose p;
      if (!read_pose(p)) return where + ": expected 'POSE x y z qw qx qy qz'";
      d.poses.push_back(p);
    } else {
      ++d.syncs;
    }
  }
  if (out.devices.empty()) return "no CONFIG, W or Y events in " + std::to_string(out.lines) + " lines";
  return {};
}

}  // namespace deixis::devices
