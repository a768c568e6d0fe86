#include "report.hpp"

#include <cmath>
#include <cstdio>

#include "../io/file_io.hpp"

namespace deixis::viewer::detail {
// Generated at build time (viewer/CMakeLists.txt): the bundled viewer, or a
// stand-in saying why there is none.
bool has_bundle();
std::string bundle_unavailable_reason();
std::string viewer_bundle();
}  // namespace deixis::viewer::detail

namespace deixis {
namespace {

// A JSON string whose text is also safe inside an HTML <script> element:
// '<', '>' and '&' are written as \u escapes, so no "</script" or "<!--" can
// appear; bytes >= 0x80 pass through (the page is UTF-8).
void append_json_string(std::string& out, const std::string& s) {
  static const char* const hex = "0123456789abcdef";
  out += '"';
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20 || c == '<' || c == '>' || c == '&' || c == 0x7f) {
          out += "\\u00";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += ch;
        }
    }
  }
  out += '"';
}

void append_file(std::string& out, const char* key, const std::string& name, const std::string& text) {
  if (text.empty()) return;
  out += ",\"";
  out += key;
  out += "\":{\"name\":";
  append_json_string(out, name);
  out += ",\"text\":";
  append_json_string(out, text);
  out += '}';
}

void append_number(std::string& out, const char* key, const std::optional<double>& v) {
  if (!v) return;
  char buf[64];
  std::snprintf(buf, sizeof buf, ",\"%s\":%.17g", key, *v);
  out += buf;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

}  // namespace

bool html_report_available() { return viewer::detail::has_bundle(); }

Result<std::string> html_report(const ReportInputs& in) {
  Result<std::string> r;
  if (!viewer::detail::has_bundle()) {
    r.status = Status::error("HTML report: " + viewer::detail::bundle_unavailable_reason());
    return r;
  }
  if (in.session_csv.empty() && in.output_csv.empty()) {
    r.status = Status::error("HTML report: needs the session CSV or the output CSV (both are empty)");
    return r;
  }
  for (const auto* v : {&in.user_root_yaw_deg, &in.avatar_root_yaw_deg}) {
    if (*v && !std::isfinite(**v)) {
      r.status = Status::error(std::string("HTML report: ") + (v == &in.user_root_yaw_deg ? "user" : "avatar") +
                               " root yaw is not a finite number");
      return r;
    }
  }
  std::string data = "{\"format\":\"deixis-report\",\"version\":1,\"title\":";
  append_json_string(data, in.title);
  append_file(data, "session", in.session_name, in.session_csv);
  append_file(data, "output", in.output_name, in.output_csv);
  append_file(data, "bvh", in.bvh_name, in.bvh);
  append_file(data, "user_room", in.user_room_name, in.user_room_json);
  append_file(data, "avatar_room", in.avatar_room_name, in.avatar_room_json);
  append_number(data, "user_yaw_deg", in.user_root_yaw_deg);
  append_number(data, "avatar_yaw_deg", in.avatar_root_yaw_deg);
  data += '}';
  const std::string js = viewer::detail::viewer_bundle();
  std::string& html = r.value;
  html.reserve(data.size() + js.size() + 1024);
  html += "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
          "<meta name=\"generator\" content=\"deixis\">\n<title>";
  html += html_escape(in.title.empty() ? std::string("deixis report") : in.title);
  html += "</title>\n</head>\n<body>\n<noscript>This report needs JavaScript to show the session.</noscript>\n"
          "<script type=\"application/json\" id=\"deixis-data\">";
  html += data;
  html += "</script>\n<script>";
  html += js;
  html += "</script>\n</body>\n</html>\n";
  return r;
}

Status write_html_report(const std::string& path, const ReportInputs& in) {
  Result<std::string> html = html_report(in);
  if (!html) return html.status;
  AtomicFileWriter w;
  Status s = w.open(path);
  if (!s) return s;
  w.write(html.value);
  return w.commit();
}

}  // namespace deixis
