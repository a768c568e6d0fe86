// Splits a fuzzer input into a sequence of reports: [n][n bytes] repeated,
// n taken modulo 66 so that lengths 0..65 (one past the largest valid
// report) all occur.
#pragma once

#include <cstddef>
#include <cstdint>

#include "devices/bytes.hpp"

namespace deixis::devices::fuzz {

template <typename F>
void for_each_report(const std::uint8_t* data, std::size_t size, F&& f) {
  std::size_t o = 0;
  while (o < size) {
    std::size_t n = data[o++] % 66;
    if (n > size - o) n = size - o;
    f(ByteView{data + o, n});
    o += n;
  }
}

}  // namespace deixis::devices::fuzz
