#include "sim/renderer.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include "common/profile.h"
#include "sim/mesh_builder.h"

namespace pomona {
namespace {

constexpr int kShadowSize = 2048;
constexpr float kNear = 0.03f, kFar = 30.0f;
constexpr int kSphereRings = 8;
constexpr float kStemRadius = 0.0013f;
// A draw's material: an instance id (instance::kWood ...), or this for the apples, whose ids are
// 1 - instance::kMaxFruit.
constexpr std::uint16_t kApples = 1;

// ---- shaders ---------------------------------------------------------------------------------

// What both vertex shaders share: the camera and light transforms and the outputs to kFs.
#define POMONA_VS_COMMON \
  "uniform mat4 u_view;\n"                                                                  \
  "uniform mat4 u_proj;\n"                                                                  \
  "uniform mat4 u_light_vp;\n"                                                              \
  "uniform int u_field;\n"                                                                  \
  "out vec3 v_world;\nout vec3 v_normal;\nout vec3 v_albedo;\nout vec3 v_local_normal;\n"     \
  "out float v_zcam;\nout vec4 v_light;\nflat out uint v_id;\nflat out float v_blush;\n"      \
  "flat out vec3 v_blush_colour;\nflat out vec2 v_skin;\nout vec3 v_surface;\n"

const char* kStaticVs = "#version 330 core\n" POMONA_VS_COMMON R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_colour;
layout(location = 3) in float a_id;
layout(location = 4) in vec2 a_blade;
layout(location = 5) in float a_material;
uniform mat4 u_model;
void main() {
  vec4 world = u_model * vec4(a_pos, 1.0);
  vec4 c = u_view * world;
  gl_Position = u_proj * c;
  v_world = world.xyz;
  v_normal = mat3(u_model) * a_normal;
  v_local_normal = a_normal;
  v_albedo = a_colour;
  v_zcam = c.z;
  v_light = u_light_vp * world;
  v_id = uint(a_id + 0.5);
  v_blush = 0.0;
  v_blush_colour = a_colour;
  v_skin = vec2(0.0);
  v_surface = vec3(a_blade, a_material);
}
)";

// Fruit are instances of a unit sphere plus a stem; part 1 vertices form the stem. In the field
// scene the sphere takes the fruit's shape (i_shape): height over width, a stem cavity and a
// calyx basin (radial dimples at the poles), a conic taper; it stays inside the unit sphere, the
// collider's.
const char* kFruitVs = "#version 330 core\n" POMONA_VS_COMMON R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_part;
layout(location = 3) in vec3 i_centre;
layout(location = 4) in vec4 i_quat;
layout(location = 5) in vec2 i_size;      // radius, centre-to-anchor distance
layout(location = 6) in vec3 i_colour;
layout(location = 7) in vec4 i_blush;     // blush colour, amount
layout(location = 8) in float i_id;
layout(location = 9) in vec4 i_shape;     // height / width, cavity depth, calyx depth, taper
layout(location = 10) in vec2 i_skin;     // colour class (0 red, 1 bicolour, 2 green), russet
uniform float u_stem_radius;
vec3 rotate(vec4 q, vec3 v) { return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v); }
void main() {
  float r = i_size.x;
  vec3 local;
  vec3 normal = a_normal;
  if (a_part < 0.5) {
    local = a_pos;
    if (u_field == 1) {
      // f(theta) u with theta from the stem end; the normal is u - f'/f e_theta, then scaled.
      float ct = clamp(a_pos.z, -1.0, 1.0), th = acos(ct), st = sqrt(max(1.0 - ct * ct, 0.0));
      float b = 3.14159265 - th;
      float cav = i_shape.y * exp(-th * th / 0.12), cal = i_shape.z * exp(-b * b / 0.08);
      float f = 1.0 - cav - cal;
      float df = cav * 2.0 * th / 0.12 - cal * 2.0 * b / 0.08;
      vec2 cp = st > 1e-4 ? a_pos.xy / st : vec2(1.0, 0.0);
      vec3 e_th = vec3(ct * cp, -st);
      vec3 n = a_pos - (df / f) * e_th;
      float sz = min(i_shape.x, 1.0), sxy = min(1.0 / i_shape.x, 1.0);
      float taper = (1.0 + i_shape.w * f * ct) / (1.0 + abs(i_shape.w));
      local = vec3(f * a_pos.xy * sxy * taper, f * ct * sz);
      normal = normalize(vec3(n.xy / sxy, n.z / sz));
    }
    local *= r;
    v_albedo = i_colour;
    v_blush = i_blush.w;
  } else {
    float z0 = (u_field == 1 ? 0.85 - i_shape.y : 0.85) * r;
    local = vec3(a_pos.xy * u_stem_radius, z0 + a_pos.z * (i_size.y - z0));
    v_albedo = vec3(0.33, 0.28, 0.12);
    v_blush = 0.0;
  }
  vec3 world = i_centre + rotate(i_quat, local);
  vec4 c = u_view * vec4(world, 1.0);
  gl_Position = u_proj * c;
  v_world = world;
  v_normal = rotate(i_quat, normal);
  v_local_normal = a_normal;
  v_zcam = c.z;
  v_light = u_light_vp * vec4(world, 1.0);
  v_id = a_part < 0.5 ? uint(i_id + 0.5) : 60001u;  // stems are labelled as wood
  v_blush_colour = i_blush.rgb;
  v_skin = i_skin;
  v_surface = vec3(0.0);
}
)";

// The CIE standard general sky (ISO 15469): relative luminance from the angle to the sun and the
// zenith angle; kSkyFs draws it behind everything, kFs reads it for nothing but uses the same
// uniforms for the sun.
#define POMONA_FS_SKY \
  "uniform int u_sky;\nuniform float u_sky_zenith;\nuniform vec3 u_sky_colour;\n"             \
  "float cie_f(float g, float c, float d, float e) {\n"                                       \
  "  return 1.0 + c * (exp(d * g) - exp(d * 1.5707963)) + e * cos(g) * cos(g);\n}\n"            \
  "float cie_phi(float z, float a, float b) {\n"                                              \
  "  return z < 1.5697 ? 1.0 + a * exp(b / cos(z)) : 1.0;\n}\n"

const char* kSkyVs = R"(#version 330 core
out vec2 v_ndc;
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  v_ndc = p;
  gl_Position = vec4(p, 1.0, 1.0);
}
)";

const char* kSkyFs = "#version 330 core\n" POMONA_FS_SKY R"(
in vec2 v_ndc;
uniform mat4 u_inv_view_proj;
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;
uniform float u_exposure;
uniform vec3 u_gain;
uniform int u_linear;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_depth;
layout(location = 2) out uint o_id;
void main() {
  vec4 far = u_inv_view_proj * vec4(v_ndc, 1.0, 1.0);
  vec4 near = u_inv_view_proj * vec4(v_ndc, -1.0, 1.0);
  vec3 dir = normalize(far.xyz / far.w - near.xyz / near.w);
  vec3 to_sun = -normalize(u_sun_dir);
  float z = acos(clamp(dir.z, -1.0, 1.0)), zs = acos(clamp(to_sun.z, -1.0, 1.0));
  float g = acos(clamp(dot(dir, to_sun), -1.0, 1.0));
  float rel;
  vec3 tint;
  if (u_sky == 1) {  // clear, type 12: a = -1, b = -0.32, c = 10, d = -3, e = 0.45
    rel = cie_f(g, 10.0, -3.0, 0.45) * cie_phi(z, -1.0, -0.32) /
          (cie_f(zs, 10.0, -3.0, 0.45) * cie_phi(0.0, -1.0, -0.32));
    // Blue at the zenith, whiter towards the horizon and the sun.
    tint = mix(u_sky_colour, vec3(1.0, 0.97, 0.92), clamp(0.25 * (rel - 1.0), 0.0, 0.85));
  } else {  // overcast, type 1: a = 4, b = -0.7, c = 0, d = -1, e = 0
    rel = cie_phi(z, 4.0, -0.7) / cie_phi(0.0, 4.0, -0.7);
    tint = u_sky_colour;
  }
  vec3 c = u_sky_zenith * rel * tint;
  if (u_sky == 1 && g < 0.0047) c += 60.0 * u_sun_rgb;  // the sun's disc, half a degree wide
  c *= u_exposure * u_gain;
  o_colour = u_linear == 1 ? vec4(c, 1.0) : vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
  o_depth = 0.0;
  o_id = 0u;
}
)";

// The colour pass's fragment shader, without its first lines: ColourProgram prefixes the version,
// the switches (u_field, u_shadows, u_occlusion, u_linear) and the surface drawn (u_material: 1 for
// apples, else the instance id of wood, leaves, trellis, ground, robot or backdrop) as constants,
// one program for each combination in use, and every draw holds one material. The rasteriser runs
// every branch of a shader whose condition it cannot decide when compiling, so a switch or a
// material read at run time would cost every pixel every surface's shading, the field scene's
// included, in every frame.
const char* kFsBody = R"(
in vec3 v_world;
in vec3 v_normal;
in vec3 v_albedo;
in vec3 v_local_normal;
in float v_zcam;
in vec4 v_light;
flat in uint v_id;
flat in float v_blush;
flat in vec3 v_blush_colour;
flat in vec2 v_skin;
in vec3 v_surface;
uniform vec3 u_sun_dir;
uniform vec3 u_sun_rgb;
uniform float u_ambient;
uniform float u_exposure;
uniform vec3 u_gain;
uniform vec3 u_cam_pos;
uniform int u_ground;
uniform sampler2DShadow u_shadow_map;
uniform sampler3D u_ao;
uniform vec3 u_ao_min;
uniform vec3 u_ao_scale;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_depth;
layout(location = 2) out uint o_id;
float hash(vec2 p) { return fract(sin(dot(p, vec2(127.1, 311.7))) * 43758.5453); }
float value_noise(vec2 p) {
  vec2 i = floor(p), f = fract(p);
  vec2 u = f * f * (3.0 - 2.0 * f);
  return mix(mix(hash(i), hash(i + vec2(1, 0)), u.x), mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), u.x), u.y);
}
float lit_fraction(vec3 n) {
  if (u_shadows == 0) return 1.0;
  vec3 p = v_light.xyz / v_light.w * 0.5 + 0.5;
  if (p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0 || p.z > 1.0) return 1.0;
  float bias = 0.0015 + 0.002 * (1.0 - abs(dot(n, -u_sun_dir)));
  float s = 0.0;
  for (int dx = -1; dx <= 1; dx += 2)
    for (int dy = -1; dy <= 1; dy += 2)
      s += texture(u_shadow_map, vec3(p.xy + vec2(dx, dy) * 0.5 / 2048.0, p.z - bias));
  return 0.25 * s;
}
// Field apples: lenticels (pale dots), stripes along the meridians on red and bicoloured skins,
// russet round the stem cavity.
vec3 field_skin(vec3 albedo, float a) {
  vec3 u = normalize(v_local_normal);
  float phi = atan(u.y, u.x);
  if (v_skin.x < 1.5) {
    float stripes = value_noise(vec2(phi * 14.0 + a, u.z * 2.5));
    albedo *= mix(1.0, 0.55 + 0.6 * stripes, v_skin.x < 0.5 ? 0.6 : 0.45 * v_blush);
  }
  float dots = smoothstep(0.80, 0.9, value_noise(vec2(phi * 40.0, u.z * 40.0) + a));
  albedo = mix(albedo, vec3(0.85, 0.78, 0.5), 0.45 * dots);
  float russet = v_skin.y * smoothstep(0.55, 0.9, u.z) * (0.5 + value_noise(vec2(phi * 5.0, u.z * 9.0) + a));
  return mix(albedo, vec3(0.42, 0.3, 0.16), clamp(russet, 0.0, 1.0));
}
// Field leaves (the blade coordinates of v_surface): false where the serrated margin cuts the
// blade's outline (teeth leaning to the tip); else the pale midrib, side veins curving to the
// tip and a faint mottle on the albedo.
bool field_leaf(inout vec3 albedo) {
  float u = v_surface.x, v = abs(v_surface.y);
  // The outline's half-width at u (AppendLeaf's: shoulders at u = -0.4 and 0.35).
  float half_w = u < -0.4 ? (u + 1.0) / 0.6 : (u < 0.35 ? 1.0 - 0.2 * (u + 0.4) / 0.75 : 0.8 * (1.0 - u) / 0.65);
  float tooth = fract(u * 12.0 + (v_surface.y > 0.0 ? 0.5 : 0.0));
  if (half_w - v < 0.09 * tooth * smoothstep(0.1, 0.4, half_w)) return false;
  float rib = 1.0 - smoothstep(0.02, 0.05, v / (1.15 - 0.3 * u));
  float q = fract((u - 0.9 * v) * 5.0);
  float vein = (1.0 - smoothstep(0.02, 0.06, min(q, 1.0 - q))) * smoothstep(0.04, 0.08, v) * step(0.08, half_w - v);
  albedo *= (1.0 + 0.25 * vein) * (0.9 + 0.2 * value_noise(v_surface.xy * vec2(3.0, 2.0) + v_world.xy * 37.0));
  albedo = mix(albedo, albedo * 1.6 + vec3(0.04, 0.05, 0.0), 0.8 * rib);
  return true;
}
vec3 ground_cover(vec3 albedo) {
  vec2 p = v_world.xy;
  float n = value_noise(p * 7.0) * value_noise(p * 1.3 + 7.0);
  vec3 grass = vec3(0.16, 0.26, 0.08) * (0.6 + 0.8 * value_noise(p * 45.0)) * (0.8 + 0.4 * n);
  vec3 soil = vec3(0.30, 0.22, 0.15) * (0.7 + 0.6 * n);
  if (u_ground == 0) return grass;
  if (u_ground == 1) return soil;
  if (u_ground == 2) return vec3(0.82, 0.83, 0.85) * (0.9 + 0.1 * n);
  // Mown: a bare strip under the trees, grass alleys striped by the mower between the rows.
  float across = abs(mod(p.y + 1.75, 3.5) - 1.75);
  return across < 0.7 ? soil : grass * (0.85 + 0.3 * step(0.5, fract(p.y * 0.8)));
}
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 albedo = v_albedo;
  float shininess = 0.0, sharpness = 40.0;
  if (u_material == 1u) {
    // Apples: a blush over the ground colour on one side, faint lenticel speckle, some gloss.
    float a = float(v_id) * 2.39996;
    vec3 blush_dir = normalize(vec3(cos(a), sin(a), 0.4));
    float t = v_blush * smoothstep(-0.5, 0.7, dot(normalize(v_local_normal), blush_dir));
    albedo = mix(albedo, v_blush_colour, t);
    albedo *= 0.92 + 0.16 * value_noise(v_local_normal.xy * 18.0 + a);
    shininess = 0.25;
    if (u_field == 1) {
      albedo = field_skin(albedo, a);
      shininess = 0.45;
      sharpness = 80.0;
    }
  } else if (u_material == 60002u) {
    if (u_field == 1 && v_surface.z > 0.5 && !field_leaf(albedo)) discard;
    if (!gl_FrontFacing) albedo = albedo * 1.2 + vec3(0.06, 0.07, 0.02);  // paler underside
    shininess = 0.08;
  } else if (u_material == 60003u && u_field == 1) {
    if (v_surface.z > 2.5) {
      // Treated timber posts: grain along the post, weathering to grey in patches.
      float grain = value_noise(vec2(dot(v_world.xy, vec2(70.0)), v_world.z * 3.0));
      float weathered = value_noise(v_world.xy * 9.0 + v_world.z * 2.0);
      albedo = mix(albedo, vec3(0.40, 0.39, 0.35), 0.6 * weathered) * (0.75 + 0.4 * grain);
    } else if (v_surface.z > 1.5) {
      // Galvanised wire: a dull grey with a tight, bright highlight.
      albedo *= 0.55;
      shininess = 0.9;
      sharpness = 120.0;
    }
  } else if (u_material == 60004u) {
    albedo *= 0.75 + 0.5 * value_noise(v_world.xy * 6.0) * value_noise(v_world.xy * 1.3 + 7.0);
    if (u_field == 1) {
      albedo = ground_cover(albedo);
      if (u_ground == 2) shininess = 0.5;
    }
  } else if (u_material == 60001u) {
    albedo *= 0.8 + 0.4 * value_noise(vec2(v_world.z * 40.0, dot(v_world.xy, vec2(30.0))));
    if (u_field == 1) albedo *= 0.75 + 0.5 * value_noise(vec2(v_world.z * 180.0, dot(v_world.xy, vec2(90.0))));
  }
  float ndl = max(dot(n, -u_sun_dir), 0.0);
  float lit = ndl > 0.0 ? lit_fraction(n) : 0.0;
  vec3 view = normalize(u_cam_pos - v_world);
  vec3 h = normalize(view - u_sun_dir);
  float spec = shininess * pow(max(dot(n, h), 0.0), sharpness) * lit;
  float sky_light = u_occlusion == 1 ? texture(u_ao, (v_world - u_ao_min) * u_ao_scale).r : 1.0;
  vec3 c = albedo * (u_ambient * sky_light * (0.75 + 0.25 * n.z) + u_sun_rgb * ndl * lit) +
           spec * (u_field == 1 ? u_sun_rgb : vec3(1.0));
  c *= u_exposure * u_gain;
  if (u_linear == 1) {
    o_colour = vec4(max(c, vec3(0.0)), 1.0);
  } else {
    c = clamp(c, 0.0, 1.0);
    o_colour = vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
  }
  o_depth = v_zcam;
  o_id = v_id;
}
)";

const char* kShadowFs = R"(#version 330 core
void main() {}
)";

// ---- small GL helpers -------------------------------------------------------------------------

GLuint Compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("renderer: shader compilation failed: ") + log);
  }
  return s;
}

GLuint Link(const char* vs, const char* fs) {
  GLuint p = glCreateProgram();
  const GLuint v = Compile(GL_VERTEX_SHADER, vs), f = Compile(GL_FRAGMENT_SHADER, fs);
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("renderer: shader link failed: ") + log);
  }
  return p;
}

using Mat4 = Eigen::Matrix4f;

// Clip-space projection for OpenCV intrinsics: image row v lands on window row v, so glReadPixels
// returns row 0 = top without a flip (the mirror reverses the winding: glFrontFace(GL_CW)).
Mat4 Projection(const CameraIntrinsics& k) {
  Mat4 p = Mat4::Zero();
  const float w = static_cast<float>(k.width), h = static_cast<float>(k.height);
  p(0, 0) = 2.0f * static_cast<float>(k.fx) / w;
  p(0, 2) = 2.0f * (static_cast<float>(k.cx) + 0.5f) / w - 1.0f;
  p(1, 1) = 2.0f * static_cast<float>(k.fy) / h;
  p(1, 2) = 2.0f * (static_cast<float>(k.cy) + 0.5f) / h - 1.0f;
  p(2, 2) = (kFar + kNear) / (kFar - kNear);
  p(2, 3) = -2.0f * kFar * kNear / (kFar - kNear);
  p(3, 2) = 1.0f;
  return p;
}

struct StaticVertex {
  float pos[3], normal[3], colour[3], id;
  std::int16_t blade[2], material, pad;  // TriangleMesh::surface: u, v (normalised), the Surface
};
struct FruitVertex {
  float pos[3], normal[3], part;
};
struct FruitInstance {
  float centre[3], quat[4], size[2], colour[3], blush[4], id, shape[4], skin[2];
};

void SetMat(GLuint prog, const char* name, const Mat4& m) {
  glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, m.data());
}

}  // namespace

namespace {

// A field condition's light: each figure drawn uniformly in its range when randomising, else
// the range's middle. Sun and ambient are in the nominal keys' units (a white surface facing
// the sun returns sun + ambient); sky_zenith is the sky's zenith luminance in the same units
// (clear: about a tenth of a sunlit white, overcast: a little above the white it lights).
struct Condition {
  Interval elevation_deg, azimuth_deg, sun, ambient, sky_zenith;
  SkyModel sky;
  Eigen::Vector3f sun_colour;
};

Condition ConditionOf(const std::string& preset) {
  const Eigen::Vector3f white(1.0f, 1.0f, 1.0f), warm(1.0f, 0.72f, 0.45f), dim(0.9f, 0.75f, 0.7f);
  if (preset == "front_lit") return {{30, 65}, {-140, -40}, {0.85, 1.2}, {0.2, 0.35}, {0.1, 0.2}, SkyModel::kClear, white};
  if (preset == "backlit") return {{12, 45}, {50, 130}, {0.85, 1.2}, {0.2, 0.35}, {0.1, 0.2}, SkyModel::kClear, white};
  if (preset == "overcast") return {{30, 70}, {-180, 180}, {0.0, 0.12}, {0.45, 0.8}, {0.55, 1.0}, SkyModel::kOvercast, white};
  if (preset == "low_sun") return {{5, 14}, {-180, 180}, {0.5, 0.9}, {0.12, 0.25}, {0.06, 0.14}, SkyModel::kClear, warm};
  // Dusk: the sun below the horizon, a thousandth of daylight and less (the camera's longest
  // exposure at its highest gain leaves the frame dark and noisy).
  if (preset == "dusk") return {{5, 6}, {-180, 180}, {0.0, 0.0}, {0.0002, 0.002}, {0.0002, 0.002}, SkyModel::kOvercast, dim};
  throw std::invalid_argument("render.preset: unknown condition '" + preset + "'");
}

Eigen::Vector3d SunTravel(double elevation_deg, double azimuth_deg) {
  const double el = elevation_deg * M_PI / 180.0, az = azimuth_deg * M_PI / 180.0;
  // The light travels away from the sun's position on the sky.
  return -Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

}  // namespace

Lighting MakeLighting(const RenderConfig& c, Rng* jitter, Rng* sun) {
  Lighting l;
  l.exposure = c.exposure;
  l.shadows = c.shadows;
  l.field_scene = c.field_scene;
  l.ambient_occlusion = c.ambient_occlusion;
  const bool random = jitter && c.randomise;
  Rng* where = sun ? sun : jitter;  // the sun's position
  if (c.preset == "nominal") {
    double elevation = c.sun_elevation_deg, azimuth = c.sun_azimuth_deg;
    l.sun_intensity = c.sun_intensity;
    l.ambient = c.ambient;
    if (random) {
      elevation = std::clamp(elevation + where->Normal(0.0, 15.0), 10.0, 85.0);
      azimuth += where->Uniform(-60.0, 60.0);
      l.sun_intensity *= jitter->Uniform(0.6, 1.3);
      l.ambient *= jitter->Uniform(0.7, 1.3);
    }
    l.sun_direction = SunTravel(elevation, azimuth);
  } else {
    const Condition k = ConditionOf(c.preset);
    auto draw = [&](const Interval& r, Rng* from) { return random ? from->Uniform(r.lo, r.hi) : r.mid(); };
    const double elevation = draw(k.elevation_deg, where), azimuth = draw(k.azimuth_deg, where);
    l.sun_direction = SunTravel(elevation, azimuth);
    l.sun_intensity = draw(k.sun, jitter);
    l.ambient = draw(k.ambient, jitter);
    l.sky_luminance = draw(k.sky_zenith, jitter);
    l.sky = k.sky;
    l.sun_colour = k.sun_colour;
    l.sky_colour = k.sky == SkyModel::kClear ? Eigen::Vector3f(0.45f, 0.62f, 1.0f) : Eigen::Vector3f(0.9f, 0.93f, 1.0f);
  }
  if (random) {
    l.exposure *= std::exp(jitter->Normal(0.0, c.exposure_jitter));
    for (int k = 0; k < 3; ++k) {
      l.colour_gain[k] = static_cast<float>(std::max(0.5, 1.0 + jitter->Normal(0.0, c.colour_jitter)));
    }
  }
  static const std::pair<const char*, Lighting::Ground> kGrounds[] = {
      {"grass", Lighting::Ground::kGrass}, {"soil", Lighting::Ground::kSoil},
      {"mulch", Lighting::Ground::kMulch}, {"mown", Lighting::Ground::kMown}};
  if (c.ground == "random") {
    l.ground = random && c.field_scene ? kGrounds[jitter->UniformInt(0, 3)].second : Lighting::Ground::kGrass;
  } else {
    for (const auto& [name, g] : kGrounds) {
      if (c.ground == name) l.ground = g;
    }
  }
  return l;
}

struct Renderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string renderer_name;

  GLuint static_shadow_prog = 0, fruit_shadow_prog = 0, sky_prog = 0;
  std::map<int, GLuint> colour_progs;  // by ColourProgram's key
  GLuint sky_vao = 0;
  GLuint backdrop_vao = 0, backdrop_vbo = 0;
  GLsizei backdrop_vertices = 0;
  // Sky light reaching each point through the canopies (field scene), a 3D texture over the
  // foliage's box, computed when first needed after the scene or the backdrop changed.
  GLuint ao_tex = 0;
  bool ao_dirty = true;
  Eigen::Vector3f ao_min = Eigen::Vector3f::Zero(), ao_scale = Eigen::Vector3f::Ones();
  std::vector<Eigen::Vector4f> foliage, backdrop_foliage;
  Eigen::Vector3d backdrop_extent = Eigen::Vector3d::Zero();  // added to the shadow map's box
  GLuint static_vao = 0, static_vbo = 0;
  GLuint fruit_vao = 0, fruit_vbo = 0, fruit_ibo = 0, instance_vbo = 0;
  // A vertex buffer's runs of one material each.
  struct Range {
    GLint first = 0;
    GLsizei count = 0;
    std::uint16_t material = 0;
  };
  std::vector<Range> static_ranges, backdrop_ranges;
  GLsizei fruit_mesh_indices = 0, fruit_sphere_indices = 0;  // the stem's follow the sphere's
  GLuint robot_vao = 0, robot_vbo = 0;
  struct RobotPart {
    std::string link;
    GLint first = 0;
    GLsizei count = 0;
  };
  std::vector<RobotPart> robot_parts;
  std::map<std::string, Eigen::Isometry3d> robot_pose;
  std::vector<FruitInstance> instances;
  std::vector<FruitInstance> base_instances;  // rest poses
  size_t triangles = 0;
  bool has_scene = false;

  GLuint fbo = 0, colour_tex = 0, depth_tex = 0, id_tex = 0, depth_rb = 0;
  int fbo_w = 0, fbo_h = 0;
  bool fbo_linear = false;  // float colour for the linear light
  GLuint shadow_fbo = 0, shadow_tex = 0;
  bool shadow_dirty = true;
  Mat4 light_vp = Mat4::Identity();
  Eigen::Vector3d scene_centre = Eigen::Vector3d::Zero();
  double scene_radius = 1.0;
  Lighting lighting;
  ColourSensorConfig sensor;
  Rng sensor_rng{0};
  CameraMotion motion;

  void MakeCurrent() {
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      throw std::runtime_error("renderer: eglMakeCurrent failed");
    }
  }

  void CreateContext();
  void EnsureFramebuffer(int w, int h, bool linear);
  void RenderShadowMap();
  void ComputeAmbientOcclusion();
  void SetUniforms(GLuint prog, const Eigen::Vector3f& cam, bool linear);
  GLuint ColourProgram(bool fruit, std::uint16_t material, bool linear);
  // The program for a draw of fruit (or static) vertices of one material.
  using ProgramFor = std::function<GLuint(bool fruit, std::uint16_t material)>;
  void DrawScene(const ProgramFor& program, const Mat4& view, const Mat4& proj, bool with_robot);
  void UploadInstances() {
    glBindBuffer(GL_ARRAY_BUFFER, instance_vbo);
    glBufferData(GL_ARRAY_BUFFER, instances.size() * sizeof(FruitInstance), instances.data(),
                 GL_DYNAMIC_DRAW);
    shadow_dirty = true;
  }
};

// The process that first made an EGL display. Mesa's EGL (its rasteriser threads, its driver
// state) does not survive fork(): a child forked after its parent rendered would wait forever
// for threads that exist only in the parent, so it is refused up front instead.
pid_t egl_process = 0;

void Renderer::Impl::CreateContext() {
  if (egl_process != 0 && egl_process != getpid()) {
    throw std::runtime_error("renderer: this process was forked from process " + std::to_string(egl_process) +
                             " after it had rendered, and EGL does not survive fork(): render only in the "
                             "children, or start them with multiprocessing's 'spawn' or 'forkserver' context");
  }
  egl_process = getpid();
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (!get_display) throw std::runtime_error("renderer: EGL lacks eglGetPlatformDisplayEXT");
  // Prefer a hardware EGL device; fall back to Mesa's surfaceless platform (llvmpipe).
  if (query_devices && query_device_string) {
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (query_devices(16, devices, &n)) {
      for (EGLint i = 0; i < n && display == EGL_NO_DISPLAY; ++i) {
        const char* ext = query_device_string(devices[i], EGL_EXTENSIONS);
        if (ext && std::strstr(ext, "EGL_MESA_device_software")) continue;
        EGLDisplay d = get_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) display = d;
      }
    }
  }
  if (display == EGL_NO_DISPLAY) {
    EGLDisplay d = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) display = d;
  }
  if (display == EGL_NO_DISPLAY) {
    throw std::runtime_error(
        "renderer: no EGL display (neither a GPU EGL device nor Mesa's surfaceless platform; "
        "install libegl-mesa0 and libgl1-mesa-dri)");
  }
  if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("renderer: eglBindAPI failed");
  const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                             EGL_CONTEXT_OPENGL_PROFILE_MASK,
                             EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, ctx_attr);
  if (context == EGL_NO_CONTEXT) {
    throw std::runtime_error("renderer: cannot create an OpenGL 3.3 core context (EGL error " +
                             std::to_string(eglGetError()) + ")");
  }
  MakeCurrent();
  renderer_name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
}

Renderer::Renderer() : impl_(new Impl) {
  Impl& m = *impl_;
  m.CreateContext();
  m.static_shadow_prog = Link(kStaticVs, kShadowFs);
  m.fruit_shadow_prog = Link(kFruitVs, kShadowFs);
  m.sky_prog = Link(kSkyVs, kSkyFs);
  glGenVertexArrays(1, &m.sky_vao);
  glGenVertexArrays(1, &m.backdrop_vao);
  glGenBuffers(1, &m.backdrop_vbo);
  glGenTextures(1, &m.ao_tex);

  // Shadow map.
  glGenTextures(1, &m.shadow_tex);
  glBindTexture(GL_TEXTURE_2D, m.shadow_tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, kShadowSize, kShadowSize, 0,
               GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glGenFramebuffers(1, &m.shadow_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.shadow_fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m.shadow_tex, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);

  // Fruit template mesh: unit sphere (part 0) and a unit stem along +z (part 1).
  TriangleMesh sphere, stem;
  AppendSphere(sphere, Eigen::Vector3d::Zero(), 1.0, kSphereRings, Eigen::Vector3f::Ones());
  AppendTube(stem, Segment{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1.0, 1.0, -1}, 4,
             Eigen::Vector3f::Ones());
  std::vector<FruitVertex> verts;
  std::vector<std::uint32_t> idx = sphere.indices;
  m.fruit_sphere_indices = static_cast<GLsizei>(idx.size());
  for (size_t i = 0; i < sphere.positions.size(); ++i) {
    const auto& p = sphere.positions[i];
    const auto& n = sphere.normals[i];
    verts.push_back({{p.x(), p.y(), p.z()}, {n.x(), n.y(), n.z()}, 0.0f});
  }
  const std::uint32_t offset = static_cast<std::uint32_t>(verts.size());
  for (size_t i = 0; i < stem.positions.size(); ++i) {
    const auto& p = stem.positions[i];
    const auto& n = stem.normals[i];
    verts.push_back({{p.x(), p.y(), p.z()}, {n.x(), n.y(), n.z()}, 1.0f});
  }
  for (std::uint32_t i : stem.indices) idx.push_back(i + offset);
  m.fruit_mesh_indices = static_cast<GLsizei>(idx.size());

  glGenVertexArrays(1, &m.fruit_vao);
  glBindVertexArray(m.fruit_vao);
  glGenBuffers(1, &m.fruit_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.fruit_vbo);
  glBufferData(GL_ARRAY_BUFFER, verts.size() * sizeof(FruitVertex), verts.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(FruitVertex), (void*)0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(FruitVertex),
                        (void*)offsetof(FruitVertex, normal));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, sizeof(FruitVertex),
                        (void*)offsetof(FruitVertex, part));
  glGenBuffers(1, &m.fruit_ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.fruit_ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, idx.size() * sizeof(std::uint32_t), idx.data(),
               GL_STATIC_DRAW);
  glGenBuffers(1, &m.instance_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_vbo);
  struct Attr {
    GLuint loc;
    GLint size;
    size_t offset;
  };
  for (const Attr& a : {Attr{3, 3, offsetof(FruitInstance, centre)},
                        Attr{4, 4, offsetof(FruitInstance, quat)},
                        Attr{5, 2, offsetof(FruitInstance, size)},
                        Attr{6, 3, offsetof(FruitInstance, colour)},
                        Attr{7, 4, offsetof(FruitInstance, blush)},
                        Attr{8, 1, offsetof(FruitInstance, id)},
                        Attr{9, 4, offsetof(FruitInstance, shape)},
                        Attr{10, 2, offsetof(FruitInstance, skin)}}) {
    glEnableVertexAttribArray(a.loc);
    glVertexAttribPointer(a.loc, a.size, GL_FLOAT, GL_FALSE, sizeof(FruitInstance),
                          (void*)a.offset);
    glVertexAttribDivisor(a.loc, 1);
  }

  glGenVertexArrays(1, &m.static_vao);
  glGenBuffers(1, &m.static_vbo);
  glGenVertexArrays(1, &m.robot_vao);
  glGenBuffers(1, &m.robot_vbo);
  glBindVertexArray(0);
}

Renderer::~Renderer() {
  Impl& m = *impl_;
  if (m.display == EGL_NO_DISPLAY) return;
  eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context);
  glDeleteFramebuffers(1, &m.fbo);
  glDeleteFramebuffers(1, &m.shadow_fbo);
  const GLuint textures[] = {m.colour_tex, m.depth_tex, m.id_tex, m.shadow_tex, m.ao_tex};
  glDeleteTextures(5, textures);
  glDeleteRenderbuffers(1, &m.depth_rb);
  const GLuint buffers[] = {m.static_vbo, m.fruit_vbo, m.fruit_ibo, m.instance_vbo, m.robot_vbo, m.backdrop_vbo};
  glDeleteBuffers(6, buffers);
  const GLuint vaos[] = {m.static_vao, m.fruit_vao, m.robot_vao, m.sky_vao, m.backdrop_vao};
  glDeleteVertexArrays(5, vaos);
  for (GLuint p : {m.static_shadow_prog, m.fruit_shadow_prog, m.sky_prog}) glDeleteProgram(p);
  for (const auto& [key, p] : m.colour_progs) glDeleteProgram(p);
  eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(m.display, m.context);
}

std::string Renderer::gl_renderer() const { return impl_->renderer_name; }
size_t Renderer::triangle_count() const { return impl_->triangles; }

namespace {

FruitInstance MakeInstance(const Fruit& f) {
  FruitInstance in{};
  in.centre[0] = static_cast<float>(f.centre.x());
  in.centre[1] = static_cast<float>(f.centre.y());
  in.centre[2] = static_cast<float>(f.centre.z());
  in.quat[3] = 1.0f;
  in.size[0] = static_cast<float>(f.radius);
  in.size[1] = static_cast<float>((f.stem_anchor - f.centre).norm());
  Eigen::Vector3f base = f.colour, blush = f.colour;
  float amount = 0.0f;
  switch (f.colour_class) {
    case FruitColour::kRed:  // darker streaks of the same red
      blush = f.colour.cwiseProduct(Eigen::Vector3f(0.7f, 0.6f, 0.7f));
      amount = 0.6f;
      break;
    case FruitColour::kBicolour:  // yellow-green ground colour with a red-orange blush
      base = Eigen::Vector3f(0.72f, 0.62f, 0.22f);
      amount = 0.9f;
      break;
    case FruitColour::kGreen:  // a faint yellow cheek
      blush = f.colour + Eigen::Vector3f(0.15f, 0.05f, 0.0f);
      amount = 0.4f;
      break;
  }
  for (int k = 0; k < 3; ++k) {
    in.colour[k] = base[k];
    in.blush[k] = blush[k];
  }
  in.blush[3] = amount;
  in.id = static_cast<float>(f.id);
  // The field scene's shape and skin, a function of the fruit's id: mostly flattened fruit, some
  // conic ones (height / width 0.8 - 1.05, FACTS gives no figure: unconfirmed).
  Rng rng(static_cast<std::uint64_t>(f.id) * 0x9e3779b97f4a7c15ULL, "fruit_shape");
  const bool conic = rng.Bernoulli(0.25);
  in.shape[0] = static_cast<float>(conic ? rng.Uniform(0.95, 1.05) : rng.Uniform(0.8, 0.95));
  in.shape[1] = static_cast<float>(rng.Uniform(0.12, 0.25));  // stem cavity, of the radius
  in.shape[2] = static_cast<float>(rng.Uniform(0.06, 0.15));  // calyx basin
  in.shape[3] = static_cast<float>(conic ? rng.Uniform(0.1, 0.2) : rng.Uniform(0.0, 0.06));
  in.skin[0] = static_cast<float>(static_cast<int>(f.colour_class));
  in.skin[1] = static_cast<float>(rng.Bernoulli(0.3) ? rng.Uniform(0.3, 1.0) : 0.0);  // russet
  return in;
}

void AppendStatic(std::vector<StaticVertex>& out, const TriangleMesh& m, std::uint16_t id) {
  auto unit = [](float x) { return static_cast<std::int16_t>(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f)); };
  for (std::uint32_t i : m.indices) {
    const auto& p = m.positions[i];
    const auto& n = m.normals[i];
    const auto& c = m.colours[i];
    const Eigen::Vector3f s = i < m.surface.size() ? m.surface[i] : Eigen::Vector3f::Zero();
    out.push_back({{p.x(), p.y(), p.z()},
                   {n.x(), n.y(), n.z()},
                   {c.x(), c.y(), c.z()},
                   static_cast<float>(id),
                   {unit(s.x()), unit(s.y())},
                   static_cast<std::int16_t>(s.z()),
                   0});
  }
}

// AppendStatic, noting the run of vertices it added.
template <typename Range>
void AppendStatic(std::vector<StaticVertex>& out, const TriangleMesh& m, std::uint16_t id,
                  std::vector<Range>& ranges) {
  const auto first = static_cast<GLint>(out.size());
  AppendStatic(out, m, id);
  if (out.size() > static_cast<size_t>(first)) {
    ranges.push_back({first, static_cast<GLsizei>(out.size() - first), id});
  }
}

}  // namespace

namespace {

void UploadStatic(GLuint vao, GLuint vbo, const std::vector<StaticVertex>& verts) {
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, verts.size() * sizeof(StaticVertex), verts.data(),
               GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(StaticVertex), (void*)0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(StaticVertex),
                        (void*)offsetof(StaticVertex, normal));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(StaticVertex),
                        (void*)offsetof(StaticVertex, colour));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, sizeof(StaticVertex),
                        (void*)offsetof(StaticVertex, id));
  glEnableVertexAttribArray(4);
  glVertexAttribPointer(4, 2, GL_SHORT, GL_TRUE, sizeof(StaticVertex), (void*)offsetof(StaticVertex, blade));
  glEnableVertexAttribArray(5);
  glVertexAttribPointer(5, 1, GL_SHORT, GL_FALSE, sizeof(StaticVertex), (void*)offsetof(StaticVertex, material));
  glBindVertexArray(0);
}

// A visual shape's triangles in its link's frame.
TriangleMesh VisualMesh(const VisualShape& v) {
  const CollisionShape& g = v.geometry;
  TriangleMesh m;
  switch (g.type) {
    case CollisionShape::Type::kBox:
      AppendBox(m, g.X_LS, 0.5 * g.size, v.colour);
      return m;
    case CollisionShape::Type::kSphere:
      AppendSphere(m, g.X_LS.translation(), g.size.x(), 10, v.colour);
      return m;
    case CollisionShape::Type::kCylinder: {
      const double h = 0.5 * g.size.y();
      AppendTube(m, Segment{g.X_LS * Eigen::Vector3d(0, 0, -h), g.X_LS * Eigen::Vector3d(0, 0, h),
                            g.size.x(), g.size.x(), -1},
                 20, v.colour);
      return m;
    }
    case CollisionShape::Type::kMesh: {
      Assimp::Importer importer;
      const aiScene* scene = importer.ReadFile(
          g.mesh, 0);  // our meshes are triangles already; post-processing PLY crashes assimp 5.2
      if (!scene) {
        throw std::runtime_error("renderer: cannot read mesh '" + g.mesh + "': " +
                                 importer.GetErrorString());
      }
      for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
        const aiMesh* am = scene->mMeshes[i];
        const std::uint32_t first = static_cast<std::uint32_t>(m.positions.size());
        for (unsigned k = 0; k < am->mNumVertices; ++k) {
          const Eigen::Vector3d p(am->mVertices[k].x * g.size.x(), am->mVertices[k].y * g.size.y(),
                                  am->mVertices[k].z * g.size.z());
          const Eigen::Vector3d n = am->mNormals ? Eigen::Vector3d(am->mNormals[k].x, am->mNormals[k].y,
                                                                   am->mNormals[k].z)
                                                 : Eigen::Vector3d::UnitZ();
          Eigen::Vector3f c = v.colour;
          aiColor3D diffuse;
          if (am->mColors[0]) {
            c = Eigen::Vector3f(am->mColors[0][k].r, am->mColors[0][k].g, am->mColors[0][k].b);
          } else if (scene->mMaterials[am->mMaterialIndex]->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) ==
                     AI_SUCCESS) {
            c = Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b);
          }
          m.positions.push_back((g.X_LS * p).cast<float>());
          m.normals.push_back((g.X_LS.linear() * n).normalized().cast<float>());
          m.colours.push_back(c);
        }
        for (unsigned f = 0; f < am->mNumFaces; ++f) {
          if (am->mFaces[f].mNumIndices != 3) continue;
          for (int k = 0; k < 3; ++k) m.indices.push_back(first + am->mFaces[f].mIndices[k]);
        }
      }
      return m;
    }
  }
  return m;
}

}  // namespace

void Renderer::SetRobot(const RobotModel& model) {
  Impl& m = *impl_;
  m.MakeCurrent();
  std::vector<StaticVertex> verts;
  m.robot_parts.clear();
  for (const auto& [name, link] : model.links()) {
    Impl::RobotPart part{name, static_cast<GLint>(verts.size()), 0};
    for (const VisualShape& v : link.visuals) AppendStatic(verts, VisualMesh(v), instance::kRobot);
    part.count = static_cast<GLsizei>(verts.size()) - part.first;
    if (part.count > 0) m.robot_parts.push_back(part);
  }
  UploadStatic(m.robot_vao, m.robot_vbo, verts);
}

void Renderer::SetRobotPose(const std::map<std::string, Eigen::Isometry3d>& X_WL) {
  impl_->robot_pose = X_WL;
}

void Renderer::SetScene(const Orchard& orchard) {
  Impl& m = *impl_;
  m.MakeCurrent();
  for (const Fruit& f : orchard.fruits) {
    if (f.id < 1 || f.id > instance::kMaxFruit) {
      throw std::invalid_argument("renderer: fruit id " + std::to_string(f.id) +
                                  " outside [1, 59999]");
    }
  }
  const OrchardMeshes parts = BuildOrchardMeshes(orchard);
  std::vector<StaticVertex> verts;
  m.static_ranges.clear();
  AppendStatic(verts, parts.wood, instance::kWood, m.static_ranges);
  AppendStatic(verts, parts.leaves, instance::kLeaf, m.static_ranges);
  AppendStatic(verts, parts.trellis, instance::kTrellis, m.static_ranges);
  AppendStatic(verts, parts.ground, instance::kGround, m.static_ranges);
  UploadStatic(m.static_vao, m.static_vbo, verts);

  m.base_instances.clear();
  for (const Fruit& f : orchard.fruits) m.base_instances.push_back(MakeInstance(f));
  m.instances = m.base_instances;
  glBindVertexArray(m.fruit_vao);
  m.UploadInstances();
  glBindVertexArray(0);
  m.triangles = verts.size() / 3 + orchard.fruits.size() * (m.fruit_mesh_indices / 3);

  // The shadow map covers a sphere around the section (ground margin included).
  Eigen::AlignedBox3d box;
  for (const TriangleMesh* t : {&parts.wood, &parts.leaves, &parts.trellis, &parts.fruit}) {
    for (const auto& p : t->positions) box.extend(p.cast<double>());
  }
  if (box.isEmpty()) box.extend(Eigen::Vector3d::Zero());
  box.extend(Eigen::Vector3d(box.min().x(), box.min().y(), 0.0));
  m.scene_centre = box.center();
  m.scene_radius = 0.5 * box.diagonal().norm() + 0.5;
  m.foliage = FoliageOf(orchard);
  m.backdrop_foliage.clear();
  m.backdrop_vertices = 0;
  m.backdrop_ranges.clear();
  m.backdrop_extent.setZero();
  m.ao_dirty = true;
  m.has_scene = true;
  m.shadow_dirty = true;
}

void Renderer::SetColourSensor(const ColourSensorConfig& config, std::uint64_t seed, const CameraMotion& motion) {
  impl_->sensor = config;
  impl_->sensor_rng = Rng(seed, "colour_sensor");
  impl_->motion = motion;
}

void Renderer::SetBackdrop(const Backdrop& backdrop) {
  Impl& m = *impl_;
  m.MakeCurrent();
  std::vector<StaticVertex> verts;
  m.backdrop_ranges.clear();
  AppendStatic(verts, backdrop.rows, instance::kBackdrop, m.backdrop_ranges);
  AppendStatic(verts, backdrop.ground, instance::kGround, m.backdrop_ranges);
  m.triangles = m.triangles - m.backdrop_vertices / 3 + verts.size() / 3;
  m.backdrop_vertices = static_cast<GLsizei>(verts.size());
  UploadStatic(m.backdrop_vao, m.backdrop_vbo, verts);
  m.backdrop_foliage = backdrop.foliage;
  // The shadow map reaches the nearest neighbouring rows, whose shade falls on the section at a
  // low sun across the rows.
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector4f& f : backdrop.foliage) box.extend(f.head<3>().cast<double>());
  m.backdrop_extent = box.isEmpty() ? Eigen::Vector3d::Zero()
                                    : Eigen::Vector3d(0.0, std::min(4.5, 0.5 * box.sizes().y()), 0.0);
  m.ao_dirty = true;
  m.shadow_dirty = true;
}

void Renderer::Impl::ComputeAmbientOcclusion() {
  // Leaf area density (m^2 / m^3) on a 10 cm grid; the sky light at each point of a 20 cm grid
  // is the cosine-weighted mean over nine directions of the hemisphere of exp(-G LAD s) along
  // 2 m, G = 0.5 (leaves facing every way).
  constexpr float kCell = 0.1f, kVis = 0.2f, kReach = 2.0f, kG = 0.5f;
  Eigen::AlignedBox3f box;
  for (const auto* set : {&foliage, &backdrop_foliage}) {
    for (const Eigen::Vector4f& f : *set) box.extend(f.head<3>());
  }
  if (box.isEmpty()) box.extend(Eigen::Vector3f::Zero());
  box.min() -= Eigen::Vector3f::Constant(0.3f);
  box.max() += Eigen::Vector3f::Constant(0.3f);
  box.min().z() = 0.0f;
  const Eigen::Vector3i n = ((box.max() - box.min()) / kCell).array().ceil().cast<int>().max(1);
  std::vector<float> lad(static_cast<size_t>(n.prod()), 0.0f);
  auto cell = [&](const Eigen::Vector3f& p, Eigen::Vector3i* c) {
    *c = ((p - box.min()) / kCell).array().floor().cast<int>();
    return (c->array() >= 0).all() && (c->array() < n.array()).all();
  };
  auto index = [&](const Eigen::Vector3i& c) { return (static_cast<size_t>(c.z()) * n.y() + c.y()) * n.x() + c.x(); };
  Eigen::Vector3i c;
  for (const auto* set : {&foliage, &backdrop_foliage}) {
    for (const Eigen::Vector4f& f : *set) {
      if (cell(f.head<3>(), &c)) lad[index(c)] += f.w() / (kCell * kCell * kCell);
    }
  }
  std::vector<Eigen::Vector3f> dirs{Eigen::Vector3f::UnitZ()};
  std::vector<float> weights{1.0f};
  for (int k = 0; k < 8; ++k) {
    const float az = static_cast<float>(k * M_PI / 4.0), el = static_cast<float>(35.0 * M_PI / 180.0);
    dirs.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    weights.push_back(std::sin(el));
  }
  float total = 0.0f;
  for (float w : weights) total += w;
  const Eigen::Vector3i nv = ((box.max() - box.min()) / kVis).array().ceil().cast<int>().max(1);
  std::vector<std::uint8_t> vis(static_cast<size_t>(nv.prod()));
  const int steps = static_cast<int>(kReach / kCell);
  for (int z = 0; z < nv.z(); ++z) {
    for (int y = 0; y < nv.y(); ++y) {
      for (int x = 0; x < nv.x(); ++x) {
        const Eigen::Vector3f p = box.min() + (Eigen::Vector3f(x, y, z) + Eigen::Vector3f::Constant(0.5f)) * kVis;
        float v = 0.0f;
        for (size_t d = 0; d < dirs.size(); ++d) {
          float depth = 0.0f;
          for (int k = 1; k <= steps; ++k) {
            if (!cell(p + dirs[d] * (k * kCell), &c)) break;
            depth += lad[index(c)];
          }
          v += weights[d] * std::exp(-kG * depth * kCell);
        }
        vis[(static_cast<size_t>(z) * nv.y() + y) * nv.x() + x] =
            static_cast<std::uint8_t>(std::lround(255.0f * v / total));
      }
    }
  }
  glBindTexture(GL_TEXTURE_3D, ao_tex);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage3D(GL_TEXTURE_3D, 0, GL_R8, nv.x(), nv.y(), nv.z(), 0, GL_RED, GL_UNSIGNED_BYTE, vis.data());
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) {
    glTexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
  }
  ao_min = box.min();
  ao_scale = (nv.cast<float>() * kVis).cwiseInverse();
  ao_dirty = false;
}

void Renderer::SetFruitPoses(const std::vector<Eigen::Isometry3d>& X_WF,
                             const std::vector<bool>& hidden) {
  Impl& m = *impl_;
  if (X_WF.size() != m.base_instances.size() || (!hidden.empty() && hidden.size() != X_WF.size())) {
    throw std::invalid_argument("renderer: " + std::to_string(X_WF.size()) + " fruit poses for " +
                                std::to_string(m.base_instances.size()) + " fruit");
  }
  m.MakeCurrent();
  m.instances.clear();
  for (size_t i = 0; i < X_WF.size(); ++i) {
    if (!hidden.empty() && hidden[i]) continue;
    FruitInstance in = m.base_instances[i];
    const Eigen::Quaterniond q(X_WF[i].linear());
    for (int k = 0; k < 3; ++k) in.centre[k] = static_cast<float>(X_WF[i].translation()[k]);
    in.quat[0] = static_cast<float>(q.x());
    in.quat[1] = static_cast<float>(q.y());
    in.quat[2] = static_cast<float>(q.z());
    in.quat[3] = static_cast<float>(q.w());
    m.instances.push_back(in);
  }
  glBindVertexArray(m.fruit_vao);
  m.UploadInstances();
  glBindVertexArray(0);
}

void Renderer::SetLighting(const Lighting& lighting) {
  const Lighting& was = impl_->lighting;
  // The shadow map depends on the sun's direction and on what is drawn.
  if (lighting.sun_direction != was.sun_direction || lighting.shadows != was.shadows ||
      lighting.field_scene != was.field_scene) {
    impl_->shadow_dirty = true;
  }
  impl_->lighting = lighting;
}

void Renderer::Impl::EnsureFramebuffer(int w, int h, bool linear) {
  if (fbo != 0 && w == fbo_w && h == fbo_h && linear == fbo_linear) return;
  if (fbo != 0) {
    glDeleteFramebuffers(1, &fbo);
    const GLuint t[] = {colour_tex, depth_tex, id_tex};
    glDeleteTextures(3, t);
    glDeleteRenderbuffers(1, &depth_rb);
  }
  auto make_tex = [&](GLint internal, GLenum format, GLenum type) {
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
  };
  colour_tex = linear ? make_tex(GL_RGBA32F, GL_RGBA, GL_FLOAT) : make_tex(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE);
  depth_tex = make_tex(GL_R32F, GL_RED, GL_FLOAT);
  id_tex = make_tex(GL_R16UI, GL_RED_INTEGER, GL_UNSIGNED_SHORT);
  glGenRenderbuffers(1, &depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour_tex, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, depth_tex, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, id_tex, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
  const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  glDrawBuffers(3, bufs);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("renderer: framebuffer incomplete at " + std::to_string(w) + " x " +
                             std::to_string(h));
  }
  fbo_w = w;
  fbo_h = h;
  fbo_linear = linear;
}

void Renderer::Impl::DrawScene(const ProgramFor& program, const Mat4& view, const Mat4& proj,
                               bool with_robot) {
  GLuint current = 0;
  auto use = [&](bool fruit, std::uint16_t material) {
    const GLuint p = program(fruit, material);
    if (p == current) return p;
    glUseProgram(p);
    SetMat(p, "u_view", view);
    SetMat(p, "u_proj", proj);
    SetMat(p, "u_light_vp", light_vp);
    SetMat(p, "u_model", Mat4::Identity());
    if (fruit) glUniform1f(glGetUniformLocation(p, "u_stem_radius"), kStemRadius);
    current = p;
    return p;
  };
  auto draw = [&](GLuint vao, const std::vector<Range>& ranges) {
    glBindVertexArray(vao);
    for (const Range& r : ranges) {
      use(false, r.material);
      glDrawArrays(GL_TRIANGLES, r.first, r.count);
    }
  };
  draw(static_vao, static_ranges);
  if (lighting.field_scene) draw(backdrop_vao, backdrop_ranges);
  if (with_robot && !robot_parts.empty()) {
    glBindVertexArray(robot_vao);
    const GLuint p = use(false, instance::kRobot);
    for (const RobotPart& part : robot_parts) {
      const auto it = robot_pose.find(part.link);
      if (it == robot_pose.end()) continue;
      SetMat(p, "u_model", it->second.matrix().cast<float>());
      glDrawArrays(GL_TRIANGLES, part.first, part.count);
    }
  }
  if (!instances.empty()) {
    // The apples, then their stems (wood).
    glBindVertexArray(fruit_vao);
    const auto n = static_cast<GLsizei>(instances.size());
    use(true, kApples);
    glDrawElementsInstanced(GL_TRIANGLES, fruit_sphere_indices, GL_UNSIGNED_INT, nullptr, n);
    use(true, instance::kWood);
    const auto* stem = reinterpret_cast<const void*>(fruit_sphere_indices * sizeof(std::uint32_t));
    glDrawElementsInstanced(GL_TRIANGLES, fruit_mesh_indices - fruit_sphere_indices,
                            GL_UNSIGNED_INT, stem, n);
  }
  glBindVertexArray(0);
}

void Renderer::Impl::RenderShadowMap() {
  const Eigen::Vector3f d = lighting.sun_direction.normalized().cast<float>();
  const Eigen::Vector3f c = scene_centre.cast<float>();
  const float r = static_cast<float>(scene_radius + (lighting.field_scene ? backdrop_extent.norm() : 0.0));
  // Light view: looking along d from outside the scene's bounding sphere.
  const Eigen::Vector3f eye = c - d * (2.0f * r);
  const Eigen::Vector3f up =
      std::abs(d.z()) > 0.99f ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f f = d, s = f.cross(up).normalized(), u = s.cross(f);
  Mat4 view = Mat4::Identity();
  view.block<1, 3>(0, 0) = s.transpose();
  view.block<1, 3>(1, 0) = u.transpose();
  view.block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -s.dot(eye);
  view(1, 3) = -u.dot(eye);
  view(2, 3) = f.dot(eye);
  Mat4 ortho = Mat4::Identity();
  ortho(0, 0) = ortho(1, 1) = 1.0f / r;
  ortho(2, 2) = -2.0f / (4.0f * r);
  ortho(2, 3) = -1.0f;  // maps eye-space z in [-0, -4r] to [-1, 1]
  light_vp = ortho * view;
  glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
  glViewport(0, 0, kShadowSize, kShadowSize);
  glClear(GL_DEPTH_BUFFER_BIT);
  glFrontFace(GL_CCW);
  const auto depth_only = [this](bool fruit, std::uint16_t) {
    return fruit ? fruit_shadow_prog : static_shadow_prog;
  };
  DrawScene(depth_only, light_vp, Mat4::Identity(), false);
  shadow_dirty = false;
}

GLuint Renderer::Impl::ColourProgram(bool fruit, std::uint16_t material, bool linear) {
  const bool field = lighting.field_scene, occlusion = field && lighting.ambient_occlusion;
  const int key = fruit | field << 1 | occlusion << 2 | linear << 3 | lighting.shadows << 4 |
                  material << 5;
  GLuint& p = colour_progs[key];
  if (p == 0) {
    auto flag = [](const char* name, bool on) {
      return std::string("const int ") + name + (on ? " = 1;\n" : " = 0;\n");
    };
    const std::string fs = "#version 330 core\n" + flag("u_field", field) +
                           flag("u_occlusion", occlusion) + flag("u_linear", linear) +
                           flag("u_shadows", lighting.shadows) + "const uint u_material = " +
                           std::to_string(material) + "u;\n" + kFsBody;
    p = Link(fruit ? kFruitVs : kStaticVs, fs.c_str());
  }
  return p;
}

void Renderer::Impl::SetUniforms(GLuint p, const Eigen::Vector3f& cam, bool linear) {
  glUseProgram(p);
  const Eigen::Vector3f sun = lighting.sun_direction.normalized().cast<float>();
  const Eigen::Vector3f sun_rgb = static_cast<float>(lighting.sun_intensity) * lighting.sun_colour;
  glUniform3f(glGetUniformLocation(p, "u_sun_dir"), sun.x(), sun.y(), sun.z());
  glUniform3f(glGetUniformLocation(p, "u_sun_rgb"), sun_rgb.x(), sun_rgb.y(), sun_rgb.z());
  glUniform1f(glGetUniformLocation(p, "u_ambient"), static_cast<float>(lighting.ambient));
  glUniform1f(glGetUniformLocation(p, "u_exposure"), static_cast<float>(lighting.exposure));
  glUniform3f(glGetUniformLocation(p, "u_cam_pos"), cam.x(), cam.y(), cam.z());
  const Eigen::Vector3f& g = lighting.colour_gain;
  glUniform3f(glGetUniformLocation(p, "u_gain"), g.x(), g.y(), g.z());
  glUniform1i(glGetUniformLocation(p, "u_shadow_map"), 0);
  glUniform1i(glGetUniformLocation(p, "u_ao"), 1);
  glUniform3f(glGetUniformLocation(p, "u_ao_min"), ao_min.x(), ao_min.y(), ao_min.z());
  glUniform3f(glGetUniformLocation(p, "u_ao_scale"), ao_scale.x(), ao_scale.y(), ao_scale.z());
  // The colour programs' fragment shaders hold the switches as constants (ColourProgram); the
  // sky's reads u_linear and the vertex shaders u_field.
  glUniform1i(glGetUniformLocation(p, "u_linear"), linear ? 1 : 0);
  glUniform1i(glGetUniformLocation(p, "u_field"), lighting.field_scene ? 1 : 0);
  glUniform1i(glGetUniformLocation(p, "u_ground"), static_cast<int>(lighting.ground));
  glUniform1i(glGetUniformLocation(p, "u_sky"), static_cast<int>(lighting.sky));
  glUniform1f(glGetUniformLocation(p, "u_sky_zenith"), static_cast<float>(lighting.sky_luminance));
  const Eigen::Vector3f& sc = lighting.sky_colour;
  glUniform3f(glGetUniformLocation(p, "u_sky_colour"), sc.x(), sc.y(), sc.z());
}

RgbdFrame Renderer::Render(const CameraIntrinsics& k, const Eigen::Isometry3d& X_WC,
                           const std::string& camera_name, Image<float>* linear) {
  Impl& m = *impl_;
  if (m.sensor.enabled && !linear) {
    Image<float> light;
    RgbdFrame frame = Render(k, X_WC, camera_name, &light);
    Rng rng = m.sensor_rng.Fork("frame");
    const ScopedStage stage(Stage::kNoise);
    frame.rgb = ApplyColourSensor(light, frame.depth, k, m.sensor, m.motion, rng).rgb;
    return frame;
  }
  const ScopedStage stage(Stage::kRendering);
  if (!m.has_scene) throw std::logic_error("renderer: Render before SetScene");
  if (k.width <= 0 || k.height <= 0) {
    throw std::invalid_argument("renderer: image size " + std::to_string(k.width) + " x " +
                                std::to_string(k.height));
  }
  m.MakeCurrent();
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  if (m.lighting.shadows && m.shadow_dirty) m.RenderShadowMap();
  const bool occlusion = m.lighting.field_scene && m.lighting.ambient_occlusion;
  if (occlusion && m.ao_dirty) m.ComputeAmbientOcclusion();

  const bool hdr = linear != nullptr;
  m.EnsureFramebuffer(k.width, k.height, hdr);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glViewport(0, 0, k.width, k.height);
  glFrontFace(GL_CW);  // the projection mirrors the image vertically
  const Eigen::Vector3f sky = m.lighting.sky_colour;
  const float gain = static_cast<float>(m.lighting.exposure);
  const Eigen::Vector3f sky_linear = sky.cwiseProduct(m.lighting.colour_gain) * gain;
  const float sky_clear[4] = {hdr ? sky_linear.x() : std::pow(sky.x(), 1 / 2.2f),
                              hdr ? sky_linear.y() : std::pow(sky.y(), 1 / 2.2f),
                              hdr ? sky_linear.z() : std::pow(sky.z(), 1 / 2.2f), 1.0f};
  const float zero_f[4] = {0, 0, 0, 0};
  const GLuint zero_u[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, sky_clear);
  glClearBufferfv(GL_COLOR, 1, zero_f);
  glClearBufferuiv(GL_COLOR, 2, zero_u);
  glClear(GL_DEPTH_BUFFER_BIT);

  const Mat4 view = X_WC.inverse().matrix().cast<float>();
  const Mat4 proj = Projection(k);
  const Eigen::Vector3f cam = X_WC.translation().cast<float>();
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_3D, m.ao_tex);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m.shadow_tex);
  std::set<GLuint> ready;  // the programs whose lighting is set for this frame
  m.DrawScene(
      [&](bool fruit, std::uint16_t material) {
        const GLuint p = m.ColourProgram(fruit, material, hdr);
        if (ready.insert(p).second) m.SetUniforms(p, cam, hdr);
        return p;
      },
      view, proj, true);
  if (m.lighting.sky != SkyModel::kFlat) {
    // After the scene, at the far plane: only the pixels nothing covered run the sky's shader.
    m.SetUniforms(m.sky_prog, cam, hdr);
    SetMat(m.sky_prog, "u_inv_view_proj", (proj * view).inverse());
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glBindVertexArray(m.sky_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glBindVertexArray(0);
  }

  RgbdFrame frame;
  frame.camera = camera_name;
  frame.intrinsics = k;
  frame.X_WC = X_WC;
  frame.depth = Image<float>(k.width, k.height);
  frame.instances = Image<std::uint16_t>(k.width, k.height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  if (hdr) {
    *linear = Image<float>(k.width, k.height, 3);
    glReadPixels(0, 0, k.width, k.height, GL_RGB, GL_FLOAT, linear->data.data());
  } else {
    frame.rgb = Image<std::uint8_t>(k.width, k.height, 3);
    glReadPixels(0, 0, k.width, k.height, GL_RGB, GL_UNSIGNED_BYTE, frame.rgb.data.data());
  }
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, k.width, k.height, GL_RED, GL_FLOAT, frame.depth.data.data());
  glReadBuffer(GL_COLOR_ATTACHMENT2);
  glReadPixels(0, 0, k.width, k.height, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
               frame.instances.data.data());
  if (glGetError() != GL_NO_ERROR) throw std::runtime_error("renderer: OpenGL error in Render");
  return frame;
}

void SetScenarioLook(Renderer& renderer, const Scenario& s, const Orchard& orchard) {
  renderer.SetLighting(MakeLighting(s.render));
  if (s.render.field_scene) renderer.SetBackdrop(BuildBackdrop(s, orchard, orchard.seed ^ 0xb4c0ffee5eedULL));
  renderer.SetColourSensor(s.cameras.colour, orchard.seed ^ 0xc0105e45e0ULL);
}

}  // namespace pomona
