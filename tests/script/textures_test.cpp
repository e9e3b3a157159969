// Synthetic textures: deterministic, seeded, tileable, valid PNG.
#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include "build.hpp"

namespace storey::script::detail {
namespace {

TEST(Textures, SameSeedSameBytesOtherSeedOtherBytes) {
  const Eigen::Vector3d c(0.6, 0.3, 0.2);
  EXPECT_EQ(synthesize_texture("brick", c, 1), synthesize_texture("brick", c, 1));
  EXPECT_NE(synthesize_texture("brick", c, 1), synthesize_texture("brick", c, 2));
}

TEST(Textures, EveryPatternIsATileable256PixelPng) {
  for (const char* pattern : {"plaster", "brick", "wood", "tiles", "carpet", "concrete"}) {
    const std::string png = synthesize_texture(pattern, {0.7, 0.6, 0.5}, 3);
    int w = 0, h = 0, n = 0;
    unsigned char* pixels = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(png.data()),
                                                  static_cast<int>(png.size()), &w, &h, &n, 3);
    ASSERT_NE(pixels, nullptr) << pattern;
    EXPECT_EQ(w, 256);
    EXPECT_EQ(h, 256);
    // Seamless: the last column is as close to the first as neighbouring columns are.
    double seam = 0, inner = 0;
    for (int y = 0; y < 256; ++y) {
      for (int k = 0; k < 3; ++k) {
        seam += std::abs(pixels[(y * 256 + 255) * 3 + k] - pixels[(y * 256) * 3 + k]);
        inner += std::abs(pixels[(y * 256 + 128) * 3 + k] - pixels[(y * 256 + 127) * 3 + k]);
      }
    }
    EXPECT_LT(seam, 3.0 * inner + 256 * 3 * 8) << pattern;
    // Not a flat colour.
    long sum = 0, sum2 = 0;
    for (int i = 0; i < 256 * 256; ++i) {
      sum += pixels[3 * i];
      sum2 += static_cast<long>(pixels[3 * i]) * pixels[3 * i];
    }
    const double mean = sum / 65536.0;
    EXPECT_GT(sum2 / 65536.0 - mean * mean, 4.0) << pattern;
    stbi_image_free(pixels);
  }
}

}  // namespace
}  // namespace storey::script::detail
