#include "seal.hpp"

#include <cstring>

#include <sodium.h>

#include "wire.hpp"

namespace deixis::service {

bool crypto_ready() noexcept { return sodium_init() >= 0; }

LinkKey derive_link_key(const std::uint8_t psk[32]) noexcept {
  static_assert(crypto_kdf_KEYBYTES == 32, "libsodium kdf key size");
  LinkKey k;
  // A subkey for the datagram layer only, so the same PSK could key another use later.
  crypto_kdf_derive_from_key(k.bytes.data(), k.bytes.size(), 1, "deixisdL", psk);
  return k;
}

Status parse_psk_hex(const std::string& text, std::array<std::uint8_t, 32>& psk) {
  std::size_t b = 0, e = text.size();
  while (b < e && (text[b] == ' ' || text[b] == '\t' || text[b] == '\n' || text[b] == '\r')) ++b;
  while (e > b && (text[e - 1] == ' ' || text[e - 1] == '\t' || text[e - 1] == '\n' || text[e - 1] == '\r')) --e;
  if (e - b != 64) return Status::error("expected 64 hexadecimal digits (32 bytes), found " + std::to_string(e - b) + " characters");
  for (std::size_t i = 0; i < 32; ++i) {
    int v = 0;
    for (int k = 0; k < 2; ++k) {
      const char c = text[b + 2 * i + std::size_t(k)];
      int d;
      if (c >= '0' && c <= '9') d = c - '0';
      else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
      else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
      else return Status::error("character " + std::to_string(2 * i + std::size_t(k) + 1) + " is not a hexadecimal digit");
      v = v * 16 + d;
    }
    psk[i] = std::uint8_t(v);
  }
  return Status::ok();
}

namespace {

void write_header(const DatagramHeader& h, std::uint8_t* out) noexcept {
  ByteWriter w(out, kDatagramHeaderBytes);
  w.bytes(kDatagramMagic, 4);
  w.u8(kDatagramVersion);
  w.u8(0);  // kind: 0 = ENet datagram
  w.u16(0);
  w.u32(h.sender_site);
  w.u32(h.receiver_site);
  w.u64(h.epoch);
  w.u64(h.sequence);
  w.u64(h.sent_us);
}

void make_nonce(const DatagramHeader& h, std::uint8_t nonce[24]) noexcept {
  static_assert(crypto_aead_xchacha20poly1305_ietf_NPUBBYTES == 24, "nonce size");
  ByteWriter w(nonce, 24);
  w.u32(h.sender_site);
  w.u32(h.receiver_site);
  w.u64(h.epoch);
  w.u64(h.sequence);
}

}  // namespace

bool peek_datagram_header(const std::uint8_t* data, std::size_t size, DatagramHeader& h) noexcept {
  if (size < kDatagramOverhead || size > kMaxDatagramBytes) return false;
  ByteReader r(data, kDatagramHeaderBytes);
  std::uint8_t magic[4];
  r.take(magic, 4);
  if (std::memcmp(magic, kDatagramMagic, 4) != 0) return false;
  if (r.u8() != kDatagramVersion) return false;
  if (r.u8() != 0 || r.u16() != 0) return false;
  h.sender_site = r.u32();
  h.receiver_site = r.u32();
  h.epoch = r.u64();
  h.sequence = r.u64();
  h.sent_us = r.u64();
  return r.ok && h.sequence != 0 && h.epoch != 0;
}

std::size_t seal_datagram(const LinkKey& key, const DatagramHeader& h, const std::uint8_t* plain,
                          std::size_t plain_size, std::uint8_t* out, std::size_t out_capacity) noexcept {
  if (plain_size + kDatagramOverhead > out_capacity || plain_size + kDatagramOverhead > kMaxDatagramBytes) return 0;
  write_header(h, out);
  std::uint8_t nonce[24];
  make_nonce(h, nonce);
  unsigned long long clen = 0;
  crypto_aead_xchacha20poly1305_ietf_encrypt(out + kDatagramHeaderBytes, &clen, plain, plain_size, out,
                                             kDatagramHeaderBytes, nullptr, nonce, key.bytes.data());
  return kDatagramHeaderBytes + std::size_t(clen);
}

OpenResult open_datagram(const LinkKey& key, const std::uint8_t* data, std::size_t size, DatagramHeader& h,
                         std::uint8_t* plain, std::size_t plain_capacity, std::size_t& plain_size) noexcept {
  plain_size = 0;
  if (!peek_datagram_header(data, size, h)) return OpenResult::malformed;
  const std::size_t clen = size - kDatagramHeaderBytes;
  if (clen - kDatagramTagBytes > plain_capacity) return OpenResult::malformed;
  std::uint8_t nonce[24];
  make_nonce(h, nonce);
  unsigned long long mlen = 0;
  if (crypto_aead_xchacha20poly1305_ietf_decrypt(plain, &mlen, nullptr, data + kDatagramHeaderBytes, clen, data,
                                                 kDatagramHeaderBytes, nonce, key.bytes.data()) != 0)
    return OpenResult::auth_failed;
  plain_size = std::size_t(mlen);
  return OpenResult::ok;
}

bool ReplayWindow::test_and_set(std::uint64_t seq) noexcept {
  const std::uint64_t bit = seq % kWidth;
  std::uint64_t& word = bits_[bit / 64];
  const std::uint64_t mask = std::uint64_t(1) << (bit % 64);
  const bool seen = (word & mask) != 0;
  word |= mask;
  return seen;
}

ReplayWindow::Verdict ReplayWindow::accept(std::uint64_t epoch, std::uint64_t sequence) noexcept {
  if (epoch < epoch_) return Verdict::stale_epoch;
  Verdict fresh = Verdict::fresh;
  if (epoch > epoch_) {
    epoch_ = epoch;
    highest_ = 0;
    bits_.fill(0);
    fresh = Verdict::fresh_new_epoch;
  }
  if (sequence > highest_) {
    // Clear the slots the window slides over (at most its width).
    const std::uint64_t steps = sequence - highest_ < kWidth ? sequence - highest_ : kWidth;
    for (std::uint64_t k = 1; k <= steps; ++k) {
      const std::uint64_t bit = (highest_ + k) % kWidth;
      bits_[bit / 64] &= ~(std::uint64_t(1) << (bit % 64));
    }
    highest_ = sequence;
    test_and_set(sequence);
    return fresh;
  }
  if (highest_ - sequence >= kWidth) return Verdict::too_old;
  return test_and_set(sequence) ? Verdict::replayed : fresh;
}

}  // namespace deixis::service
