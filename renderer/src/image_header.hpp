// An image's size from its header, without decoding it (materials.cpp): checked against a pixel
// budget before OpenCV allocates the pixels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

namespace storey::renderer::detail {

// Width and height from a PNG, JPEG or WebP header; nullopt for anything else or a header cut
// short.
struct ImageSize {
  std::uint64_t width = 0, height = 0;
  const char* format = "";
};
std::optional<ImageSize> image_size(const unsigned char* bytes, std::size_t size);

}  // namespace storey::renderer::detail
