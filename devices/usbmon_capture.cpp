#include "usbmon_capture.hpp"

#include <algorithm>
#include <sstream>
#include <unordered_map>

#include "gzip_file.hpp"

namespace deixis::devices {

const char* to_string(HidStatus s) {
  switch (s) {
    case HidStatus::ok: return "ok";
    case HidStatus::timeout: return "timeout";
    case HidStatus::end_of_stream: return "end of stream";
    case HidStatus::no_answer: return "no answer";
    case HidStatus::disconnected: return "disconnected";
    case HidStatus::error: return "error";
  }
  return "unknown";
}

namespace {

constexpr std::uint32_t kLinktypeUsbLinux = 189;
constexpr std::uint32_t kLinktypeUsbLinuxMmapped = 220;
constexpr std::uint32_t kMaxRecordBytes = 1u << 20;

std::uint32_t read_u32(ByteView b, std::size_t o, bool swap) {
  const std::uint32_t v = le32(b, o);
  return swap ? ((v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24)) : v;
}

}  // namespace

std::size_t UsbmonPcapStream::consume(ByteView f) {
  PcapSummary& s = summary_;
  std::size_t o = 0;
  if (!have_header_) {
    if (f.size < 24) return 0;
    const std::uint32_t magic = le32(f, 0);
    switch (magic) {
      case 0xa1b2c3d4u: break;
      case 0xa1b23c4du: nanos_ = true; break;
      case 0xd4c3b2a1u: swap_ = true; break;
      case 0x4d3cb2a1u: swap_ = nanos_ = true; break;
      case 0x0a0d0d0au: s.error = "pcapng files are not supported; save as pcap"; return 0;
      default: s.error = "not a pcap file (magic " + std::to_string(magic) + ")"; return 0;
    }
    s.linktype = read_u32(f, 20, swap_) & 0x0fffffffu;
    if (s.linktype == kLinktypeUsbLinuxMmapped) {
      header_bytes_ = 64;
    } else if (s.linktype == kLinktypeUsbLinux) {
      header_bytes_ = 48;
    } else {
      s.error = "pcap linktype " + std::to_string(s.linktype) + " is not Linux usbmon (189 or 220)";
      return 0;
    }
    have_header_ = true;
    o = 24;
  }
  while (f.size - o >= 16) {
    const std::uint32_t ts_sec = read_u32(f, o, swap_);
    const std::uint32_t ts_frac = read_u32(f, o + 4, swap_);
    const std::uint32_t incl = read_u32(f, o + 8, swap_);
    if (incl > kMaxRecordBytes) {
      s.error = "record " + std::to_string(s.records + 1) + " at byte " + std::to_string(offset_ + o) + " claims " +
                std::to_string(incl) + " bytes";
      return o;
    }
    if (f.size - o - 16 < incl) break;  // the rest comes with the next piece
    const ByteView rec = f.sub(o + 16, incl);
    o += 16 + incl;
    ++s.records;
    if (rec.size < header_bytes_) continue;  // snapped too short to hold a usbmon header: skip
    UsbmonEvent e;
    e.urb_id = le64(rec, 0);
    e.type = static_cast<char>(rec[8]);
    e.xfer_type = rec[9];
    e.endpoint = rec[10];
    e.devnum = rec[11];
    e.bus = le16(rec, 12);
    e.setup_present = rec[14] == 0;
    e.status = static_cast<std::int32_t>(le32(rec, 28));
    e.urb_length = le32(rec, 32);
    const std::uint32_t captured = le32(rec, 36);
    for (std::size_t i = 0; i < 8; ++i) e.setup[i] = rec[40 + i];
    e.time_us = static_cast<std::uint64_t>(ts_sec) * 1000000u + (nanos_ ? ts_frac / 1000u : ts_frac);
    const std::size_t available = rec.size - header_bytes_;
    e.data = rec.sub(header_bytes_, captured < available ? captured : available);
    sink_(e);
  }
  return o;
}

bool UsbmonPcapStream::feed(ByteView piece) {
  if (!summary_.error.empty()) return false;
  std::size_t used = 0;
  // A header or record begun in the previous piece: complete it first.
  while (!pending_.empty()) {
    std::size_t need = have_header_ ? 16 : 24;
    if (have_header_ && pending_.size() >= 16) {
      const std::uint32_t incl = read_u32(ByteView{pending_.data(), pending_.size()}, 8, swap_);
      need = incl > kMaxRecordBytes ? 16 : 16 + incl;  // consume() reports a claim past the limit
    }
    if (pending_.size() < need) {
      const std::size_t take = std::min(need - pending_.size(), piece.size - used);
      pending_.insert(pending_.end(), piece.data + used, piece.data + used + take);
      used += take;
      if (pending_.size() < need) return true;  // the piece ran out
      if (have_header_ && need == 16) continue;  // the record header is whole: its length is known now
    }
    const std::size_t done = consume(ByteView{pending_.data(), pending_.size()});
    if (!summary_.error.empty()) return false;
    offset_ += done;
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(done));
  }
  const ByteView rest = piece.sub(used, piece.size - used);
  const std::size_t done = consume(rest);
  if (!summary_.error.empty()) return false;
  offset_ += done;
  pending_.assign(rest.data + done, rest.data + rest.size);
  return true;
}

const PcapSummary& UsbmonPcapStream::finish() {
  if (!summary_.error.empty()) return summary_;
  if (!have_header_) {
    summary_.error = "file is " + std::to_string(pending_.size()) + " bytes, shorter than a pcap header (24)";
  } else if (!pending_.empty()) {
    if (pending_.size() < 16) {
      summary_.error = "record " + std::to_string(summary_.records + 1) + ": truncated record header at byte " +
                       std::to_string(offset_);
    } else {
      const std::uint32_t incl = read_u32(ByteView{pending_.data(), pending_.size()}, 8, swap_);
      summary_.error = "record " + std::to_string(summary_.records + 1) + ": truncated at byte " +
                       std::to_string(offset_ + 16) + " (" + std::to_string(incl) + " bytes announced, " +
                       std::to_string(pending_.size() - 16) + " left)";
    }
  }
  pending_.clear();
  return summary_;
}

PcapSummary parse_usbmon_pcap(ByteView f, const std::function<void(const UsbmonEvent&)>& sink) {
  UsbmonPcapStream stream(sink);
  stream.feed(f);
  return stream.finish();
}

std::vector<UsbdevsEntry> parse_usbdevs(const std::string& text, std::string* error) {
  std::vector<UsbdevsEntry> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ls(line);
    long vid = -1, pid = -1, bus = -1, dev = -1;
    std::string name;
    if (!(ls >> vid >> pid >> bus >> dev) || vid < 0 || vid > 0xffff || pid < 0 || pid > 0xffff || bus < 0 ||
        bus > 0xffff || dev < 0 || dev > 0xff) {
      if (error) *error += "line " + std::to_string(line_no) + ": expected 'vid pid bus devnum name'; ";
      continue;
    }
    ls >> name;
    out.push_back({static_cast<std::uint16_t>(vid), static_cast<std::uint16_t>(pid), static_cast<std::uint16_t>(bus),
                   static_cast<std::uint8_t>(dev), name});
  }
  return out;
}

std::unique_ptr<UsbmonCapture> UsbmonCapture::load(const std::string& path, std::string& error, std::size_t max_bytes) {
  GunzipResult g;
  auto cap = build(
      [&](const EventSink& sink) {
        UsbmonPcapStream stream(sink);
        g = stream_maybe_gzip(path, max_bytes, [&](ByteView piece) { return stream.feed(piece); });
        PcapSummary s = g.error.empty() ? stream.finish() : stream.summary();
        if (!g.error.empty() && s.error.empty()) s.error = g.error;  // already names the path
        else if (!s.error.empty()) s.error = path + ": " + s.error;
        return s;
      },
      error);
  if (!cap) return nullptr;
  cap->trailing_bytes_ = g.trailing_bytes;
  return cap;
}

std::unique_ptr<UsbmonCapture> UsbmonCapture::from_bytes(ByteView bytes, std::string& error) {
  return build([&](const EventSink& sink) { return parse_usbmon_pcap(bytes, sink); }, error);
}

std::unique_ptr<UsbmonCapture> UsbmonCapture::build(const std::function<PcapSummary(const EventSink&)>& walk,
                                                    std::string& error) {
  auto cap = std::make_unique<UsbmonCapture>();
  std::unordered_map<std::uint32_t, std::size_t> index;  // bus << 8 | devnum -> devices_ slot
  std::unordered_map<std::uint64_t, std::array<std::uint8_t, 8>> pending_setup;
  std::unordered_map<std::uint64_t, HidReport> pending_set_data;

  auto device_for = [&](const UsbmonEvent& e) -> CapturedDevice& {
    const std::uint32_t key = (static_cast<std::uint32_t>(e.bus) << 8) | e.devnum;
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, cap->devices_.size()).first;
      CapturedDevice d;
      d.bus = e.bus;
      d.devnum = e.devnum;
      cap->devices_.push_back(std::move(d));
    }
    return cap->devices_[it->second];
  };

  const PcapSummary s = walk([&](const UsbmonEvent& e) {
    CapturedDevice& d = device_for(e);
    if (e.xfer_type == 1 && e.type == 'C' && (e.endpoint & 0x80)) {
      if (e.status != 0) {
        ++d.failed_transfers;
        return;
      }
      if (e.data.size == 0) return;
      CapturedDevice::Step step;
      if (!step.report.assign(e.data)) {
        ++d.oversized_reports;
        return;
      }
      step.report.time_ns = e.time_us * 1000u;
      step.report.endpoint = e.endpoint;
      d.steps.push_back(step);
      return;
    }
    if (e.xfer_type != 2) return;
    if (e.type == 'S' && e.setup_present) {
      pending_setup[e.urb_id] = e.setup;
      // SET_REPORT(feature) carries its data in the submission.
      if (e.setup[0] == 0x21 && e.setup[1] == 0x09 && e.setup[3] == 0x03) {
        HidReport r;
        if (r.assign(e.data)) {
          r.time_ns = e.time_us * 1000u;
          pending_set_data[e.urb_id] = r;
        } else {
          ++d.oversized_reports;
        }
      }
      return;
    }
    if (e.type != 'C') return;
    auto it = pending_setup.find(e.urb_id);
    if (it == pending_setup.end()) return;
    const std::array<std::uint8_t, 8> setup = it->second;
    pending_setup.erase(it);
    const std::uint8_t request_type = setup[0], request = setup[1], value_lo = setup[2], value_hi = setup[3];
    if (request_type == 0xa1 && request == 0x01 && value_hi == 0x03) {
      CapturedDevice::Answer a;
      a.stalled = e.status != 0 || e.data.size == 0;
      if (!a.stalled && !a.report.assign(e.data)) {
        ++d.oversized_reports;
        return;
      }
      a.report.time_ns = e.time_us * 1000u;
      d.feature_answers[value_lo].push_back(a);
    } else if (request_type == 0x21 && request == 0x09 && value_hi == 0x03) {
      auto sd = pending_set_data.find(e.urb_id);
      if (sd != pending_set_data.end()) {
        if (e.status == 0) {
          CapturedDevice::Step step;
          step.kind = CapturedDevice::Step::host_feature;
          step.report = sd->second;
          d.steps.push_back(step);
        }
        pending_set_data.erase(sd);
      }
    } else if (request_type == 0x80 && request == 0x06 && e.status == 0) {
      if (value_hi == 0x01 && e.data.size >= 12) {
        d.vendor_id = le16(e.data, 8);
        d.product_id = le16(e.data, 10);
      } else if (value_hi == 0x03 && value_lo != 0 && e.data.size >= 2) {
        // String descriptor: [length, 3, UTF-16LE]; keep the ASCII subset.
        std::string text;
        const std::size_t n = std::min<std::size_t>(e.data[0], e.data.size);
        for (std::size_t i = 2; i + 1 < n; i += 2) {
          const std::uint16_t c = le16(e.data, i);
          text.push_back(c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?');
        }
        d.strings[value_lo] = text;
      }
    }
  });
  if (!s.error.empty()) {
    error = s.error;
    return nullptr;
  }
  cap->records_ = s.records;
  return cap;
}

void UsbmonCapture::apply_usbdevs(const std::vector<UsbdevsEntry>& entries) {
  for (const auto& u : entries) {
    bool found = false;
    for (auto& d : devices_) {
      if (d.bus == u.bus && d.devnum == u.devnum) {
        d.vendor_id = u.vendor_id;
        d.product_id = u.product_id;
        d.name = u.name;
        found = true;
      }
    }
    if (!found) {
      CapturedDevice d;
      d.bus = u.bus;
      d.devnum = u.devnum;
      d.vendor_id = u.vendor_id;
      d.product_id = u.product_id;
      d.name = u.name;
      devices_.push_back(std::move(d));
    }
  }
}

ReplayHidDevice::ReplayHidDevice(const CapturedDevice& device) : device_(device) {
  info_.vendor_id = device.vendor_id;
  info_.product_id = device.product_id;
  auto str = [&](std::uint8_t i) {
    auto it = device.strings.find(i);
    return it == device.strings.end() ? std::string{} : it->second;
  };
  info_.manufacturer = str(1);
  info_.product = str(2);
  info_.serial = str(3);
  info_.path = std::to_string(device.bus) + ":" + std::to_string(device.devnum);
}

HidStatus ReplayHidDevice::read_input(HidReport& out, int) {
  while (next_step_ < device_.steps.size()) {
    const auto& step = device_.steps[next_step_++];
    if (step.kind == CapturedDevice::Step::host_feature) {
      if (on_host_feature) on_host_feature(step.report.view());
      continue;
    }
    out = step.report;
    return HidStatus::ok;
  }
  return HidStatus::end_of_stream;
}

HidStatus ReplayHidDevice::get_feature(std::uint8_t id, HidReport& out) {
  auto it = device_.feature_answers.find(id);
  if (it == device_.feature_answers.end()) return HidStatus::no_answer;
  std::size_t& next = next_answer_[id];
  if (next >= it->second.size()) return HidStatus::no_answer;
  const auto& a = it->second[next++];
  if (a.stalled) return HidStatus::no_answer;
  out = a.report;
  return HidStatus::ok;
}

HidStatus ReplayHidDevice::send_feature(ByteView) { return HidStatus::ok; }

}  // namespace deixis::devices
