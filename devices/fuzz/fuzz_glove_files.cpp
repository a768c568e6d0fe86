// Glove-frame text files and raw HID recordings (the glove's capture format).
#include <string>

#include "devices/glove.hpp"
#include "devices/raw_recording.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  GloveFile file;
  std::string error;
  (void)parse_glove_frames(std::string(reinterpret_cast<const char*>(data), size), file, error);
  RawRecordingHeader header;
  std::size_t records = 0;
  (void)parse_raw_recording(ByteView{data, size}, header, [&](const RawRecord& r) { records += r.bytes.size; });
  RecordingHidDevice device;
  (void)device.load_bytes(std::vector<std::uint8_t>(data, data + size));
  HidReport r;
  while (device.read_input(r, 0) == HidStatus::ok) {
  }
  return 0;
}
