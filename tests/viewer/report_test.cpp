// write_html_report: the files come back out of the page unchanged (the
// inlined JSON parsed here), nothing in them can close the <script> element,
// bad requests fail with a message and leave an earlier file untouched.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "io/file_io.hpp"
#include "viewer/report.hpp"

namespace {

std::string temp_path(const char* name) {
  return std::string(DEIXIS_BINARY_DIR) + "/tests/viewer/" + name + "-" + std::to_string(::getpid());
}

std::size_t count(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t k = hay.find(needle); k != std::string::npos; k = hay.find(needle, k + 1)) ++n;
  return n;
}

// The JSON text of the page's <script type="application/json" id="deixis-data">.
nlohmann::json inlined_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"deixis-data\">";
  const std::size_t a = html.find(open);
  REQUIRE(a != std::string::npos);
  const std::size_t b = html.find("</script>", a);
  REQUIRE(b != std::string::npos);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

deixis::ReportInputs demo_inputs() {
  deixis::ReportInputs in;
  REQUIRE(deixis::read_file(std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-session.csv", in.session_csv));
  in.session_name = "demo-session.csv";
  // Text that would end a <script> element or start an HTML comment, control bytes and UTF-8.
  in.output_csv = "frame,time\n0,0\n</script><script>alert(1)</script><!-- \x01\x1f\t\"q\" \\ caf\xc3\xa9 \xe2\x86\x92\n";
  in.output_name = "tricky</script>.csv";
  in.bvh = "HIERARCHY\nROOT Hips\n";
  in.avatar_room_json = "{\"format\":\"deixis-room\",\"name\":\"<b>&amp;</b>\"}";
  in.title = "a <title> & \"quotes\"";
  in.avatar_root_yaw_deg = 90.0;
  return in;
}

}  // namespace

TEST_CASE("the report inlines every file unchanged and nothing closes its script element", "[viewer]") {
  if (!deixis::html_report_available()) {
    const auto r = deixis::html_report(demo_inputs());
    REQUIRE_FALSE(r);
    CHECK(r.status.message().find("this build has no web viewer") != std::string::npos);
    return;
  }
  const deixis::ReportInputs in = demo_inputs();
  const auto r = deixis::html_report(in);
  REQUIRE(r);
  const std::string& html = r.value;
  // Two script elements (data, viewer), each closed once; nothing else opens a comment.
  CHECK(count(html, "</script") == 2);
  CHECK(count(html, "<!--") == 0);
  CHECK(count(html, "<script") == 2);
  const nlohmann::json data = inlined_data(html);
  CHECK(data.at("format") == "deixis-report");
  CHECK(data.at("session").at("text").get<std::string>() == in.session_csv);
  CHECK(data.at("session").at("name") == "demo-session.csv");
  CHECK(data.at("output").at("text").get<std::string>() == in.output_csv);
  CHECK(data.at("output").at("name").get<std::string>() == in.output_name);
  CHECK(data.at("bvh").at("text").get<std::string>() == in.bvh);
  CHECK(data.at("avatar_room").at("text").get<std::string>() == in.avatar_room_json);
  CHECK_FALSE(data.contains("user_room"));
  CHECK(data.at("avatar_yaw_deg").get<double>() == 90.0);
  CHECK_FALSE(data.contains("user_yaw_deg"));
  CHECK(data.at("title").get<std::string>() == in.title);
  CHECK(html.find("<title>a &lt;title&gt; &amp; &quot;quotes&quot;</title>") != std::string::npos);
  // The viewer itself is inside: no file or network reference to fetch.
  CHECK(html.find("<script src") == std::string::npos);
  CHECK(html.size() > in.session_csv.size() + 100000);
}

TEST_CASE("write_html_report writes atomically and refuses what it cannot write", "[viewer]") {
  const std::string path = temp_path("report.html");
  const std::string earlier = "an earlier report\n";
  REQUIRE(deixis::write_file_atomically(path, earlier.data(), earlier.size()));

  deixis::ReportInputs empty;
  const deixis::Status none = deixis::write_html_report(path, empty);
  REQUIRE_FALSE(none);
  if (deixis::html_report_available()) CHECK(none.message().find("needs the session CSV or the output CSV") != std::string::npos);
  std::string now;
  REQUIRE(deixis::read_file(path, now));
  CHECK(now == earlier);  // untouched

  deixis::ReportInputs nan_yaw;
  nan_yaw.output_csv = "frame,time\n";
  nan_yaw.avatar_root_yaw_deg = std::nan("");
  const deixis::Status bad_yaw = deixis::write_html_report(path, nan_yaw);
  REQUIRE_FALSE(bad_yaw);
  if (deixis::html_report_available()) CHECK(bad_yaw.message().find("avatar root yaw is not a finite number") != std::string::npos);

  const std::string nowhere = temp_path("no-such-folder") + "/report.html";
  const deixis::Status s = deixis::write_html_report(nowhere, demo_inputs());
  REQUIRE_FALSE(s);
  if (deixis::html_report_available()) CHECK(s.message().find(nowhere) != std::string::npos);

  if (deixis::html_report_available()) {
    REQUIRE(deixis::write_html_report(path, demo_inputs()));
    REQUIRE(deixis::read_file(path, now));
    CHECK(now == deixis::html_report(demo_inputs()).value);
  }
  std::remove(path.c_str());
}
