#include "raw_recording.hpp"

#include <cerrno>
#include <cstring>

#include "../io/printable_text.hpp"
#include "gzip_file.hpp"

namespace deixis::devices {

namespace {
constexpr char kMagic[8] = {'D', 'X', 'H', 'I', 'D', 'R', 'E', 'C'};
constexpr std::uint32_t kVersion = 1;
}  // namespace

std::string parse_raw_recording(ByteView f, RawRecordingHeader& h, const std::function<void(const RawRecord&)>& sink) {
  if (f.size < 18) return "file is " + std::to_string(f.size) + " bytes, shorter than a recording header (18)";
  if (std::memcmp(f.data, kMagic, 8) != 0) return "not a raw HID recording (no DXHIDREC magic)";
  const std::uint32_t version = le32(f, 8);
  if (version != kVersion) return "unsupported recording version " + std::to_string(version);
  h.vendor_id = le16(f, 12);
  h.product_id = le16(f, 14);
  const std::size_t n = le16(f, 16);
  if (n > 255) return "serial length " + std::to_string(n) + " at byte 16 exceeds 255";
  if (18 + n > f.size) return "header truncated: serial of " + std::to_string(n) + " bytes at byte 18";
  h.serial.assign(reinterpret_cast<const char*>(f.data + 18), n);
  // The serial is shown and written to JSON: text, or the file is refused.
  if (const std::size_t bad = first_invalid_utf8(h.serial); bad != std::string::npos)
    return "serial '" + printable(h.serial) + "' is not UTF-8 text (byte " + std::to_string(18 + bad) + ")";
  for (std::size_t i = 0; i < n; ++i)
    if (static_cast<unsigned char>(h.serial[i]) < 0x20 || h.serial[i] == 0x7f)
      return "serial '" + printable(h.serial) + "' has a control byte (byte " + std::to_string(18 + i) + ")";
  std::size_t o = 18 + n;
  std::uint64_t last_time = 0;
  std::size_t index = 0;
  while (o < f.size) {
    ++index;
    if (o + 10 > f.size) return "record " + std::to_string(index) + ": truncated header at byte " + std::to_string(o);
    RawRecord r;
    r.time_ns = le64(f, o);
    const std::uint8_t kind = f[o + 8];
    const std::size_t len = f[o + 9];
    if (kind > 2) return "record " + std::to_string(index) + ": unknown kind " + std::to_string(kind) + " at byte " +
                         std::to_string(o + 8);
    if (len == 0 || len > 64)
      return "record " + std::to_string(index) + ": length " + std::to_string(len) + " at byte " +
             std::to_string(o + 9) + " is not 1..64";
    if (r.time_ns < last_time)
      return "record " + std::to_string(index) + ": time goes backwards at byte " + std::to_string(o);
    if (o + 10 + len > f.size)
      return "record " + std::to_string(index) + ": truncated payload at byte " + std::to_string(o + 10);
    r.kind = static_cast<RecordKind>(kind);
    r.bytes = f.sub(o + 10, len);
    last_time = r.time_ns;
    o += 10 + len;
    sink(r);
  }
  return {};
}

RawRecordingWriter::~RawRecordingWriter() = default;  // an unclosed recording's temporary goes with file_

std::string RawRecordingWriter::open(const std::string& path, const RawRecordingHeader& h) {
  if (file_.is_open()) return "recording already open";
  if (h.serial.size() > 255) return "serial longer than 255 bytes";
  if (first_invalid_utf8(h.serial) != std::string::npos) return "serial '" + printable(h.serial) + "' is not UTF-8 text";
  path_ = path;
  if (const Status s = file_.open(path); !s) return s.message();
  std::uint8_t head[18];
  std::memcpy(head, kMagic, 8);
  const std::uint32_t v = kVersion;
  for (int i = 0; i < 4; ++i) head[8 + i] = static_cast<std::uint8_t>(v >> (8 * i));
  head[12] = static_cast<std::uint8_t>(h.vendor_id);
  head[13] = static_cast<std::uint8_t>(h.vendor_id >> 8);
  head[14] = static_cast<std::uint8_t>(h.product_id);
  head[15] = static_cast<std::uint8_t>(h.product_id >> 8);
  head[16] = static_cast<std::uint8_t>(h.serial.size());
  head[17] = 0;
  file_.write(head, sizeof(head));
  file_.write(h.serial.data(), h.serial.size());
  failed_ = false;
  return {};
}

bool RawRecordingWriter::write(RecordKind kind, std::uint64_t time_ns, ByteView b) {
  if (!file_.is_open() || failed_ || b.size == 0 || b.size > 64) return false;
  std::uint8_t head[10];
  for (int i = 0; i < 8; ++i) head[i] = static_cast<std::uint8_t>(time_ns >> (8 * i));
  head[8] = static_cast<std::uint8_t>(kind);
  head[9] = static_cast<std::uint8_t>(b.size);
  file_.write(head, sizeof(head));
  file_.write(b.data, b.size);
  ++records_;
  return true;
}

std::string RawRecordingWriter::close() {
  if (!file_.is_open()) return "recording not open";
  const Status s = file_.commit();
  return s ? std::string{} : s.message();
}

std::string RecordingHidDevice::load(const std::string& path) {
  GunzipResult g = read_maybe_gzip(path);
  if (!g.error.empty()) return g.error;
  std::string e = load_bytes(std::move(g.data));
  return e.empty() ? e : path + ": " + e;
}

std::string RecordingHidDevice::load_bytes(std::vector<std::uint8_t> bytes) {
  RawRecordingHeader h;
  steps_.clear();
  answers_.clear();
  const std::string e = parse_raw_recording(ByteView{bytes.data(), bytes.size()}, h, [&](const RawRecord& r) {
    HidReport rep;
    rep.assign(r.bytes);
    rep.time_ns = r.time_ns;
    if (r.kind == RecordKind::feature_answer) {
      answers_[rep.bytes[0]].push_back(rep);
    } else {
      steps_.push_back({r.kind, rep});
      if (r.kind == RecordKind::input) ++inputs_;
    }
  });
  info_.vendor_id = h.vendor_id;
  info_.product_id = h.product_id;
  info_.serial = h.serial;
  return e;
}

HidStatus RecordingHidDevice::read_input(HidReport& out, int) {
  while (next_ < steps_.size()) {
    const Step& s = steps_[next_++];
    if (s.kind == RecordKind::host_feature) {
      if (on_host_feature) on_host_feature(s.report.view());
      continue;
    }
    out = s.report;
    return HidStatus::ok;
  }
  return HidStatus::end_of_stream;
}

HidStatus RecordingHidDevice::get_feature(std::uint8_t id, HidReport& out) {
  auto it = answers_.find(id);
  if (it == answers_.end()) return HidStatus::no_answer;
  std::size_t& next = next_answer_[id];
  if (next >= it->second.size()) return HidStatus::no_answer;
  out = it->second[next++];
  return HidStatus::ok;
}

HidStatus RecordingHidDevice::send_feature(ByteView) { return HidStatus::ok; }

}  // namespace deixis::devices
