// Raw HID recordings: every report a device sent (and every feature request
// answered or written), byte for byte, so that a device whose protocol is
// not yet known (the Hi5 glove) can be captured now and decoded later.
// File layout (little-endian), also in devices/README.md:
//
//   "DXHIDREC" | u32 version = 1 | u16 vid | u16 pid | u16 n | n bytes serial
//   then records: u64 time_ns | u8 kind | u8 length (1..64) | length bytes
//   kind: 0 input report, 1 feature answer, 2 host feature write.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "../io/file_io.hpp"
#include "bytes.hpp"
#include "hid_device.hpp"

namespace deixis::devices {

enum class RecordKind : std::uint8_t { input = 0, feature_answer = 1, host_feature = 2 };

struct RawRecordingHeader {
  std::uint16_t vendor_id = 0, product_id = 0;
  std::string serial;
};

struct RawRecord {
  std::uint64_t time_ns = 0;
  RecordKind kind = RecordKind::input;
  ByteView bytes;  ///< borrows from the file buffer
};

/// Parses a recording held in memory. Returns an empty string, or what is
/// wrong and at which byte; records before the fault have been delivered.
std::string parse_raw_recording(ByteView file, RawRecordingHeader& header,
                                const std::function<void(const RawRecord&)>& sink);

/// Writes a recording through io/file_io.hpp's AtomicFileWriter (a temporary
/// created exclusively beside `path`, renamed on close()), so a reader never
/// sees a half-written file and a failed recording leaves any earlier file
/// as it was. Not copyable.
class RawRecordingWriter {
 public:
  RawRecordingWriter() = default;
  RawRecordingWriter(const RawRecordingWriter&) = delete;
  RawRecordingWriter& operator=(const RawRecordingWriter&) = delete;
  ~RawRecordingWriter();

  /// Returns an empty string or why the file could not be created.
  std::string open(const std::string& path, const RawRecordingHeader& header);
  /// Appends one record (reports longer than 64 bytes are refused).
  bool write(RecordKind kind, std::uint64_t time_ns, ByteView bytes);
  /// Flushes and renames into place; returns an empty string or the error.
  std::string close();
  std::uint64_t records() const { return records_; }

 private:
  AtomicFileWriter file_;
  std::string path_;
  std::uint64_t records_ = 0;
  bool failed_ = false;
};

/// Plays a recording back through the HidDevice interface. Owns a copy of the file.
class RecordingHidDevice final : public HidDevice {
 public:
  /// Returns an empty string or the parse error; the device then holds what parsed.
  std::string load(const std::string& path);
  std::string load_bytes(std::vector<std::uint8_t> bytes);

  HidStatus read_input(HidReport& out, int timeout_ms) override;
  HidStatus get_feature(std::uint8_t report_id, HidReport& out) override;
  HidStatus send_feature(ByteView report) override;
  const HidDeviceInfo& info() const override { return info_; }

  std::function<void(ByteView)> on_host_feature;
  std::size_t input_count() const { return inputs_; }

 private:
  struct Step {
    RecordKind kind;
    HidReport report;
  };
  std::vector<Step> steps_;
  std::map<std::uint8_t, std::vector<HidReport>> answers_;
  std::map<std::uint8_t, std::size_t> next_answer_;
  std::size_t next_ = 0, inputs_ = 0;
  HidDeviceInfo info_;
};

}  // namespace deixis::devices
