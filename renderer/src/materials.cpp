// A glTF's textures and materials: images decoded to RGBA8 (tinygltf's image callback), textures
// with their samplers, and metallic-roughness materials with the extensions the renderer draws.
#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "model_internal.hpp"

namespace storey::renderer::detail {

void Loader::load_textures() {
  texture_of_gltf_.assign(gltf_.textures.size(), -1);
  for (std::size_t i = 0; i < gltf_.textures.size(); ++i) {
    const tinygltf::Texture& t = gltf_.textures[i];
    if (!valid_index(t.source, gltf_.images)) continue;  // e.g. only an extension's source
    const tinygltf::Image& image = gltf_.images[static_cast<std::size_t>(t.source)];
    if (image.width <= 0 || image.height <= 0 || image.image.empty()) {
      error(fmt::format("image {} ('{}') has no pixels: it could not be read or decoded", t.source,
                        image.uri.empty() ? image.name : image.uri));
      continue;
    }
    Texture out;
    out.width = image.width;
    out.height = image.height;
    const std::size_t pixels =
        static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
    const int comps = image.component;
    const int bytes = image.bits == 16 ? 2 : 1;
    if (comps < 1 || comps > 4 ||
        image.image.size() < pixels * static_cast<std::size_t>(comps * bytes)) {
      error(fmt::format("image {} has an unexpected layout", t.source));
      continue;
    }
    out.rgba.resize(pixels * 4);
    for (std::size_t p = 0; p < pixels; ++p) {
      std::uint8_t c[4] = {0, 0, 0, 255};
      for (int k = 0; k < comps; ++k) {
        // 16-bit channels are little-endian as decoded: the high byte is the second.
        const std::size_t at = (p * static_cast<std::size_t>(comps) + static_cast<std::size_t>(k)) *
                               static_cast<std::size_t>(bytes);
        c[k] = image.image[at + static_cast<std::size_t>(bytes - 1)];
      }
      if (comps == 1 || comps == 2) {  // grey, grey + alpha
        const std::uint8_t alpha = comps == 2 ? c[1] : 255;
        c[1] = c[2] = c[0];
        c[3] = alpha;
      }
      std::memcpy(&out.rgba[p * 4], c, 4);
    }
    if (valid_index(t.sampler, gltf_.samplers)) {
      const tinygltf::Sampler& s = gltf_.samplers[static_cast<std::size_t>(t.sampler)];
      out.min_filter = std::max(s.minFilter, 0);
      out.mag_filter = std::max(s.magFilter, 0);
      out.wrap_s = s.wrapS;
      out.wrap_t = s.wrapT;
    }
    texture_of_gltf_[i] = static_cast<int>(model_.textures.size());
    model_.textures.push_back(std::move(out));
  }
}

void Loader::load_materials() {
  for (const tinygltf::Material& m : gltf_.materials) {
    Material out;
    out.name = m.name;
    const auto& pbr = m.pbrMetallicRoughness;
    for (std::size_t k = 0; k < 4 && k < pbr.baseColorFactor.size(); ++k)
      out.base_color[static_cast<Eigen::Index>(k)] = static_cast<float>(pbr.baseColorFactor[k]);
    out.metallic = static_cast<float>(pbr.metallicFactor);
    out.roughness = static_cast<float>(pbr.roughnessFactor);
    for (std::size_t k = 0; k < 3 && k < m.emissiveFactor.size(); ++k)
      out.emissive[static_cast<Eigen::Index>(k)] = static_cast<float>(m.emissiveFactor[k]);
    if (auto it = m.extensions.find("KHR_materials_emissive_strength"); it != m.extensions.end())
      if (it->second.Has("emissiveStrength"))
        out.emissive *= static_cast<float>(number(it->second.Get("emissiveStrength"), 1.0));
    const int texture = pbr.baseColorTexture.index;
    if (texture >= 0) {
      if (!valid_index(texture, gltf_.textures)) {
        error(fmt::format("material '{}': texture {} does not exist", m.name, texture));
      } else {
        out.base_color_texture = texture_of_gltf_[static_cast<std::size_t>(texture)];
      }
      texcoord_.push_back(pbr.baseColorTexture.texCoord);
      const auto it = pbr.baseColorTexture.extensions.find("KHR_texture_transform");
      if (it != pbr.baseColorTexture.extensions.end()) {
        const tinygltf::Value& x = it->second;
        Eigen::Vector2f offset(0, 0), scale(1, 1);
        float rotation = 0.0f;
        if (x.Has("offset") && x.Get("offset").ArrayLen() == 2)
          offset = {static_cast<float>(number(x.Get("offset").Get(0), 0)),
                    static_cast<float>(number(x.Get("offset").Get(1), 0))};
        if (x.Has("scale") && x.Get("scale").ArrayLen() == 2)
          scale = {static_cast<float>(number(x.Get("scale").Get(0), 1)),
                   static_cast<float>(number(x.Get("scale").Get(1), 1))};
        if (x.Has("rotation")) rotation = static_cast<float>(number(x.Get("rotation"), 0));
        if (x.Has("texCoord")) texcoord_.back() = static_cast<int>(number(x.Get("texCoord"), 0));
        Eigen::Matrix3f t = Eigen::Matrix3f::Identity(), r = t, s = t;
        t(0, 2) = offset.x();
        t(1, 2) = offset.y();
        r << std::cos(rotation), std::sin(rotation), 0, -std::sin(rotation), std::cos(rotation), 0,
            0, 0, 1;
        s(0, 0) = scale.x();
        s(1, 1) = scale.y();
        out.uv_transform = t * r * s;
      }
    } else {
      texcoord_.push_back(0);
    }
    if (m.alphaMode == "MASK") out.alpha_mode = AlphaMode::kMask;
    if (m.alphaMode == "BLEND") out.alpha_mode = AlphaMode::kBlend;
    out.alpha_cutoff = static_cast<float>(m.alphaCutoff);
    out.double_sided = m.doubleSided;
    out.unlit = m.extensions.count("KHR_materials_unlit") > 0;
    model_.materials.push_back(std::move(out));
  }
}

namespace {

std::uint64_t big_endian(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

std::uint64_t little_endian(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

std::optional<ImageSize> jpeg_size(const unsigned char* bytes, std::size_t size) {
  // Markers after SOI: FF xx, then (but for RSTn, SOI, EOI and TEM) a 2-byte length that counts
  // itself; a start of frame (C0..CF but DHT C4, JPG C8, DAC CC) holds precision, height, width.
  std::size_t at = 2;
  while (at + 4 <= size) {
    if (bytes[at] != 0xFF) return std::nullopt;
    const unsigned char marker = bytes[at + 1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if ((marker >= 0xD0 && marker <= 0xD8) || marker == 0x01) {
      at += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) return std::nullopt;  // EOI or scan data before a frame
    const std::size_t length = big_endian(bytes + at + 2, 2);
    if (length < 2) return std::nullopt;
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (at + 9 > size || length < 7) return std::nullopt;
      return ImageSize{big_endian(bytes + at + 7, 2), big_endian(bytes + at + 5, 2), "JPEG"};
    }
    at += 2 + length;
  }
  return std::nullopt;
}

std::optional<ImageSize> webp_size(const unsigned char* bytes, std::size_t size) {
  // RIFF, size, WEBP, then the first chunk: VP8X (canvas), VP8L (lossless) or VP8 (lossy).
  if (size < 30) return std::nullopt;
  const unsigned char* chunk = bytes + 12;
  if (std::memcmp(chunk, "VP8X", 4) == 0)
    return ImageSize{little_endian(chunk + 12, 3) + 1, little_endian(chunk + 15, 3) + 1, "WebP"};
  if (std::memcmp(chunk, "VP8L", 4) == 0 && chunk[8] == 0x2F) {
    const std::uint64_t bits = little_endian(chunk + 9, 4);
    return ImageSize{(bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1, "WebP"};
  }
  if (std::memcmp(chunk, "VP8 ", 4) == 0 && chunk[11] == 0x9D && chunk[12] == 0x01 &&
      chunk[13] == 0x2A)
    return ImageSize{little_endian(chunk + 14, 2) & 0x3FFF, little_endian(chunk + 16, 2) & 0x3FFF,
                     "WebP"};
  return std::nullopt;
}

}  // namespace

std::optional<ImageSize> image_size(const unsigned char* bytes, std::size_t size) {
  // PNG: the signature, then the IHDR chunk (length, type, width, height, big-endian).
  if (size >= 24 && std::memcmp(bytes, "\x89PNG\r\n\x1a\n", 8) == 0) {
    if (std::memcmp(bytes + 12, "IHDR", 4) != 0) return std::nullopt;
    return ImageSize{big_endian(bytes + 16, 4), big_endian(bytes + 20, 4), "PNG"};
  }
  if (size >= 4 && bytes[0] == 0xFF && bytes[1] == 0xD8) return jpeg_size(bytes, size);
  if (size >= 12 && std::memcmp(bytes, "RIFF", 4) == 0 && std::memcmp(bytes + 8, "WEBP", 4) == 0)
    return webp_size(bytes, size);
  return std::nullopt;
}

bool decode_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* user) {
  auto& context = *static_cast<LoadContext*>(user);
  const std::string label =
      fmt::format("image {} ('{}')", index, image->uri.empty() ? image->name : image->uri);
  auto fail = [&](const std::string& why) {
    if (err) *err += label + why + "\n";
    return false;
  };
  if (image->bufferView >= 0 && context.gltf) {
    const auto& gltf = *context.gltf;
    const auto view_index = static_cast<std::size_t>(image->bufferView);
    const tinygltf::BufferView* view =
        view_index < gltf.bufferViews.size() ? &gltf.bufferViews[view_index] : nullptr;
    const tinygltf::Buffer* buffer =
        view && view->buffer >= 0 && static_cast<std::size_t>(view->buffer) < gltf.buffers.size()
            ? &gltf.buffers[static_cast<std::size_t>(view->buffer)]
            : nullptr;
    if (!buffer || view->byteLength > buffer->data.size() ||
        view->byteOffset > buffer->data.size() - view->byteLength)
      return fail(fmt::format(": its bufferView {} lies outside its buffer", image->bufferView));
  }
  // The size from the header, against the budget, before the decoder allocates anything; only
  // the formats glTF images come in reach OpenCV (not its TIFF, EXR or HDR readers).
  const std::optional<ImageSize> header =
      size > 0 ? image_size(bytes, static_cast<std::size_t>(size)) : std::nullopt;
  if (!header) return fail(" cannot be decoded: not a PNG, JPEG or WebP image");
  const std::uint64_t pixels = header->width * header->height;
  if (header->width == 0 || header->height == 0)
    return fail(fmt::format(" cannot be decoded: its {} header gives a size of {} x {}",
                            header->format, header->width, header->height));
  if (pixels > context.max_image_pixels)
    return fail(
        fmt::format(" is {} x {} pixels, more than the limit of {} pixels for one image "
                    "(the loader's max_image_pixels)",
                    header->width, header->height, context.max_image_pixels));
  const std::uint64_t max_total = context.max_total_image_pixels != 0
                                      ? context.max_total_image_pixels
                                      : (std::uint64_t{64} << 20) + 16 * context.input_bytes;
  if (pixels > max_total || context.image_pixels > max_total - pixels)
    return fail(
        fmt::format(" ({} x {}) would pass the limit of {} pixels for all images of this "
                    "file (the loader's max_total_image_pixels)",
                    header->width, header->height, max_total));
  context.image_pixels += pixels;
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(cv::Mat(1, size, CV_8UC1, const_cast<unsigned char*>(bytes)),
                           cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    decoded.release();  // OpenCV's words are not for the user: the same error as any bad image
  }
  if (decoded.empty() || static_cast<std::uint64_t>(decoded.cols) != header->width ||
      static_cast<std::uint64_t>(decoded.rows) != header->height) {
    if (!decoded.empty())  // a decoder that read another size than the header's
      return fail(" cannot be decoded: its data do not match its header");
    return fail(" cannot be decoded");
  }
  if (decoded.depth() == CV_16U) decoded.convertTo(decoded, CV_8U, 1.0 / 257.0);
  if (decoded.depth() != CV_8U)
    return fail(fmt::format(" has an unsupported depth (OpenCV type {})", decoded.type()));
  // Converted straight into the image's own pixels.
  image->image.resize(static_cast<std::size_t>(pixels) * 4);
  cv::Mat rgba(decoded.rows, decoded.cols, CV_8UC4, image->image.data());
  switch (decoded.channels()) {
    case 1:
      cv::cvtColor(decoded, rgba, cv::COLOR_GRAY2RGBA);
      break;
    case 3:
      cv::cvtColor(decoded, rgba, cv::COLOR_BGR2RGBA);
      break;
    case 4:
      cv::cvtColor(decoded, rgba, cv::COLOR_BGRA2RGBA);
      break;
    default:
      image->image.clear();
      return fail(fmt::format(" has {} channels", decoded.channels()));
  }
  image->width = rgba.cols;
  image->height = rgba.rows;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  return true;
}

}  // namespace storey::renderer::detail
