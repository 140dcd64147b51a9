// Deterministic train/calibration/test splits from a record's id alone.
//
// The hash is FNV-1a (64-bit) over the seed's eight bytes (little-endian, so every machine agrees) followed
// by the id's bytes, then the splitmix64 finalizer: FNV-1a alone mixes the last bytes poorly into the high
// bits, and ids such as "img/0001/3", "img/0001/4" differ only there. The top 53 bits become a uniform
// u in [0, 1), compared against the cumulative fractions.

#include <navee/core/error.hpp>
#include <navee/io/manifest.hpp>

#include <cmath>

namespace navee {
namespace {

uint64_t fnv1a(uint64_t hash, unsigned char byte) {
  constexpr uint64_t kPrime = 0x100000001b3ULL;
  return (hash ^ byte) * kPrime;
}

uint64_t splitmix64_finalize(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t stable_hash(std::string_view id, uint64_t seed) {
  uint64_t hash = 0xcbf29ce484222325ULL;  // FNV offset basis
  for (int i = 0; i < 8; ++i) hash = fnv1a(hash, static_cast<unsigned char>(seed >> (8 * i)));
  for (const char c : id) hash = fnv1a(hash, static_cast<unsigned char>(c));
  return splitmix64_finalize(hash);
}

}  // namespace

std::string_view split_name(Split s) {
  switch (s) {
    case Split::Train: return "train";
    case Split::Calibration: return "calibration";
    case Split::Test: return "test";
  }
  return "train";
}

std::optional<Split> split_from_name(std::string_view name) {
  if (name == "train") return Split::Train;
  if (name == "calibration" || name == "calib" || name == "val" || name == "validation") return Split::Calibration;
  if (name == "test") return Split::Test;
  return std::nullopt;
}

void validate_split_fractions(const SplitFractions& f) {
  const std::pair<const char*, double> parts[] = {{"train", f.train}, {"calibration", f.calibration}, {"test", f.test}};
  for (const auto& [name, value] : parts) {
    if (!std::isfinite(value) || value < 0.0) fail("split fractions: {} = {} must be a number >= 0", name, value);
  }
  const double sum = f.train + f.calibration + f.test;
  if (std::abs(sum - 1.0) > 1e-6) {
    fail("split fractions: train {} + calibration {} + test {} = {}, expected 1", f.train, f.calibration, f.test, sum);
  }
}

Split split_for_id(std::string_view id, const SplitFractions& fractions, uint64_t seed) {
  validate_split_fractions(fractions);
  const double u = static_cast<double>(stable_hash(id, seed) >> 11) * 0x1.0p-53;  // [0, 1)
  // Scaled by the actual sum so that a zero test share (sum a hair below 1) never receives a record.
  const double x = u * (fractions.train + fractions.calibration + fractions.test);
  if (x < fractions.train) return Split::Train;
  if (x < fractions.train + fractions.calibration) return Split::Calibration;
  return Split::Test;
}

}  // namespace navee
