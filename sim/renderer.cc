#include "sim/renderer.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include "sim/mesh_builder.h"

namespace pomona {
namespace {

constexpr int kShadowSize = 2048;
constexpr float kNear = 0.03f, kFar = 30.0f;
constexpr int kSphereRings = 8;
constexpr float kStemRadius = 0.0013f;

// ---- shaders ---------------------------------------------------------------------------------

// What both vertex shaders share: the camera and light transforms and the outputs to kFs.
#define POMONA_VS_COMMON \
  "uniform mat4 u_view;\n"                                                                  \
  "uniform mat4 u_proj;\n"                                                                  \
  "uniform mat4 u_light_vp;\n"                                                              \
  "out vec3 v_world;\nout vec3 v_normal;\nout vec3 v_albedo;\nout vec3 v_local_normal;\n"     \
  "out float v_zcam;\nout vec4 v_light;\nflat out uint v_id;\nflat out float v_blush;\n"      \
  "flat out vec3 v_blush_colour;\n"

const char* kStaticVs = "#version 330 core\n" POMONA_VS_COMMON R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_colour;
layout(location = 3) in float a_id;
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
}
)";

// Fruit are instances of a unit sphere plus a stem; part 1 vertices form the stem.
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
uniform float u_stem_radius;
vec3 rotate(vec4 q, vec3 v) { return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v); }
void main() {
  float r = i_size.x;
  vec3 local;
  if (a_part < 0.5) {
    local = a_pos * r;
    v_albedo = i_colour;
    v_blush = i_blush.w;
  } else {
    float z0 = 0.85 * r;
    local = vec3(a_pos.xy * u_stem_radius, z0 + a_pos.z * (i_size.y - z0));
    v_albedo = vec3(0.33, 0.28, 0.12);
    v_blush = 0.0;
  }
  vec3 world = i_centre + rotate(i_quat, local);
  vec4 c = u_view * vec4(world, 1.0);
  gl_Position = u_proj * c;
  v_world = world;
  v_normal = rotate(i_quat, a_normal);
  v_local_normal = a_normal;
  v_zcam = c.z;
  v_light = u_light_vp * vec4(world, 1.0);
  v_id = a_part < 0.5 ? uint(i_id + 0.5) : 60001u;  // stems are labelled as wood
  v_blush_colour = i_blush.rgb;
}
)";

const char* kFs = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec3 v_albedo;
in vec3 v_local_normal;
in float v_zcam;
in vec4 v_light;
flat in uint v_id;
flat in float v_blush;
flat in vec3 v_blush_colour;
uniform vec3 u_sun_dir;
uniform float u_sun;
uniform float u_ambient;
uniform float u_exposure;
uniform vec3 u_gain;
uniform vec3 u_cam_pos;
uniform int u_shadows;
uniform sampler2DShadow u_shadow_map;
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
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 albedo = v_albedo;
  float shininess = 0.0;
  if (v_id >= 1u && v_id <= 59999u) {
    // Apples: a blush over the ground colour on one side, faint lenticel speckle, some gloss.
    float a = float(v_id) * 2.39996;
    vec3 blush_dir = normalize(vec3(cos(a), sin(a), 0.4));
    float t = v_blush * smoothstep(-0.5, 0.7, dot(normalize(v_local_normal), blush_dir));
    albedo = mix(albedo, v_blush_colour, t);
    albedo *= 0.92 + 0.16 * value_noise(v_local_normal.xy * 18.0 + a);
    shininess = 0.25;
  } else if (v_id == 60002u) {
    if (!gl_FrontFacing) albedo = albedo * 1.2 + vec3(0.06, 0.07, 0.02);  // paler underside
    shininess = 0.08;
  } else if (v_id == 60004u) {
    albedo *= 0.75 + 0.5 * value_noise(v_world.xy * 6.0) * value_noise(v_world.xy * 1.3 + 7.0);
  } else if (v_id == 60001u) {
    albedo *= 0.8 + 0.4 * value_noise(vec2(v_world.z * 40.0, dot(v_world.xy, vec2(30.0))));
  }
  float ndl = max(dot(n, -u_sun_dir), 0.0);
  float lit = ndl > 0.0 ? lit_fraction(n) : 0.0;
  vec3 view = normalize(u_cam_pos - v_world);
  vec3 h = normalize(view - u_sun_dir);
  float spec = shininess * pow(max(dot(n, h), 0.0), 40.0) * lit;
  vec3 c = albedo * (u_ambient * (0.75 + 0.25 * n.z) + u_sun * ndl * lit) + vec3(spec);
  c = clamp(c * u_exposure * u_gain, 0.0, 1.0);
  o_colour = vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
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
};
struct FruitVertex {
  float pos[3], normal[3], part;
};
struct FruitInstance {
  float centre[3], quat[4], size[2], colour[3], blush[4], id;
};

void SetMat(GLuint prog, const char* name, const Mat4& m) {
  glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, m.data());
}

}  // namespace

Lighting MakeLighting(const RenderConfig& c, Rng* jitter) {
  Lighting l;
  double elevation = c.sun_elevation_deg, azimuth = c.sun_azimuth_deg;
  l.sun_intensity = c.sun_intensity;
  l.ambient = c.ambient;
  l.exposure = c.exposure;
  l.shadows = c.shadows;
  if (jitter && c.randomise) {
    elevation = std::clamp(elevation + jitter->Normal(0.0, 15.0), 10.0, 85.0);
    azimuth += jitter->Uniform(-60.0, 60.0);
    l.sun_intensity *= jitter->Uniform(0.6, 1.3);
    l.ambient *= jitter->Uniform(0.7, 1.3);
    l.exposure *= std::exp(jitter->Normal(0.0, c.exposure_jitter));
    for (int k = 0; k < 3; ++k) {
      l.colour_gain[k] = static_cast<float>(std::max(0.5, 1.0 + jitter->Normal(0.0, c.colour_jitter)));
    }
  }
  const double el = elevation * M_PI / 180.0, az = azimuth * M_PI / 180.0;
  // The light travels away from the sun's position on the sky.
  l.sun_direction = -Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                     std::sin(el));
  return l;
}

struct Renderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string renderer_name;

  GLuint static_prog = 0, fruit_prog = 0, static_shadow_prog = 0, fruit_shadow_prog = 0;
  GLuint static_vao = 0, static_vbo = 0;
  GLuint fruit_vao = 0, fruit_vbo = 0, fruit_ibo = 0, instance_vbo = 0;
  GLsizei static_vertices = 0, fruit_mesh_indices = 0;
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
  GLuint shadow_fbo = 0, shadow_tex = 0;
  bool shadow_dirty = true;
  Mat4 light_vp = Mat4::Identity();
  Eigen::Vector3d scene_centre = Eigen::Vector3d::Zero();
  double scene_radius = 1.0;
  Lighting lighting;

  void MakeCurrent() {
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      throw std::runtime_error("renderer: eglMakeCurrent failed");
    }
  }

  void CreateContext();
  void EnsureFramebuffer(int w, int h);
  void RenderShadowMap();
  void DrawScene(GLuint sprog, GLuint fprog, const Mat4& view, const Mat4& proj, bool with_robot);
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
  m.static_prog = Link(kStaticVs, kFs);
  m.fruit_prog = Link(kFruitVs, kFs);
  m.static_shadow_prog = Link(kStaticVs, kShadowFs);
  m.fruit_shadow_prog = Link(kFruitVs, kShadowFs);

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
                        Attr{8, 1, offsetof(FruitInstance, id)}}) {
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
  const GLuint textures[] = {m.colour_tex, m.depth_tex, m.id_tex, m.shadow_tex};
  glDeleteTextures(4, textures);
  glDeleteRenderbuffers(1, &m.depth_rb);
  const GLuint buffers[] = {m.static_vbo, m.fruit_vbo, m.fruit_ibo, m.instance_vbo, m.robot_vbo};
  glDeleteBuffers(5, buffers);
  const GLuint vaos[] = {m.static_vao, m.fruit_vao, m.robot_vao};
  glDeleteVertexArrays(3, vaos);
  for (GLuint p : {m.static_prog, m.fruit_prog, m.static_shadow_prog, m.fruit_shadow_prog}) {
    glDeleteProgram(p);
  }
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
  return in;
}

void AppendStatic(std::vector<StaticVertex>& out, const TriangleMesh& m, std::uint16_t id) {
  for (std::uint32_t i : m.indices) {
    const auto& p = m.positions[i];
    const auto& n = m.normals[i];
    const auto& c = m.colours[i];
    out.push_back({{p.x(), p.y(), p.z()}, {n.x(), n.y(), n.z()}, {c.x(), c.y(), c.z()},
                   static_cast<float>(id)});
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
  AppendStatic(verts, parts.wood, instance::kWood);
  AppendStatic(verts, parts.leaves, instance::kLeaf);
  AppendStatic(verts, parts.trellis, instance::kTrellis);
  AppendStatic(verts, parts.ground, instance::kGround);
  m.static_vertices = static_cast<GLsizei>(verts.size());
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
  m.has_scene = true;
  m.shadow_dirty = true;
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
  impl_->lighting = lighting;
  impl_->shadow_dirty = true;
}

void Renderer::Impl::EnsureFramebuffer(int w, int h) {
  if (fbo != 0 && w == fbo_w && h == fbo_h) return;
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
  colour_tex = make_tex(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE);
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
}

void Renderer::Impl::DrawScene(GLuint sprog, GLuint fprog, const Mat4& view, const Mat4& proj,
                               bool with_robot) {
  glUseProgram(sprog);
  SetMat(sprog, "u_view", view);
  SetMat(sprog, "u_proj", proj);
  SetMat(sprog, "u_light_vp", light_vp);
  SetMat(sprog, "u_model", Mat4::Identity());
  glBindVertexArray(static_vao);
  glDrawArrays(GL_TRIANGLES, 0, static_vertices);
  if (with_robot && !robot_parts.empty()) {
    glBindVertexArray(robot_vao);
    for (const RobotPart& part : robot_parts) {
      const auto it = robot_pose.find(part.link);
      if (it == robot_pose.end()) continue;
      SetMat(sprog, "u_model", it->second.matrix().cast<float>());
      glDrawArrays(GL_TRIANGLES, part.first, part.count);
    }
  }
  if (!instances.empty()) {
    glUseProgram(fprog);
    SetMat(fprog, "u_view", view);
    SetMat(fprog, "u_proj", proj);
    SetMat(fprog, "u_light_vp", light_vp);
    glUniform1f(glGetUniformLocation(fprog, "u_stem_radius"), kStemRadius);
    glBindVertexArray(fruit_vao);
    glDrawElementsInstanced(GL_TRIANGLES, fruit_mesh_indices, GL_UNSIGNED_INT, nullptr,
                            static_cast<GLsizei>(instances.size()));
  }
  glBindVertexArray(0);
}

void Renderer::Impl::RenderShadowMap() {
  const Eigen::Vector3f d = lighting.sun_direction.normalized().cast<float>();
  const Eigen::Vector3f c = scene_centre.cast<float>();
  const float r = static_cast<float>(scene_radius);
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
  DrawScene(static_shadow_prog, fruit_shadow_prog, light_vp, Mat4::Identity(), false);
  shadow_dirty = false;
}

RgbdFrame Renderer::Render(const CameraIntrinsics& k, const Eigen::Isometry3d& X_WC,
                           const std::string& camera_name) {
  Impl& m = *impl_;
  if (!m.has_scene) throw std::logic_error("renderer: Render before SetScene");
  if (k.width <= 0 || k.height <= 0) {
    throw std::invalid_argument("renderer: image size " + std::to_string(k.width) + " x " +
                                std::to_string(k.height));
  }
  m.MakeCurrent();
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  if (m.lighting.shadows && m.shadow_dirty) m.RenderShadowMap();

  m.EnsureFramebuffer(k.width, k.height);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glViewport(0, 0, k.width, k.height);
  glFrontFace(GL_CW);  // the projection mirrors the image vertically
  const Eigen::Vector3f sky = m.lighting.sky_colour;
  const float sky_srgb[4] = {std::pow(sky.x(), 1 / 2.2f), std::pow(sky.y(), 1 / 2.2f),
                             std::pow(sky.z(), 1 / 2.2f), 1.0f};
  const float zero_f[4] = {0, 0, 0, 0};
  const GLuint zero_u[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, sky_srgb);
  glClearBufferfv(GL_COLOR, 1, zero_f);
  glClearBufferuiv(GL_COLOR, 2, zero_u);
  glClear(GL_DEPTH_BUFFER_BIT);

  const Mat4 view = X_WC.inverse().matrix().cast<float>();
  const Mat4 proj = Projection(k);
  const Eigen::Vector3f sun = m.lighting.sun_direction.normalized().cast<float>();
  const Eigen::Vector3f cam = X_WC.translation().cast<float>();
  for (GLuint p : {m.static_prog, m.fruit_prog}) {
    glUseProgram(p);
    glUniform3f(glGetUniformLocation(p, "u_sun_dir"), sun.x(), sun.y(), sun.z());
    glUniform1f(glGetUniformLocation(p, "u_sun"), static_cast<float>(m.lighting.sun_intensity));
    glUniform1f(glGetUniformLocation(p, "u_ambient"), static_cast<float>(m.lighting.ambient));
    glUniform1f(glGetUniformLocation(p, "u_exposure"), static_cast<float>(m.lighting.exposure));
    glUniform3f(glGetUniformLocation(p, "u_cam_pos"), cam.x(), cam.y(), cam.z());
    const Eigen::Vector3f& g = m.lighting.colour_gain;
    glUniform3f(glGetUniformLocation(p, "u_gain"), g.x(), g.y(), g.z());
    glUniform1i(glGetUniformLocation(p, "u_shadows"), m.lighting.shadows ? 1 : 0);
    glUniform1i(glGetUniformLocation(p, "u_shadow_map"), 0);
  }
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m.shadow_tex);
  m.DrawScene(m.static_prog, m.fruit_prog, view, proj, true);

  RgbdFrame frame;
  frame.camera = camera_name;
  frame.intrinsics = k;
  frame.X_WC = X_WC;
  frame.rgb = Image<std::uint8_t>(k.width, k.height, 3);
  frame.depth = Image<float>(k.width, k.height);
  frame.instances = Image<std::uint16_t>(k.width, k.height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, k.width, k.height, GL_RGB, GL_UNSIGNED_BYTE, frame.rgb.data.data());
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, k.width, k.height, GL_RED, GL_FLOAT, frame.depth.data.data());
  glReadBuffer(GL_COLOR_ATTACHMENT2);
  glReadPixels(0, 0, k.width, k.height, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
               frame.instances.data.data());
  if (glGetError() != GL_NO_ERROR) throw std::runtime_error("renderer: OpenGL error in Render");
  return frame;
}

}  // namespace pomona
