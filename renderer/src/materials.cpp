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

bool decode_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* model) {
  if (image->bufferView >= 0 && model) {
    const auto& gltf = *static_cast<const tinygltf::Model*>(model);
    const auto view_index = static_cast<std::size_t>(image->bufferView);
    const tinygltf::BufferView* view =
        view_index < gltf.bufferViews.size() ? &gltf.bufferViews[view_index] : nullptr;
    const tinygltf::Buffer* buffer =
        view && view->buffer >= 0 && static_cast<std::size_t>(view->buffer) < gltf.buffers.size()
            ? &gltf.buffers[static_cast<std::size_t>(view->buffer)]
            : nullptr;
    if (!buffer || view->byteLength > buffer->data.size() ||
        view->byteOffset > buffer->data.size() - view->byteLength) {
      if (err)
        *err += fmt::format("image {} ('{}'): its bufferView {} lies outside its buffer\n", index,
                            image->uri.empty() ? image->name : image->uri, image->bufferView);
      return false;
    }
  }
  cv::Mat decoded;
  if (size > 0)
    decoded = cv::imdecode(cv::Mat(1, size, CV_8UC1, const_cast<unsigned char*>(bytes)),
                           cv::IMREAD_UNCHANGED);
  if (decoded.empty()) {
    if (err)
      *err += fmt::format("image {} ('{}') cannot be decoded\n", index,
                          image->uri.empty() ? image->name : image->uri);
    return false;
  }
  if (decoded.depth() == CV_16U) decoded.convertTo(decoded, CV_8U, 1.0 / 257.0);
  cv::Mat rgba;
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
      if (err) *err += fmt::format("image {} has {} channels\n", index, decoded.channels());
      return false;
  }
  image->width = rgba.cols;
  image->height = rgba.rows;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.assign(rgba.data, rgba.data + rgba.total() * 4);
  return true;
}

}  // namespace storey::renderer::detail
