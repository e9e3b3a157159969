// Draws a Model off-screen: uploaded once (programs, textures, buffers, framebuffers, the shadow
// map), then each frame drawn and read back through a ring of pixel buffers.
#include "storey/renderer/renderer.hpp"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "shaders.hpp"

namespace storey::renderer {
namespace {

using Eigen::Matrix4d;
using Eigen::Matrix4f;
using Eigen::Vector3d;

constexpr int kInstanceFloats = 20;  // mat4 + label colour

// The sun's view of the whole model: an orthographic camera out towards the sun, looking along
// its rays, just wide and deep enough for the model's bounds.
Matrix4f sun_light_matrix(const Eigen::AlignedBox3f& bounds, const Vector3d& sun) {
  const Vector3d centre = bounds.center().cast<double>();
  const double radius = std::max(static_cast<double>(bounds.diagonal().norm()) / 2.0, 1e-3);
  Camera light;
  light.perspective = false;
  light.ymag = radius;
  light.znear = 0.0;
  light.zfar = 2.0 * radius;
  const Vector3d z = sun;
  const Vector3d up = std::abs(z.y()) > 0.99 ? Vector3d::UnitZ() : Vector3d::UnitY();
  const Vector3d x = up.cross(z).normalized(), y = z.cross(x);
  light.world.block<3, 1>(0, 0) = x;
  light.world.block<3, 1>(0, 1) = y;
  light.world.block<3, 1>(0, 2) = z;
  light.world.block<3, 1>(0, 3) = centre + z * radius;
  return (light.projection(1.0) * light.view()).cast<float>();
}

// Copies a read-back image (4 bytes a pixel) out of its pixel buffer, top row first: OpenGL
// reads from the bottom row up.
void copy_flipped(GLuint pbo, int width, int height, std::uint8_t* out) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  glBindBuffer(GL_PIXEL_PACK_BUFFER, pbo);
  const auto* data = static_cast<const std::uint8_t*>(glMapBufferRange(
      GL_PIXEL_PACK_BUFFER, 0, static_cast<GLsizeiptr>(pixels * 4), GL_MAP_READ_BIT));
  if (data == nullptr) return;
  for (int y = 0; y < height; ++y)
    std::memcpy(out + static_cast<std::size_t>(y) * row,
                data + static_cast<std::size_t>(height - 1 - y) * row, row);
  glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
}

}  // namespace

struct Renderer::Impl {
  struct Draw {
    int material = -1;
    GLint base_vertex = 0;
    std::size_t index_offset = 0;  // bytes
    GLsizei index_count = 0;
    std::size_t first_instance = 0;
    GLsizei instance_count = 0;
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // blend draws: world centre
  };
  struct Slot {
    std::array<GLuint, 3> pbo = {0, 0, 0};
    GLsync fence = nullptr;
    std::size_t frame = 0;
    bool busy = false;
  };
  struct Uniforms {
    GLint view, projection, uv_transform, texture, shadow_map, has_texture, base_color, alpha_mode,
        alpha_cutoff, unlit, shade, metallic, roughness, emissive, camera, sun_direction, sun_color,
        sky_color, ground_color, shadows, light_matrix;
  };

  const Model* model = nullptr;
  std::vector<Material> materials;  // the model's, plus the glTF default material at the end
  GLuint program = 0, shadow_program = 0;
  Uniforms u{};
  GLuint vao = 0, vertex_buffer = 0, index_buffer = 0, instance_buffer = 0;
  std::vector<GLuint> textures;
  std::vector<Draw> opaque, blend;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0, linear_depth_rb = 0, label_rb = 0;
  GLuint ms_fbo = 0, ms_color_rb = 0, ms_depth_rb = 0;
  GLuint shadow_fbo = 0, shadow_texture = 0;
  Matrix4f light_matrix = Matrix4f::Identity();
  std::vector<Slot> slots;
  std::size_t draw_calls = 0;

  ~Impl() {
    for (Slot& s : slots) {
      if (s.fence) glDeleteSync(s.fence);
      glDeleteBuffers(3, s.pbo.data());
    }
    if (!textures.empty()) glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
    GLuint buffers[] = {vertex_buffer, index_buffer, instance_buffer};
    glDeleteBuffers(3, buffers);
    glDeleteVertexArrays(1, &vao);
    GLuint rbs[] = {color_rb, depth_rb, linear_depth_rb, label_rb, ms_color_rb, ms_depth_rb};
    glDeleteRenderbuffers(6, rbs);
    GLuint fbos[] = {fbo, ms_fbo, shadow_fbo};
    glDeleteFramebuffers(3, fbos);
    glDeleteTextures(1, &shadow_texture);
    glDeleteProgram(program);
    glDeleteProgram(shadow_program);
  }

  // The model's vertices and indices, concatenated, and its instances in the order of the draws.
  struct Geometry {
    std::vector<float> vertices;
    std::vector<std::uint32_t> indices;
    std::vector<float> instances;  // kInstanceFloats each
  };
  // The steps of Renderer::create, in its order; those that can fail say why in *error.
  bool link_programs(std::string* error);
  bool upload_textures(const Model& model, GLint max_texture, std::string* error);
  Geometry build_draws(const Model& model);
  void upload_geometry(const Geometry& g);
  bool make_framebuffers(const RenderOptions& o, std::string* error);
  void make_read_back_ring(const RenderOptions& o);
  void make_shadow_map(const Model& model, const Vector3d& sun, GLint max_texture);
  void set_scene_uniforms(const Model& model, const Vector3d& sun);
  void make_placeholder_shadow_map();

  // The steps of Renderer::render.
  void draw_frame(const Camera& camera, const RenderOptions& o);
  void draw_scene(const Camera& camera, Shading shading, bool shade);
  void start_read_back(Slot& slot, const RenderOptions& o, std::size_t frame);
  void collect(Slot& slot, const RenderOptions& o, const std::function<void(Frame&&)>& sink);
  void draw_list(const std::vector<Draw>& draws, Shading shading, bool shade);
  // Points the per-instance attributes (matrix at 4..7, label at 8) at the draw's instances
  // and draws them.
  static void issue(const Draw& d) {
    for (GLuint c = 0; c < 5; ++c)
      glVertexAttribPointer(4 + c, 4, GL_FLOAT, GL_FALSE, kInstanceFloats * sizeof(float),
                            reinterpret_cast<const void*>(
                                (d.first_instance * kInstanceFloats + c * 4) * sizeof(float)));
    glDrawElementsInstancedBaseVertex(GL_TRIANGLES, d.index_count, GL_UNSIGNED_INT,
                                      reinterpret_cast<const void*>(d.index_offset),
                                      d.instance_count, d.base_vertex);
  }
  const Material& material(int index) const {
    return materials[index < 0 ? materials.size() - 1 : static_cast<std::size_t>(index)];
  }
};

Renderer::Renderer(const RenderOptions& options) : options_(options), impl_(new Impl) {}
Renderer::~Renderer() = default;

std::size_t Renderer::draw_calls_per_frame() const {
  return impl_->draw_calls;
}

std::unique_ptr<Renderer> Renderer::create(const Model& model, const RenderOptions& options,
                                           const SourceLocation& where,
                                           DiagnosticList& diagnostics) {
  std::string why;
  std::unique_ptr<Renderer> r = create(model, options, &why);
  if (!r) diagnostics.error(where, why);
  return r;
}

std::unique_ptr<Renderer> Renderer::create(const Model& model, const RenderOptions& options,
                                           std::string* error) {
  if (glGetString(GL_VERSION) == nullptr) {
    *error = "no current OpenGL context";
    return nullptr;
  }
  GLint max_size = 0, max_samples = 0, max_texture = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
  if (options.width < 1 || options.height < 1 || options.width > max_size ||
      options.height > max_size) {
    *error =
        fmt::format("image size {}x{} is outside 1..{}", options.width, options.height, max_size);
    return nullptr;
  }
  std::unique_ptr<Renderer> r(new Renderer(options));
  r->options_.msaa = std::clamp(options.msaa, 1, std::max(max_samples, 1));
  r->options_.frames_in_flight = std::clamp(options.frames_in_flight, 1, 8);
  Impl& m = *r->impl_;
  m.model = &model;
  m.materials = model.materials;
  Material fallback;  // glTF's default material
  m.materials.push_back(fallback);

  if (!m.link_programs(error)) return nullptr;
  if (!m.upload_textures(model, max_texture, error)) return nullptr;
  m.upload_geometry(m.build_draws(model));
  const RenderOptions& o = r->options_;
  if (!m.make_framebuffers(o, error)) return nullptr;
  m.make_read_back_ring(o);
  // Sun shadows: one shadow map for the static model, fitted to its bounds.
  const Vector3d sun = (z_up_to_gltf().block<3, 3>(0, 0) * o.sun).normalized();
  if (o.shadows && o.shading == Shading::kLit && !model.bounds.isEmpty())
    m.make_shadow_map(model, sun, max_texture);
  m.set_scene_uniforms(model, sun);
  if (glGetError() == GL_OUT_OF_MEMORY) {
    *error = "the GPU has not enough memory for this model";
    return nullptr;
  }
  return r;
}

bool Renderer::Impl::link_programs(std::string* error) {
  Impl& m = *this;
  m.program = detail::link_program(detail::kSceneVertexShader, detail::kSceneFragmentShader, error);
  if (m.program == 0) return false;
  m.shadow_program =
      detail::link_program(detail::kShadowVertexShader, detail::kShadowFragmentShader, error);
  if (m.shadow_program == 0) return false;
  auto loc = [&](const char* name) { return glGetUniformLocation(m.program, name); };
  m.u = {loc("u_view"),         loc("u_projection"),  loc("u_uv_transform"), loc("u_texture"),
         loc("u_shadow_map"),   loc("u_has_texture"), loc("u_base_color"),   loc("u_alpha_mode"),
         loc("u_alpha_cutoff"), loc("u_unlit"),       loc("u_shade"),        loc("u_metallic"),
         loc("u_roughness"),    loc("u_emissive"),    loc("u_camera"),       loc("u_sun_direction"),
         loc("u_sun_color"),    loc("u_sky_color"),   loc("u_ground_color"), loc("u_shadows"),
         loc("u_light_matrix")};
  return true;
}

// Textures: sRGB, mipmapped unless the sampler says otherwise.
bool Renderer::Impl::upload_textures(const Model& model, GLint max_texture, std::string* error) {
  Impl& m = *this;
  for (const Texture& t : model.textures) {
    if (t.width > max_texture || t.height > max_texture) {
      *error = fmt::format("a {}x{} texture is larger than this GPU's {} pixels", t.width, t.height,
                           max_texture);
      return false;
    }
    GLuint id = 0;
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 t.rgba.data());
    const GLint min_filter = t.min_filter ? t.min_filter : GL_LINEAR_MIPMAP_LINEAR;
    const GLint mag_filter = t.mag_filter ? t.mag_filter : GL_LINEAR;
    if (min_filter != GL_NEAREST && min_filter != GL_LINEAR) glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min_filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag_filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, t.wrap_s);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, t.wrap_t);
    m.textures.push_back(id);
  }
  return true;
}

// One vertex and one index buffer for every primitive; instances grouped by primitive. Opaque
// primitives draw all their instances at once, sorted by material; blended ones draw each
// instance apart, so that they can be sorted back to front for every frame.
Renderer::Impl::Geometry Renderer::Impl::build_draws(const Model& model) {
  Impl& m = *this;
  Geometry g;
  std::vector<float>& vertices = g.vertices;
  std::vector<std::uint32_t>& indices = g.indices;
  std::vector<GLint> base_vertex(model.primitives.size());
  std::vector<std::size_t> index_offset(model.primitives.size());
  for (std::size_t p = 0; p < model.primitives.size(); ++p) {
    const Primitive& prim = model.primitives[p];
    base_vertex[p] = static_cast<GLint>(vertices.size() / Primitive::kFloatsPerVertex);
    index_offset[p] = indices.size() * sizeof(std::uint32_t);
    vertices.insert(vertices.end(), prim.vertices.begin(), prim.vertices.end());
    indices.insert(indices.end(), prim.indices.begin(), prim.indices.end());
  }
  std::vector<std::vector<std::size_t>> by_primitive(model.primitives.size());
  for (std::size_t i = 0; i < model.instances.size(); ++i)
    by_primitive[static_cast<std::size_t>(model.instances[i].primitive)].push_back(i);
  std::vector<float>& instance_data = g.instances;
  instance_data.reserve(model.instances.size() * kInstanceFloats);
  auto push_instance = [&](const Instance& inst) {
    instance_data.insert(instance_data.end(), inst.world.data(), inst.world.data() + 16);
    const auto c = label_color(model.kinds[static_cast<std::size_t>(inst.kind)]);
    instance_data.insert(instance_data.end(), {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, 1.0f});
  };
  for (std::size_t p = 0; p < model.primitives.size(); ++p) {
    if (by_primitive[p].empty()) continue;
    const Primitive& prim = model.primitives[p];
    Impl::Draw d;
    d.material = prim.material;
    d.base_vertex = base_vertex[p];
    d.index_offset = index_offset[p];
    d.index_count = static_cast<GLsizei>(prim.indices.size());
    if (m.material(prim.material).alpha_mode == AlphaMode::kBlend) {
      for (std::size_t i : by_primitive[p]) {
        const Instance& inst = model.instances[i];
        d.first_instance = instance_data.size() / kInstanceFloats;
        d.instance_count = 1;
        d.centre = (inst.world * prim.bounds.center().homogeneous()).hnormalized();
        push_instance(inst);
        m.blend.push_back(d);
      }
    } else {
      d.first_instance = instance_data.size() / kInstanceFloats;
      d.instance_count = static_cast<GLsizei>(by_primitive[p].size());
      for (std::size_t i : by_primitive[p]) push_instance(model.instances[i]);
      m.opaque.push_back(d);
    }
  }
  std::stable_sort(m.opaque.begin(), m.opaque.end(), [](const Impl::Draw& a, const Impl::Draw& b) {
    return a.material < b.material;
  });
  m.draw_calls = m.opaque.size() + m.blend.size();
  return g;
}

// The vertex array: per-vertex attributes at 0..3 and 9 (the vertex's kind), per-instance ones
// at 4..8 (issue() points them at each draw's instances).
void Renderer::Impl::upload_geometry(const Geometry& g) {
  Impl& m = *this;
  const std::vector<float>& vertices = g.vertices;
  const std::vector<std::uint32_t>& indices = g.indices;
  const std::vector<float>& instance_data = g.instances;
  glGenVertexArrays(1, &m.vao);
  glBindVertexArray(m.vao);
  GLuint buffers[3];
  glGenBuffers(3, buffers);
  m.vertex_buffer = buffers[0];
  m.index_buffer = buffers[1];
  m.instance_buffer = buffers[2];
  glBindBuffer(GL_ARRAY_BUFFER, m.vertex_buffer);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
               vertices.data(), GL_STATIC_DRAW);
  constexpr GLsizei stride = Primitive::kFloatsPerVertex * sizeof(float);
  const int sizes[] = {3, 3, 2, 4, 1};
  const GLuint locations[] = {0, 1, 2, 3, 9};
  std::size_t offset = 0;
  for (std::size_t a = 0; a < 5; ++a) {
    glEnableVertexAttribArray(locations[a]);
    glVertexAttribPointer(locations[a], sizes[a], GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offset));
    offset += static_cast<std::size_t>(sizes[a]) * sizeof(float);
  }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.index_buffer);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)), indices.data(),
               GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_buffer);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instance_data.size() * sizeof(float)),
               instance_data.data(), GL_STATIC_DRAW);
  for (GLuint a = 4; a <= 8; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribDivisor(a, 1);
  }
}

// Framebuffers: colour, linear depth and labels at one sample; colour multisampled apart.
bool Renderer::Impl::make_framebuffers(const RenderOptions& o, std::string* error) {
  Impl& m = *this;
  auto renderbuffer = [&](GLenum format, int samples) {
    GLuint id = 0;
    glGenRenderbuffers(1, &id);
    glBindRenderbuffer(GL_RENDERBUFFER, id);
    if (samples > 1)
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, o.width, o.height);
    else
      glRenderbufferStorage(GL_RENDERBUFFER, format, o.width, o.height);
    return id;
  };
  glGenFramebuffers(1, &m.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  m.color_rb = renderbuffer(GL_RGBA8, 1);
  m.linear_depth_rb = renderbuffer(GL_R32F, 1);
  m.label_rb = renderbuffer(GL_RGBA8, 1);
  m.depth_rb = renderbuffer(GL_DEPTH_COMPONENT32F, 1);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.color_rb);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER,
                            m.linear_depth_rb);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_RENDERBUFFER, m.label_rb);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.depth_rb);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    *error = "the off-screen framebuffer is incomplete";
    return false;
  }
  if (o.msaa > 1 && o.color) {
    glGenFramebuffers(1, &m.ms_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m.ms_fbo);
    m.ms_color_rb = renderbuffer(GL_RGBA8, o.msaa);
    m.ms_depth_rb = renderbuffer(GL_DEPTH_COMPONENT32F, o.msaa);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.ms_color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.ms_depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      *error = "the multisampled framebuffer is incomplete";
      return false;
    }
  }
  return true;
}

// Read-back ring: a pixel buffer for each image of each frame in flight.
void Renderer::Impl::make_read_back_ring(const RenderOptions& o) {
  Impl& m = *this;
  m.slots.resize(static_cast<std::size_t>(o.frames_in_flight));
  const auto pixels = static_cast<GLsizeiptr>(o.width) * o.height * 4;
  for (Impl::Slot& s : m.slots) {
    glGenBuffers(3, s.pbo.data());
    for (GLuint pbo : s.pbo) {
      glBindBuffer(GL_PIXEL_PACK_BUFFER, pbo);
      glBufferData(GL_PIXEL_PACK_BUFFER, pixels, nullptr, GL_STREAM_READ);
    }
  }
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

// The shadow map is drawn once here: the model does not move, and neither does the sun.
void Renderer::Impl::make_shadow_map(const Model& model, const Vector3d& sun, GLint max_texture) {
  Impl& m = *this;
  const int size = std::min(4096, max_texture);
  glGenTextures(1, &m.shadow_texture);
  glBindTexture(GL_TEXTURE_2D, m.shadow_texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, size, size, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glGenFramebuffers(1, &m.shadow_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.shadow_fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m.shadow_texture, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  m.light_matrix = sun_light_matrix(model.bounds, sun);
  glViewport(0, 0, size, size);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(2.0f, 4.0f);
  glUseProgram(m.shadow_program);
  glUniformMatrix4fv(glGetUniformLocation(m.shadow_program, "u_light_matrix"), 1, GL_FALSE,
                     m.light_matrix.data());
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_buffer);
  for (const Impl::Draw& d : m.opaque) {
    Impl::issue(d);
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
}

// The scene program's uniforms that stay the same for every frame: samplers, the kinds'
// palette, the sun and the sky.
void Renderer::Impl::set_scene_uniforms(const Model& model, const Vector3d& sun) {
  Impl& m = *this;
  glUseProgram(m.program);
  // Kinds of vertices (storey's merged layout) are looked up in a palette.
  std::vector<float> palette;
  for (std::size_t k = 0; k < model.kinds.size() && k < 128; ++k) {
    const auto c = label_color(model.kinds[k]);
    palette.insert(palette.end(), {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f});
  }
  if (!palette.empty())
    glUniform3fv(glGetUniformLocation(m.program, "u_palette"),
                 static_cast<GLsizei>(palette.size() / 3), palette.data());
  glUniform1i(m.u.texture, 0);
  glUniform1i(m.u.shadow_map, 1);
  glUniform1i(m.u.shadows, m.shadow_texture != 0);
  if (m.shadow_texture == 0) make_placeholder_shadow_map();
  glUniformMatrix4fv(m.u.light_matrix, 1, GL_FALSE, m.light_matrix.data());
  const Eigen::Vector3f sun_f = sun.cast<float>();
  glUniform3fv(m.u.sun_direction, 1, sun_f.data());
  glUniform3f(m.u.sun_color, 2.6f, 2.5f, 2.35f);
  glUniform3f(m.u.sky_color, 0.55f, 0.6f, 0.68f);
  glUniform3f(m.u.ground_color, 0.3f, 0.28f, 0.26f);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, m.shadow_texture);
  glActiveTexture(GL_TEXTURE0);
}

// Without shadows the shadow sampler still gets a depth texture with comparison, so that its
// unit is complete and of the right type on every driver.
void Renderer::Impl::make_placeholder_shadow_map() {
  Impl& m = *this;
  glGenTextures(1, &m.shadow_texture);
  glBindTexture(GL_TEXTURE_2D, m.shadow_texture);
  const float far = 1.0f;
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, 1, 1, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
               &far);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
}

void Renderer::Impl::draw_list(const std::vector<Draw>& draws, Shading shading, bool shade) {
  Impl& m = *this;
  int bound_material = -2;
  for (const Draw& d : draws) {
    if (d.material != bound_material) {
      const Material& mat = m.material(d.material);
      glUniform4fv(m.u.base_color, 1, mat.base_color.data());
      const bool textured = mat.base_color_texture >= 0;
      glUniform1i(m.u.has_texture, textured);
      if (textured)
        glBindTexture(GL_TEXTURE_2D, m.textures[static_cast<std::size_t>(mat.base_color_texture)]);
      glUniformMatrix3fv(m.u.uv_transform, 1, GL_FALSE, mat.uv_transform.data());
      glUniform1i(m.u.alpha_mode, static_cast<int>(mat.alpha_mode));
      glUniform1f(m.u.alpha_cutoff, mat.alpha_cutoff);
      glUniform1i(m.u.unlit, mat.unlit || shading == Shading::kUnlit);
      glUniform1i(m.u.shade, shade);
      glUniform1f(m.u.metallic, mat.metallic);
      glUniform1f(m.u.roughness, mat.roughness);
      glUniform3fv(m.u.emissive, 1, mat.emissive.data());
      if (mat.double_sided)
        glDisable(GL_CULL_FACE);
      else
        glEnable(GL_CULL_FACE);
      bound_material = d.material;
    }
    issue(d);
  }
}

void Renderer::render(const std::vector<Camera>& cameras, std::size_t first_index,
                      const std::function<void(Frame&&)>& sink) {
  Impl& m = *impl_;
  const RenderOptions& o = options_;
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_buffer);
  glUseProgram(m.program);
  glViewport(0, 0, o.width, o.height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);

  // Frame i is drawn while the frames before it, up to the ring's size, are still being read.
  const std::size_t ring = m.slots.size();
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    Impl::Slot& slot = m.slots[i % ring];
    if (slot.busy) m.collect(slot, o, sink);
    m.draw_frame(cameras[i], o);
    m.start_read_back(slot, o, first_index + i);
  }
  const std::size_t n = cameras.size();
  for (std::size_t i = n > ring ? n - ring : 0; i < n; ++i) {
    Impl::Slot& slot = m.slots[i % ring];
    if (slot.busy) m.collect(slot, o, sink);
  }
}

void Renderer::Impl::draw_scene(const Camera& camera, Shading shading, bool shade) {
  Impl& m = *this;
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  m.draw_list(m.opaque, shading, shade);
  if (m.blend.empty()) return;
  // Back to front by the distance of each instance's centre.
  const Eigen::Vector3f eye = camera.position().cast<float>();
  std::vector<Impl::Draw> sorted = m.blend;
  std::stable_sort(sorted.begin(), sorted.end(), [&](const Impl::Draw& a, const Impl::Draw& b) {
    return (a.centre - eye).squaredNorm() > (b.centre - eye).squaredNorm();
  });
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  m.draw_list(sorted, shading, shade);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
}

// Multisampled colour is drawn apart and resolved into the single-sample framebuffer; depth
// and labels take a second pass there at one sample, so that an edge pixel holds one surface's
// depth and label, not an average of two.
void Renderer::Impl::draw_frame(const Camera& camera, const RenderOptions& o) {
  Impl& m = *this;
  const bool aux = o.depth || o.labels;
  const double aspect = static_cast<double>(o.width) / o.height;
  const GLfloat background[] = {o.background.x(), o.background.y(), o.background.z(), 1.0f};
  const GLfloat zero[] = {0, 0, 0, 0};
  const Matrix4f view = camera.view().cast<float>();
  const Matrix4f projection = camera.projection(aspect).cast<float>();
  const Eigen::Vector3f eye = camera.position().cast<float>();
  glUniformMatrix4fv(m.u.view, 1, GL_FALSE, view.data());
  glUniformMatrix4fv(m.u.projection, 1, GL_FALSE, projection.data());
  glUniform3fv(m.u.camera, 1, eye.data());
  if (m.ms_fbo != 0) {
    glBindFramebuffer(GL_FRAMEBUFFER, m.ms_fbo);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0};
    glDrawBuffers(1, buffers);
    glClearBufferfv(GL_COLOR, 0, background);
    glClear(GL_DEPTH_BUFFER_BIT);
    draw_scene(camera, o.shading, true);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.ms_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.fbo);
    glDrawBuffers(1, buffers);
    glBlitFramebuffer(0, 0, o.width, o.height, 0, 0, o.width, o.height, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    if (!aux) return;
    glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
    const GLenum aux_buffers[] = {GL_NONE, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, aux_buffers);
    glClearBufferfv(GL_COLOR, 1, zero);
    glClearBufferfv(GL_COLOR, 2, zero);
    glClear(GL_DEPTH_BUFFER_BIT);
    draw_scene(camera, o.shading, false);
    return;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  const GLenum none = GL_NONE;
  const GLenum buffers[] = {o.color ? GLenum{GL_COLOR_ATTACHMENT0} : none,
                            o.depth ? GLenum{GL_COLOR_ATTACHMENT1} : none,
                            o.labels ? GLenum{GL_COLOR_ATTACHMENT2} : none};
  glDrawBuffers(3, buffers);
  if (o.color) glClearBufferfv(GL_COLOR, 0, background);
  if (o.depth) glClearBufferfv(GL_COLOR, 1, zero);
  if (o.labels) glClearBufferfv(GL_COLOR, 2, zero);
  glClear(GL_DEPTH_BUFFER_BIT);
  draw_scene(camera, o.shading, o.color);
}

// Starts copying the frame's images into the slot's pixel buffers; collect() waits for them.
void Renderer::Impl::start_read_back(Slot& slot, const RenderOptions& o, std::size_t frame) {
  Impl& m = *this;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo);
  const std::array<bool, 3> wanted = {o.color, o.depth, o.labels};
  for (int b = 0; b < 3; ++b) {
    if (!wanted[static_cast<std::size_t>(b)]) continue;
    glReadBuffer(static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + b));
    glBindBuffer(GL_PIXEL_PACK_BUFFER, slot.pbo[static_cast<std::size_t>(b)]);
    if (b == 1)
      glReadPixels(0, 0, o.width, o.height, GL_RED, GL_FLOAT, nullptr);
    else
      glReadPixels(0, 0, o.width, o.height, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  }
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  slot.fence = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
  slot.frame = frame;
  slot.busy = true;
  glFlush();
}

void Renderer::Impl::collect(Slot& slot, const RenderOptions& o,
                             const std::function<void(Frame&&)>& sink) {
  const std::size_t pixels = static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height);
  glClientWaitSync(slot.fence, GL_SYNC_FLUSH_COMMANDS_BIT, 60'000'000'000ull);
  glDeleteSync(slot.fence);
  slot.fence = nullptr;
  slot.busy = false;
  Frame frame;
  frame.index = slot.frame;
  frame.width = o.width;
  frame.height = o.height;
  if (o.color) {
    frame.color.resize(pixels * 4);
    copy_flipped(slot.pbo[0], o.width, o.height, frame.color.data());
  }
  if (o.depth) {
    frame.depth.resize(pixels);
    copy_flipped(slot.pbo[1], o.width, o.height,
                 reinterpret_cast<std::uint8_t*>(frame.depth.data()));
  }
  if (o.labels) {
    frame.labels.resize(pixels * 4);
    copy_flipped(slot.pbo[2], o.width, o.height, frame.labels.data());
  }
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  sink(std::move(frame));
}

Frame Renderer::render_one(const Camera& camera) {
  Frame result;
  render({camera}, 0, [&](Frame&& f) { result = std::move(f); });
  return result;
}

}  // namespace storey::renderer
