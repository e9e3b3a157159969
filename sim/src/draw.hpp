// Seeded draws for the generated worlds (ground_worlds.cpp, buildings.cpp): the same seed gives
// the same sequence on every machine (std::mt19937_64; the distributions are libstdc++'s).
#pragma once

#include <random>
#include <vector>

namespace storey::sim {

class Draw {
 public:
  explicit Draw(unsigned long long seed) : rng_(seed * 2654435761ull + 97) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  template <typename T>
  const T& pick(const std::vector<T>& v) {
    return v[static_cast<std::size_t>(integer(0, static_cast<int>(v.size()) - 1))];
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace storey::sim
