// Turns libFuzzer's bytes into the values the harnesses need: bounded numbers that are usually plausible and
// sometimes hostile (NaN, +-Inf, 0, -1, huge, tiny, or any raw bit pattern), so that both the normal update
// path and the validation paths are explored. An exhausted input reads as zeros.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace dkff_fuzz {

/// A failed property: print it and abort, which libFuzzer reports as a crash with the reproducing input.
#define FUZZ_CHECK(cond, what)                                                                        \
  do {                                                                                                \
    if (!(cond)) {                                                                                    \
      std::fprintf(stderr, "FUZZ_CHECK failed at %s:%d: %s (%s)\n", __FILE__, __LINE__, #cond, what); \
      std::abort();                                                                                   \
    }                                                                                                 \
  } while (0)

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool exhausted() const { return pos_ >= size_; }

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }

  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(byte()) << (8 * i);
    return v;
  }

  bool flag() { return byte() & 1; }

  /// Uniform-ish integer in [lo, hi].
  int range(int lo, int hi) {
    if (hi <= lo) return lo;
    return lo + static_cast<int>(u16() % static_cast<unsigned>(hi - lo + 1));
  }

  /// A plausible value in [lo, hi] (16-bit resolution).
  double real(double lo, double hi) { return lo + (hi - lo) * (u16() / 65535.0); }

  /// Any double, including NaN, infinities, denormals and huge magnitudes.
  double rawDouble() {
    const std::uint64_t bits = u64();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }

  /// A hostile value: one of the special cases a broken sensor or driver produces.
  double special() {
    switch (byte() % 10) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return std::numeric_limits<double>::infinity();
      case 2:
        return -std::numeric_limits<double>::infinity();
      case 3:
        return 0.0;
      case 4:
        return -1.0;
      case 5:
        return 1e300;
      case 6:
        return -1e300;
      case 7:
        return 1e-300;
      case 8:
        return std::numeric_limits<double>::denorm_min();
      default:
        return rawDouble();
    }
  }

  /// Mostly real(lo, hi); about one value in 16 is special(). `hostile` counts how many were special, so a
  /// harness knows whether its inputs were sane.
  double value(double lo, double hi, int* hostile = nullptr) {
    if ((byte() & 15) == 15) {
      if (hostile) ++*hostile;
      return special();
    }
    return real(lo, hi);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace dkff_fuzz
