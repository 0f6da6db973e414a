#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace mvf {

// The one random engine of mvfusion. Every algorithm that draws numbers owns one, seeded from
// its options, so equal seeds give equal outputs.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // A seed for an independent stream, e.g. one per frame, so parallel work stays deterministic.
  static std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  // Integer in [lo, hi], both inclusive.
  int UniformInt(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }
  double Normal(double mean, double sigma) {
    return sigma > 0 ? std::normal_distribution<double>(mean, sigma)(engine_) : mean;
  }
  bool Bernoulli(double p) { return Uniform(0.0, 1.0) < p; }
  // Each coordinate N(0, sigma).
  Eigen::Vector3d NormalVector3(double sigma) {
    return Eigen::Vector3d(Normal(0, sigma), Normal(0, sigma), Normal(0, sigma));
  }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace mvf
