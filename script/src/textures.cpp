// Built-in synthetic textures (the paper's "synthetic textures", Fig. 5): tileable 256 x 256
// patterns generated from a seed, so that the same script gives the same bytes.
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "build.hpp"

namespace storey::script::detail {
namespace {

constexpr int kSize = 256;

// A 32-bit integer hash (lowbias32): the same value on every platform, unlike std::
// distributions.
std::uint32_t hash(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}
double unit(std::uint32_t seed, int a, int b = 0, int c = 0) {
  const std::uint32_t h = hash(seed ^ hash(static_cast<std::uint32_t>(a) * 73856093U ^
                                           hash(static_cast<std::uint32_t>(b) * 19349663U ^
                                                static_cast<std::uint32_t>(c) * 83492791U)));
  return (h & 0xFFFFFF) / static_cast<double>(0x1000000);
}

// Periodic value noise: the lattice wraps at `period` cells so the texture tiles seamlessly.
double value_noise(std::uint32_t seed, double x, double y, int period) {
  const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
  const double fx = x - xi, fy = y - yi;
  auto lattice = [&](int i, int j) {
    return unit(seed, ((i % period) + period) % period, ((j % period) + period) % period);
  };
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = lattice(xi, yi), b = lattice(xi + 1, yi);
  const double c = lattice(xi, yi + 1), d = lattice(xi + 1, yi + 1);
  return (a + (b - a) * sx) * (1 - sy) + (c + (d - c) * sx) * sy;
}

// Fractal noise in 0..1 over the tile; `cells` lattice cells across at the coarsest octave.
double fbm(std::uint32_t seed, int px, int py, int cells, int octaves) {
  double sum = 0, amplitude = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    const int period = cells << o;
    const double scale = static_cast<double>(period) / kSize;
    sum += amplitude * value_noise(seed + 101 * o, px * scale, py * scale, period);
    norm += amplitude;
    amplitude *= 0.5;
  }
  return sum / norm;
}

struct Rgb {
  double r, g, b;
};

Rgb shade(const Eigen::Vector3d& c, double f) {
  return {c.x() * f, c.y() * f, c.z() * f};
}

Rgb pixel(const std::string& pattern, const Eigen::Vector3d& color, std::uint32_t seed, int x,
          int y) {
  if (pattern == "plaster") {
    const double n = fbm(seed, x, y, 8, 5);
    const double grain = unit(seed, x, y, 7) - 0.5;
    return shade(color, 0.93 + 0.1 * (n - 0.5) + 0.03 * grain);
  }
  if (pattern == "concrete") {
    const double n = fbm(seed, x, y, 4, 6);
    const double grain = unit(seed, x, y, 3);
    double f = 0.86 + 0.22 * (n - 0.5) + 0.06 * (grain - 0.5);
    if (grain > 0.985) f *= 0.75;  // pores
    return shade(color, f);
  }
  if (pattern == "carpet") {
    const double n = fbm(seed, x, y, 16, 3);
    const double loop = unit(seed, x / 2, y / 2, 11);
    return shade(color, 0.8 + 0.2 * n + 0.15 * (loop - 0.5));
  }
  if (pattern == "brick") {
    // 8 courses of two bricks, running bond; 4 px of mortar.
    const int course = y / 32;
    const int shift = course % 2 == 0 ? 0 : 64;
    const int bx = ((x + shift) % kSize) / 128;
    const int in_x = (x + shift) % 128, in_y = y % 32;
    if (in_x < 4 || in_y < 4) {
      const double m = 0.9 + 0.1 * unit(seed, x, y, 5);
      return {0.78 * m, 0.76 * m, 0.72 * m};
    }
    const double tint = 0.82 + 0.3 * unit(seed, course, bx, 1);
    const double n = fbm(seed, x, y, 16, 3);
    return shade(color, tint * (0.88 + 0.24 * (n - 0.5)));
  }
  if (pattern == "wood") {
    // Four planks along x, each with a joint at its own place and its own tone.
    const int plank = y / 64;
    const int in_y = y % 64;
    const int joint = static_cast<int>(unit(seed, plank, 0, 2) * kSize);
    const int in_x = ((x - joint) % kSize + kSize) % kSize;
    if (in_y < 2 || in_x < 2) return shade(color, 0.45);
    const double tone = 0.85 + 0.3 * unit(seed, plank, 1, 3);
    const double warp = fbm(seed + 17, x, y, 4, 3);
    const double rings =
        0.5 + 0.5 * std::sin((in_y + 18.0 * warp) * 0.55 + 9.0 * unit(seed, plank, 2, 4));
    return shade(color, tone * (0.84 + 0.16 * rings) * (0.95 + 0.1 * fbm(seed, x, y, 32, 2)));
  }
  if (pattern == "tiles") {
    // 2 x 2 tiles with 3 px of grout.
    const int tx = x / 128, ty = y / 128;
    const int in_x = x % 128, in_y = y % 128;
    if (in_x < 3 || in_y < 3) return {0.66, 0.65, 0.62};
    const double tint = 0.94 + 0.08 * unit(seed, tx, ty, 6);
    const double n = fbm(seed, x, y, 8, 4);
    return shade(color, tint * (0.96 + 0.08 * (n - 0.5)));
  }
  return {color.x(), color.y(), color.z()};
}

void append(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                             static_cast<std::size_t>(size));
}

}  // namespace

std::string synthesize_texture(const std::string& pattern, const Eigen::Vector3d& color,
                               std::uint32_t seed) {
  std::vector<unsigned char> rgb(static_cast<std::size_t>(kSize) * kSize * 3);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const Rgb c = pixel(pattern, color, seed, x, y);
      unsigned char* p = &rgb[(static_cast<std::size_t>(y) * kSize + x) * 3];
      p[0] = static_cast<unsigned char>(std::lround(std::clamp(c.r, 0.0, 1.0) * 255));
      p[1] = static_cast<unsigned char>(std::lround(std::clamp(c.g, 0.0, 1.0) * 255));
      p[2] = static_cast<unsigned char>(std::lround(std::clamp(c.b, 0.0, 1.0) * 255));
    }
  }
  std::string png;
  stbi_write_png_to_func(&append, &png, kSize, kSize, 3, rgb.data(), kSize * 3);
  return png;
}

}  // namespace storey::script::detail
