#pragma once
// Authenticated encryption of every datagram between two deixisd (the link's
// outer layer, service/README.md "Link datagram"). A 32-byte pre-shared key
// per session; each datagram is sealed with XChaCha20-Poly1305 (libsodium),
// its clear header as associated data, its nonce made of sender, receiver,
// epoch and sequence so that it is never reused under one key as long as a
// site's epochs increase (they are its start time in nanoseconds).
// No allocation; the caller owns every buffer.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "../../io/status.hpp"

namespace deixis::service {

inline constexpr std::uint8_t kDatagramMagic[4] = {'D', 'X', 'L', 'K'};
inline constexpr std::uint8_t kDatagramVersion = 1;
inline constexpr std::size_t kDatagramHeaderBytes = 40;
inline constexpr std::size_t kDatagramTagBytes = 16;
inline constexpr std::size_t kDatagramOverhead = kDatagramHeaderBytes + kDatagramTagBytes;
/// Largest sealed datagram accepted or sent (ENet's MTU is set below it).
inline constexpr std::size_t kMaxDatagramBytes = 1500;

/// The clear header of a sealed datagram. Times and sequence are the sender's.
struct DatagramHeader {
  std::uint32_t sender_site = 0;
  std::uint32_t receiver_site = 0;
  std::uint64_t epoch = 0;     ///< sender's start time, ns since 1970; grows across restarts
  std::uint64_t sequence = 0;  ///< per (sender, receiver, epoch), from 1
  std::uint64_t sent_us = 0;   ///< sender's CLOCK_REALTIME at sealing, microseconds
};

/// The session key, derived from the pre-shared key (never used directly).
struct LinkKey {
  std::array<std::uint8_t, 32> bytes{};
};

/// Loads libsodium once; false if it cannot start (no entropy source).
bool crypto_ready() noexcept;

/// Derives the datagram key from a 32-byte pre-shared key.
LinkKey derive_link_key(const std::uint8_t psk[32]) noexcept;

/// Parses 64 hexadecimal digits (spaces and a final newline allowed around them).
Status parse_psk_hex(const std::string& text, std::array<std::uint8_t, 32>& psk);

/// Seals `plain` into `out` (capacity at least plain_size + kDatagramOverhead).
/// Returns the sealed size, 0 if it does not fit.
std::size_t seal_datagram(const LinkKey& key, const DatagramHeader& h, const std::uint8_t* plain,
                          std::size_t plain_size, std::uint8_t* out, std::size_t out_capacity) noexcept;

/// Why a datagram was refused; each is counted by the link.
enum class OpenResult { ok, malformed, auth_failed };

/// Reads the clear header only (for routing before authentication); false when malformed.
bool peek_datagram_header(const std::uint8_t* data, std::size_t size, DatagramHeader& h) noexcept;

/// Authenticates and decrypts. On ok, `plain[0..plain_size)` holds the ENet
/// datagram and `h` the header; nothing is trusted before ok.
OpenResult open_datagram(const LinkKey& key, const std::uint8_t* data, std::size_t size, DatagramHeader& h,
                         std::uint8_t* plain, std::size_t plain_capacity, std::size_t& plain_size) noexcept;

/// Sliding replay window over one sender's (epoch, sequence) pairs, 1024
/// sequences wide. Checked only after authentication, so a forged header
/// cannot move it.
class ReplayWindow {
 public:
  enum class Verdict { fresh, fresh_new_epoch, replayed, stale_epoch, too_old };
  /// Decides and, when fresh, records. A newer epoch (a restarted peer) resets the window.
  Verdict accept(std::uint64_t epoch, std::uint64_t sequence) noexcept;
  std::uint64_t epoch() const noexcept { return epoch_; }
  std::uint64_t highest() const noexcept { return highest_; }

 private:
  static constexpr std::uint64_t kWidth = 1024;
  bool test_and_set(std::uint64_t seq) noexcept;
  std::uint64_t epoch_ = 0, highest_ = 0;
  std::array<std::uint64_t, kWidth / 64> bits_{};
};

}  // namespace deixis::service
