#include "libsurvive_log.hpp"

#include <cstdlib>
#include <sstream>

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
    if (type != "CONFIG" && type != "W" && type != "Y") {
      ++out.ignored_lines;
      continue;
    }
    auto it = index.find(device);
    if (it == index.end()) {
      it = index.emplace(device, out.devices.size()).first;
      out.devices.push_back({device, std::nullopt, {}, 0});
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
      d.sweeps.push_back(s);
    } else {
      ++d.syncs;
    }
  }
  if (out.devices.empty()) return "no CONFIG, W or Y events in " + std::to_string(out.lines) + " lines";
  return {};
}

}  // namespace deixis::devices
