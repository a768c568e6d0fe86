// The installed device library: its headers and deixis::devices link.
#include <cstdio>

#include "devices/tracking_frame.hpp"

int main() {
  deixis::devices::TrackingFrameAssembler assembler;
  deixis::devices::TrackingFrame frame;
  std::printf("devices: no frame before samples: %s\n", assembler.next_frame(1.0, frame) ? "wrong" : "ok");
  return 0;
}
