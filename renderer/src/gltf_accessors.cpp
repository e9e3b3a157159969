// Reading glTF accessors into floats and indices: component types, normalisation, strides and
// sparse substitution, with every count and offset checked against the buffers, and every
// allocation against the decoding budget, first.
#include <fmt/format.h>

#include <algorithm>
#include <cstring>

#include "model_internal.hpp"

namespace storey::renderer::detail {
namespace {

std::string bytes_text(std::uint64_t bytes) {
  if (bytes >= (std::uint64_t{1} << 30)) return fmt::format("{:.1f} GiB", bytes / 1073741824.0);
  if (bytes >= (std::uint64_t{1} << 20)) return fmt::format("{:.1f} MiB", bytes / 1048576.0);
  if (bytes >= (std::uint64_t{1} << 10)) return fmt::format("{:.1f} KiB", bytes / 1024.0);
  return fmt::format("{} bytes", bytes);
}

float component_as_float(const unsigned char* q, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, q, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *q / 255.0f : static_cast<float>(*q);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto s = static_cast<std::int8_t>(*q);
      return normalized ? std::max(s / 127.0f, -1.0f) : static_cast<float>(s);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t s;
      std::memcpy(&s, q, 2);
      return normalized ? s / 65535.0f : static_cast<float>(s);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t s;
      std::memcpy(&s, q, 2);
      return normalized ? std::max(s / 32767.0f, -1.0f) : static_cast<float>(s);
    }
    default: {  // TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, the only other one view_span accepts
      std::uint32_t s;
      std::memcpy(&s, q, 4);
      return static_cast<float>(s);
    }
  }
}

std::uint32_t component_as_index(const unsigned char* q, int size) {
  if (size == 1) return *q;
  if (size == 2) {
    std::uint16_t s;
    std::memcpy(&s, q, 2);
    return s;
  }
  std::uint32_t v;
  std::memcpy(&v, q, 4);
  return v;
}

bool is_unsigned_integer(int component_type) {
  return component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
         component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

}  // namespace

bool Loader::charge(std::uint64_t bytes, const std::string& what) {
  if (over_budget_) return false;
  if (decoded_bytes_ <= max_decoded_bytes_ && bytes <= max_decoded_bytes_ - decoded_bytes_) {
    decoded_bytes_ += bytes;
    return true;
  }
  over_budget_ = true;
  error(fmt::format(
      "{}: {} more would pass the limit of {} of decoded vertices and indices for this {} of "
      "input (the loader's max_decoded_bytes)",
      what, bytes_text(bytes), bytes_text(max_decoded_bytes_), bytes_text(input_bytes_)));
  return false;
}

std::optional<Loader::ViewSpan> Loader::view_span(int view_index, std::size_t offset,
                                                  int component_type, std::size_t count,
                                                  int components, const char* what) {
  if (!valid_index(view_index, gltf_.bufferViews)) {
    error(fmt::format("{}: buffer view {} does not exist", what, view_index));
    return std::nullopt;
  }
  const tinygltf::BufferView& view = gltf_.bufferViews[static_cast<std::size_t>(view_index)];
  if (!valid_index(view.buffer, gltf_.buffers)) {
    error(fmt::format("{}: buffer {} does not exist", what, view.buffer));
    return std::nullopt;
  }
  const std::vector<unsigned char>& data =
      gltf_.buffers[static_cast<std::size_t>(view.buffer)].data;
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(component_type));
  if (size <= 0 || components < 1 || components > 16) {
    error(fmt::format("{}: unknown component type {}", what, component_type));
    return std::nullopt;
  }
  const std::size_t element = static_cast<std::size_t>(size) * static_cast<std::size_t>(components);
  const std::size_t stride = view.byteStride ? view.byteStride : element;
  // The data must lie in the view and in the buffer. Each term is checked against the buffer's
  // size before it is added, so that no sum overflows.
  const std::size_t have = data.size();
  const std::size_t view_length =
      view.byteOffset > have ? 0 : std::min(view.byteLength, have - view.byteOffset);
  const std::size_t room = offset > view_length ? 0 : view_length - offset;
  if (view.byteOffset > have || offset > view_length ||
      (count > 0 && (count - 1 > room / stride || element > room - stride * (count - 1)))) {
    error(fmt::format("{}: accessor data runs past the end of buffer view {}", what, view_index));
    return std::nullopt;
  }
  return ViewSpan{data.data() + view.byteOffset + offset, stride, size};
}

Loader::Floats Loader::floats(int index, int components, const char* what) {
  if (!valid_index(index, gltf_.accessors)) {
    error(fmt::format("{}: accessor {} does not exist", what, index));
    return nullptr;
  }
  const tinygltf::Accessor& a = gltf_.accessors[static_cast<std::size_t>(index)];
  const int have = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  if (have != components || components < 1) {
    error(fmt::format("{}: accessor {} has {} components, expected {}", what, index, have,
                      components));
    return nullptr;
  }
  int& uses = accessor_uses_[index];
  --uses;
  if (auto it = accessor_cache_.find(index); it != accessor_cache_.end()) {
    Floats shared = it->second;
    if (uses <= 0) accessor_cache_.erase(it);
    return shared;
  }
  const auto comps = static_cast<std::size_t>(components);
  // Counts are checked against the data before anything is allocated: the view must hold
  // count elements, and one without a view (all zeros, perhaps made sparse) is limited.
  constexpr std::size_t kMaxElementsWithoutData = std::size_t{1} << 24;
  std::optional<ViewSpan> span;
  if (a.bufferView >= 0) {
    span = view_span(a.bufferView, a.byteOffset, a.componentType, a.count, components, what);
    if (!span) return nullptr;
  } else if (a.count > kMaxElementsWithoutData) {
    error(fmt::format("{}: accessor {} has {} elements and no data", what, index, a.count));
    return nullptr;
  }
  const bool sparse = a.sparse.isSparse;
  const auto sparse_count = sparse ? static_cast<std::size_t>(std::max(a.sparse.count, 0)) : 0;
  if (sparse && (a.sparse.count < 0 || sparse_count > a.count)) {
    error(fmt::format("{}: accessor {} has a bad sparse count", what, index));
    return nullptr;
  }
  std::optional<ViewSpan> sparse_indices, sparse_values;
  if (sparse) {
    if (!is_unsigned_integer(a.sparse.indices.componentType)) {
      error(fmt::format("{}: accessor {}: sparse indices are not of an unsigned integer type", what,
                        index));
      return nullptr;
    }
    sparse_indices = view_span(a.sparse.indices.bufferView, a.sparse.indices.byteOffset,
                               a.sparse.indices.componentType, sparse_count, 1, what);
    if (!sparse_indices) return nullptr;
    sparse_values = view_span(a.sparse.values.bufferView, a.sparse.values.byteOffset,
                              a.componentType, sparse_count, components, what);
    if (!sparse_values) return nullptr;
  }
  // count <= 2^24 or the bytes of a buffer (< 4 GiB), components <= 16: no overflow.
  if (!charge(std::uint64_t{a.count} * comps * sizeof(float),
              fmt::format("{}: accessor {} ({} elements)", what, index, a.count)))
    return nullptr;
  auto out = std::make_shared<std::vector<float>>(a.count * comps, 0.0f);
  if (span)
    for (std::size_t i = 0; i < a.count; ++i)
      for (std::size_t c = 0; c < comps; ++c)
        (*out)[i * comps + c] = component_as_float(
            span->data + i * span->stride + c * static_cast<std::size_t>(span->component_size),
            a.componentType, a.normalized);
  for (std::size_t i = 0; i < sparse_count; ++i) {
    const std::size_t target = component_as_index(sparse_indices->data + i * sparse_indices->stride,
                                                  sparse_indices->component_size);
    if (target >= a.count) {
      error(fmt::format("{}: sparse index {} outside accessor {}", what, target, index));
      return nullptr;
    }
    for (std::size_t c = 0; c < comps; ++c)
      (*out)[target * comps + c] =
          component_as_float(sparse_values->data + i * sparse_values->stride +
                                 c * static_cast<std::size_t>(sparse_values->component_size),
                             a.componentType, a.normalized);
  }
  if (uses > 0) accessor_cache_[index] = out;
  return out;
}

bool Loader::read_floats(int index, int components, std::vector<float>* out, const char* what) {
  const Floats f = floats(index, components, what);
  if (!f) return false;
  *out = *f;
  return true;
}

bool Loader::read_indices(int index, std::vector<std::uint32_t>* out) {
  if (!valid_index(index, gltf_.accessors)) {
    error(fmt::format("indices: accessor {} does not exist", index));
    return false;
  }
  const tinygltf::Accessor& a = gltf_.accessors[static_cast<std::size_t>(index)];
  if (!is_unsigned_integer(a.componentType)) {
    error(fmt::format("indices: accessor {} is not of an unsigned integer type", index));
    return false;
  }
  if (a.sparse.isSparse || a.bufferView < 0) {
    // Rare for indices; read through the float path (exact up to 2^24).
    const Floats f = floats(index, 1, "indices");
    if (!f) return false;
    if (!charge(std::uint64_t{f->size()} * sizeof(std::uint32_t),
                fmt::format("indices: accessor {}", index)))
      return false;
    out->assign(f->begin(), f->end());
    return true;
  }
  // Index views have no stride in glTF; one that says otherwise is read with it.
  const std::optional<ViewSpan> span =
      view_span(a.bufferView, a.byteOffset, a.componentType, a.count, 1, "indices");
  if (!span) return false;
  --accessor_uses_[index];
  if (!charge(std::uint64_t{a.count} * sizeof(std::uint32_t),
              fmt::format("indices: accessor {} ({} indices)", index, a.count)))
    return false;
  out->resize(a.count);
  for (std::size_t i = 0; i < a.count; ++i)
    (*out)[i] = component_as_index(span->data + i * span->stride, span->component_size);
  return true;
}

}  // namespace storey::renderer::detail
