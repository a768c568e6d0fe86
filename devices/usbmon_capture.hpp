// Linux usbmon captures in pcap files (linktype 220 LINUX_USB_MMAPPED with
// its 64-byte header, or 189 LINUX_USB with 48 bytes), optionally gzipped,
// turned into per-device HID traffic: interrupt-IN completions become input
// reports, GET_REPORT(feature) control transfers become feature answers,
// SET_REPORT(feature) become host commands. Layouts: devices/README.md.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bytes.hpp"
#include "hid_device.hpp"

namespace deixis::devices {

/// One usbmon record; `data` borrows from the file buffer.
struct UsbmonEvent {
  std::uint64_t urb_id = 0;
  char type = 0;               ///< 'S' submit, 'C' complete, 'E' error
  std::uint8_t xfer_type = 0;  ///< 0 iso, 1 interrupt, 2 control, 3 bulk
  std::uint8_t endpoint = 0;   ///< with direction bit 0x80
  std::uint8_t devnum = 0;
  std::uint16_t bus = 0;
  bool setup_present = false;
  std::array<std::uint8_t, 8> setup{};
  std::int32_t status = 0;
  std::uint32_t urb_length = 0;
  std::uint64_t time_us = 0;
  ByteView data;
};

struct PcapSummary {
  std::string error;  ///< empty on success; otherwise names the record and byte offset
  std::size_t records = 0;
  std::uint32_t linktype = 0;
};

/// Walks a (decompressed) pcap buffer, calling `sink` for each usbmon record.
PcapSummary parse_usbmon_pcap(ByteView file, const std::function<void(const UsbmonEvent&)>& sink);

/// The same walk over a pcap that arrives in pieces (a gzip stream): it keeps
/// at most one record (1 MiB) besides what the sink keeps, so memory does not
/// grow with the file. Errors name the record and the byte offset in the
/// decompressed stream. `sink`'s event borrows from the stream's buffer.
class UsbmonPcapStream {
 public:
  explicit UsbmonPcapStream(std::function<void(const UsbmonEvent&)> sink) : sink_(std::move(sink)) {}
  /// Returns false once the stream is known to be bad (see summary().error).
  bool feed(ByteView piece);
  /// Ends the stream: a record cut short is reported. Returns the summary.
  const PcapSummary& finish();
  const PcapSummary& summary() const { return summary_; }

 private:
  std::size_t consume(ByteView bytes);  // whole records (and the header) from the front; bytes used
  std::function<void(const UsbmonEvent&)> sink_;
  PcapSummary summary_;
  std::vector<std::uint8_t> pending_;  ///< a partial header or record from the previous piece
  std::size_t offset_ = 0;             ///< stream offset of the first byte not yet consumed
  bool have_header_ = false, swap_ = false, nanos_ = false;
  std::size_t header_bytes_ = 0;
};

/// A line of a `.usbdevs` file: "vid pid bus devnum name", decimal.
struct UsbdevsEntry {
  std::uint16_t vendor_id = 0, product_id = 0, bus = 0;
  std::uint8_t devnum = 0;
  std::string name;
};
/// Parses a `.usbdevs` text; bad lines are reported in `error` and skipped.
std::vector<UsbdevsEntry> parse_usbdevs(const std::string& text, std::string* error);

/// Everything a capture holds for one USB device, in capture order.
struct CapturedDevice {
  std::uint16_t bus = 0;
  std::uint8_t devnum = 0;
  std::uint16_t vendor_id = 0, product_id = 0;  ///< from the device descriptor or .usbdevs
  std::string name;                             ///< .usbdevs short name
  std::map<std::uint8_t, std::string> strings;  ///< string descriptors by index (1 maker, 2 product, 3 serial)

  struct Step {
    enum Kind : std::uint8_t { input, host_feature } kind = input;
    HidReport report;
  };
  std::vector<Step> steps;  ///< input reports and host feature writes, time-ordered
  struct Answer {
    bool stalled = false;
    HidReport report;
  };
  std::map<std::uint8_t, std::deque<Answer>> feature_answers;  ///< per report id, in order
  std::uint64_t oversized_reports = 0;  ///< longer than 64 bytes: dropped
  std::uint64_t failed_transfers = 0;   ///< completions with an error status
};

class UsbmonCapture {
 public:
  /// Loads and splits a capture file (gzipped or not), streaming: at most
  /// `max_bytes` decompressed (kMaxStreamedBytes), never all of it held. Returns nullptr
  /// and sets `error` when the file cannot be read or is not a usbmon pcap.
  static std::unique_ptr<UsbmonCapture> load(const std::string& path, std::string& error,
                                             std::size_t max_bytes = std::size_t{4} << 30);
  /// Same from bytes already in memory (used by the fuzzer and tests).
  static std::unique_ptr<UsbmonCapture> from_bytes(ByteView bytes, std::string& error);

  /// Devices in order of first appearance.
  const std::vector<CapturedDevice>& devices() const { return devices_; }
  std::vector<CapturedDevice>& devices() { return devices_; }
  /// Applies vid/pid/name from `.usbdevs` lines to matching bus/devnum; adds listed devices never seen.
  void apply_usbdevs(const std::vector<UsbdevsEntry>& entries);

  std::size_t records() const { return records_; }
  std::size_t trailing_bytes() const { return trailing_bytes_; }

 private:
  using EventSink = std::function<void(const UsbmonEvent&)>;
  // Splits the events `walk` delivers to its sink into devices.
  static std::unique_ptr<UsbmonCapture> build(const std::function<PcapSummary(const EventSink&)>& walk, std::string& error);
  std::vector<CapturedDevice> devices_;
  std::size_t records_ = 0;
  std::size_t trailing_bytes_ = 0;
};

/// Plays one captured device back through the HidDevice interface. Host
/// feature writes recorded in the capture are passed to `on_host_feature` at
/// their place in the input stream, so decoders that follow protocol switches
/// see them when the device did. Borrows the CapturedDevice.
class ReplayHidDevice final : public HidDevice {
 public:
  explicit ReplayHidDevice(const CapturedDevice& device);

  HidStatus read_input(HidReport& out, int timeout_ms) override;
  HidStatus get_feature(std::uint8_t report_id, HidReport& out) override;
  HidStatus send_feature(ByteView report) override;
  const HidDeviceInfo& info() const override { return info_; }

  std::function<void(ByteView)> on_host_feature;

 private:
  const CapturedDevice& device_;
  HidDeviceInfo info_;
  std::size_t next_step_ = 0;
  std::map<std::uint8_t, std::size_t> next_answer_;
};

}  // namespace deixis::devices
