#pragma once
// A stable fingerprint of a config's values (not of its text: comments and layout do
// not change it), so that a compiled table can refuse to run on another leg.
#include <cstdint>
#include <cstring>
#include <string_view>

#include "springbok/model/leg_config.hpp"

namespace springbok::model {

/// 64-bit FNV-1a over the bytes of the values added, in order.
class Fingerprint {
 public:
  Fingerprint& add(double x) {
    if (x == 0.0) x = 0.0;  // -0 and +0 are the same value
    unsigned char b[sizeof x];
    std::memcpy(b, &x, sizeof x);
    for (unsigned char c : b) mix(c);
    return *this;
  }
  Fingerprint& add(int x) { return add(static_cast<double>(x)); }
  Fingerprint& add(std::string_view s) {
    for (char c : s) mix(static_cast<unsigned char>(c));
    return add(static_cast<double>(s.size()));
  }
  std::uint64_t value() const { return h_; }

 private:
  void mix(unsigned char c) {
    h_ ^= c;
    h_ *= 1099511628211ull;
  }
  std::uint64_t h_ = 14695981039346656037ull;
};

/// Fingerprint of every value of a leg config (its source path excluded).
std::uint64_t leg_config_hash(const LegConfig& config);

}  // namespace springbok::model
