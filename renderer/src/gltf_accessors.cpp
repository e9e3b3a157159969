// Reading glTF accessors into floats and indices: component types, normalisation, strides and
// sparse substitution, with every count and offset checked against the buffers first.
#include <fmt/format.h>

#include <algorithm>
#include <cstring>

#include "model_internal.hpp"

namespace storey::renderer::detail {

bool Loader::read_floats(int index, int components, std::vector<float>* out, const char* what) {
  if (!valid_index(index, gltf_.accessors)) {
    error(fmt::format("{}: accessor {} does not exist", what, index));
    return false;
  }
  const tinygltf::Accessor& a = gltf_.accessors[static_cast<std::size_t>(index)];
  const int have = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  if (have != components) {
    error(fmt::format("{}: accessor {} has {} components, expected {}", what, index, have,
                      components));
    return false;
  }
  // Counts are checked against the data before anything is allocated: an accessor cannot
  // have more elements than its buffer view has bytes, and one without a view (all zeros,
  // perhaps made sparse) is limited.
  constexpr std::size_t kMaxElementsWithoutData = std::size_t{1} << 24;
  if (a.bufferView >= 0) {
    const int buffer = valid_index(a.bufferView, gltf_.bufferViews)
                           ? gltf_.bufferViews[static_cast<std::size_t>(a.bufferView)].buffer
                           : -1;
    if (!valid_index(buffer, gltf_.buffers) ||
        a.count > gltf_.buffers[static_cast<std::size_t>(buffer)].data.size()) {
      error(
          fmt::format("{}: accessor {} has more elements than its buffer view holds", what, index));
      return false;
    }
  } else if (a.count > kMaxElementsWithoutData) {
    error(fmt::format("{}: accessor {} has {} elements and no data", what, index, a.count));
    return false;
  }
  if (a.sparse.isSparse &&
      (a.sparse.count < 0 || static_cast<std::size_t>(a.sparse.count) > a.count)) {
    error(fmt::format("{}: accessor {} has a bad sparse count", what, index));
    return false;
  }
  out->assign(a.count * static_cast<std::size_t>(components), 0.0f);
  if (a.bufferView >= 0 && !read_view(a.bufferView, a.byteOffset, a.componentType, a.normalized,
                                      a.count, components, out->data(), what))
    return false;
  if (a.sparse.isSparse) {
    std::vector<float> idx(static_cast<std::size_t>(a.sparse.count));
    std::vector<float> values(static_cast<std::size_t>(a.sparse.count) *
                              static_cast<std::size_t>(components));
    if (!read_view(a.sparse.indices.bufferView, a.sparse.indices.byteOffset,
                   a.sparse.indices.componentType, false, static_cast<std::size_t>(a.sparse.count),
                   1, idx.data(), what) ||
        !read_view(a.sparse.values.bufferView, a.sparse.values.byteOffset, a.componentType,
                   a.normalized, static_cast<std::size_t>(a.sparse.count), components,
                   values.data(), what))
      return false;
    for (std::size_t i = 0; i < idx.size(); ++i) {
      const auto target = static_cast<std::size_t>(idx[i]);
      if (target >= a.count) {
        error(fmt::format("{}: sparse index {} outside accessor {}", what, target, index));
        return false;
      }
      for (int c = 0; c < components; ++c)
        (*out)[target * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)] =
            values[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)];
    }
  }
  return true;
}

bool Loader::read_view(int view_index, std::size_t offset, int component_type, bool normalized,
                       std::size_t count, int components, float* out, const char* what) {
  if (!valid_index(view_index, gltf_.bufferViews)) {
    error(fmt::format("{}: buffer view {} does not exist", what, view_index));
    return false;
  }
  const tinygltf::BufferView& view = gltf_.bufferViews[static_cast<std::size_t>(view_index)];
  if (!valid_index(view.buffer, gltf_.buffers)) {
    error(fmt::format("{}: buffer {} does not exist", what, view.buffer));
    return false;
  }
  const std::vector<unsigned char>& data =
      gltf_.buffers[static_cast<std::size_t>(view.buffer)].data;
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(component_type));
  if (size <= 0) {
    error(fmt::format("{}: unknown component type {}", what, component_type));
    return false;
  }
  const std::size_t element = static_cast<std::size_t>(size) * static_cast<std::size_t>(components);
  const std::size_t stride = view.byteStride ? view.byteStride : element;
  if (view.byteOffset > data.size() || offset > data.size() ||
      (count > 0 && count - 1 > data.size() / stride)) {  // before sums can overflow
    error(fmt::format("{}: accessor data runs past the end of buffer view {}", what, view_index));
    return false;
  }
  const std::size_t begin = view.byteOffset + offset;
  const std::size_t needed = count == 0 ? 0 : stride * (count - 1) + element;
  if (begin + needed > view.byteOffset + view.byteLength || begin + needed > data.size()) {
    error(fmt::format("{}: accessor data runs past the end of buffer view {}", what, view_index));
    return false;
  }
  const unsigned char* base = data.data() + begin;
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* p = base + i * stride;
    for (int c = 0; c < components; ++c) {
      const unsigned char* q = p + static_cast<std::size_t>(c * size);
      float v = 0.0f;
      switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&v, q, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = normalized ? *q / 255.0f : static_cast<float>(*q);
          break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
          const auto s = static_cast<std::int8_t>(*q);
          v = normalized ? std::max(s / 127.0f, -1.0f) : static_cast<float>(s);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          std::uint16_t s;
          std::memcpy(&s, q, 2);
          v = normalized ? s / 65535.0f : static_cast<float>(s);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          std::int16_t s;
          std::memcpy(&s, q, 2);
          v = normalized ? std::max(s / 32767.0f, -1.0f) : static_cast<float>(s);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          std::uint32_t s;
          std::memcpy(&s, q, 4);
          v = static_cast<float>(s);
          break;
        }
        default:
          error(fmt::format("{}: component type {} is not allowed here", what, component_type));
          return false;
      }
      out[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)] = v;
    }
  }
  return true;
}

bool Loader::read_indices(int index, std::vector<std::uint32_t>* out) {
  if (!valid_index(index, gltf_.accessors)) {
    error(fmt::format("indices: accessor {} does not exist", index));
    return false;
  }
  const tinygltf::Accessor& a = gltf_.accessors[static_cast<std::size_t>(index)];
  if (a.sparse.isSparse || a.bufferView < 0) {
    // Rare for indices; read through the float path only when values stay exact.
    std::vector<float> f;
    if (!read_floats(index, 1, &f, "indices")) return false;
    out->assign(f.begin(), f.end());
    return true;
  }
  if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    error(fmt::format("indices: accessor {} is not of an unsigned integer type", index));
    return false;
  }
  const tinygltf::BufferView& view = gltf_.bufferViews[static_cast<std::size_t>(
      valid_index(a.bufferView, gltf_.bufferViews) ? a.bufferView : 0)];
  if (!valid_index(a.bufferView, gltf_.bufferViews) || !valid_index(view.buffer, gltf_.buffers)) {
    error(fmt::format("indices: accessor {} has no valid buffer view", index));
    return false;
  }
  const std::vector<unsigned char>& data =
      gltf_.buffers[static_cast<std::size_t>(view.buffer)].data;
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
  const std::size_t stride = view.byteStride ? view.byteStride : static_cast<std::size_t>(size);
  if (view.byteOffset > data.size() || a.byteOffset > data.size() ||
      (a.count > 0 && a.count - 1 > data.size() / stride)) {  // before sums can overflow
    error(fmt::format("indices: accessor {} runs past the end of its buffer view", index));
    return false;
  }
  const std::size_t begin = view.byteOffset + a.byteOffset;
  const std::size_t needed =
      a.count == 0 ? 0 : stride * (a.count - 1) + static_cast<std::size_t>(size);
  if (begin + needed > view.byteOffset + view.byteLength || begin + needed > data.size()) {
    error(fmt::format("indices: accessor {} runs past the end of its buffer view", index));
    return false;
  }
  out->resize(a.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    const unsigned char* q = data.data() + begin + i * stride;
    std::uint32_t v = 0;
    if (size == 1) v = *q;
    if (size == 2) {
      std::uint16_t s;
      std::memcpy(&s, q, 2);
      v = s;
    }
    if (size == 4) std::memcpy(&v, q, 4);
    (*out)[i] = v;
  }
  return true;
}

}  // namespace storey::renderer::detail
