// GLSL 3.30 core sources of the renderer's programs, and their linking.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES
#endif
#include <GL/glcorearb.h>

#include <string>

namespace storey::renderer::detail {

// The program of a vertex and a fragment shader; 0 with the driver's log in *error when either
// does not compile or they do not link.
GLuint link_program(const char* vertex, const char* fragment, std::string* error);

inline constexpr const char* kSceneVertexShader = R"glsl(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;
layout(location = 4) in mat4 a_model;  // per instance, locations 4..7
layout(location = 8) in vec4 a_label;  // per instance
layout(location = 9) in float a_kind;  // per vertex: palette index + 1, 0 for the instance's
uniform vec3 u_palette[128];
uniform mat4 u_view;
uniform mat4 u_projection;
uniform mat3 u_uv_transform;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
out float v_depth;
flat out vec4 v_label;
void main() {
  vec4 world = a_model * vec4(a_position, 1.0);
  mat3 m = mat3(a_model);
  // The cofactor matrix turns normals correctly under non-uniform scale; its sign follows det.
  mat3 cofactor = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
  float det = dot(m[0], cofactor[0]);
  v_normal = (det < 0.0 ? -1.0 : 1.0) * (cofactor * a_normal);
  v_world = world.xyz;
  v_uv = (u_uv_transform * vec3(a_uv, 1.0)).xy;
  v_color = a_color;
  int kind = int(a_kind + 0.5);
  v_label = kind > 0 && kind <= 128 ? vec4(u_palette[kind - 1], 1.0) : a_label;
  vec4 eye = u_view * world;
  v_depth = -eye.z;
  gl_Position = u_projection * eye;
}
)glsl";

inline constexpr const char* kSceneFragmentShader = R"glsl(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
in float v_depth;
flat in vec4 v_label;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_depth;
layout(location = 2) out vec4 o_label;
uniform sampler2D u_texture;
uniform sampler2DShadow u_shadow_map;
uniform bool u_has_texture;
uniform vec4 u_base_color;
uniform int u_alpha_mode;  // 0 opaque, 1 mask, 2 blend
uniform float u_alpha_cutoff;
uniform bool u_unlit;
uniform bool u_shade;  // false in a pass that only writes depth and labels
uniform float u_metallic;
uniform float u_roughness;
uniform vec3 u_emissive;
uniform vec3 u_camera;
uniform vec3 u_sun_direction;
uniform vec3 u_sun_color;
uniform vec3 u_sky_color;
uniform vec3 u_ground_color;
uniform bool u_shadows;
uniform mat4 u_light_matrix;
const float PI = 3.14159265358979;

vec3 to_srgb(vec3 c) {
  return mix(pow(c, vec3(0.41666)) * 1.055 - vec3(0.055), c * 12.92,
             vec3(lessThanEqual(c, vec3(0.0031308))));
}

float sun_visibility(vec3 n) {
  if (!u_shadows) return 1.0;
  vec4 p = u_light_matrix * vec4(v_world + n * 0.02, 1.0);
  vec3 q = p.xyz / p.w * 0.5 + 0.5;
  if (q.x < 0.0 || q.x > 1.0 || q.y < 0.0 || q.y > 1.0 || q.z > 1.0) return 1.0;
  vec2 texel = 1.0 / vec2(textureSize(u_shadow_map, 0));
  float sum = 0.0;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      sum += texture(u_shadow_map, vec3(q.xy + vec2(i, j) * texel, q.z - 0.0005));
  return sum / 9.0;
}

void main() {
  vec4 base = u_base_color * v_color;
  if (u_has_texture) base *= texture(u_texture, v_uv);
  if (u_alpha_mode == 1 && base.a < u_alpha_cutoff) discard;
  if (u_alpha_mode != 2) base.a = 1.0;
  vec3 color = base.rgb;
  if (u_shade && !u_unlit) {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(u_camera - v_world);
    vec3 l = u_sun_direction;
    vec3 h = normalize(l + v);
    float nl = max(dot(n, l), 0.0), nv = max(dot(n, v), 1e-4);
    float nh = max(dot(n, h), 0.0), vh = max(dot(v, h), 0.0);
    float roughness = clamp(u_roughness, 0.04, 1.0);
    float a2 = roughness * roughness * roughness * roughness;
    float d = a2 / (PI * pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
    float k = (roughness + 1.0) * (roughness + 1.0) / 8.0;
    float g = nv / (nv * (1.0 - k) + k) * nl / (nl * (1.0 - k) + k);
    vec3 f0 = mix(vec3(0.04), base.rgb, u_metallic);
    vec3 f = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
    vec3 specular = d * g * f / max(4.0 * nv * nl, 1e-4);
    vec3 diffuse = (1.0 - f) * (1.0 - u_metallic) * base.rgb / PI;
    vec3 direct = (diffuse + specular) * u_sun_color * nl * sun_visibility(n);
    vec3 ambient_light = mix(u_ground_color, u_sky_color, 0.5 + 0.5 * n.y);
    vec3 ambient = ambient_light * (base.rgb * (1.0 - u_metallic) + f0 * u_metallic);
    color = direct + ambient;
  }
  color += u_emissive;
  o_color = vec4(to_srgb(clamp(color, 0.0, 1.0)), base.a);
  o_depth = vec4(v_depth, 0.0, 0.0, 1.0);
  o_label = v_label;
}
)glsl";

inline constexpr const char* kShadowVertexShader = R"glsl(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 4) in mat4 a_model;
uniform mat4 u_light_matrix;
void main() { gl_Position = u_light_matrix * a_model * vec4(a_position, 1.0); }
)glsl";

inline constexpr const char* kShadowFragmentShader = R"glsl(#version 330 core
void main() {}
)glsl";

}  // namespace storey::renderer::detail
