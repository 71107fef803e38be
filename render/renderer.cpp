// The only translation unit of trackbench that sees GL: the OSMesa context, GL object
// wrappers, shaders and the draw calls. Everything is drawn with one tiny shader (diffuse +
// ambient for the robot, flat colour for the ground layers).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
// osmesa.h brings GL/gl.h, which includes glext.h: libOSMesa exports every core entry point
// directly, so no loader is needed (and libGL must never be linked: it would take the calls).

#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "render/mesh.h"
#include "render/overlay.h"
#include "render/polyline.h"
#include "render/text.h"

namespace trackbench::render {

namespace {

// ---- RAII --------------------------------------------------------------------------------------

class OsMesaContext {
 public:
  OsMesaContext() {
    // Core 3.3 (Mesa answers with 4.5 core); 24-bit depth for the robot, no stencil.
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextAttribs failed: no OpenGL 3.3 core context");
  }
  ~OsMesaContext() {
    // Unbind first: destroying the current context leaves Mesa's buffer wrapper behind.
    if (OSMesaGetCurrentContext() == ctx_) OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(ctx_);
  }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  // We draw into our own framebuffer objects; the OSMesa buffer only has to exist.
  bool try_make_current() { return OSMesaMakeCurrent(ctx_, dummy_, GL_UNSIGNED_BYTE, 4, 4) != 0; }
  void make_current() {
    if (!try_make_current()) throw std::runtime_error("OSMesaMakeCurrent failed");
  }

 private:
  OSMesaContext ctx_ = nullptr;
  unsigned char dummy_[4 * 4 * 4] = {};
};

// A GL name with its delete function: move-only, deleted once.
template <void (*Delete)(GLuint)>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint id) : id_(id) {}
  ~GlName() { reset(); }
  GlName(GlName&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  GlName& operator=(GlName&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  GlName(const GlName&) = delete;
  GlName& operator=(const GlName&) = delete;
  GLuint get() const { return id_; }
  void reset() {
    if (id_) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void delete_renderbuffer(GLuint id) { glDeleteRenderbuffers(1, &id); }
void delete_shader(GLuint id) { glDeleteShader(id); }
void delete_program(GLuint id) { glDeleteProgram(id); }

using Buffer = GlName<delete_buffer>;
using VertexArray = GlName<delete_vertex_array>;
using Framebuffer = GlName<delete_framebuffer>;
using Renderbuffer = GlName<delete_renderbuffer>;
using Shader = GlName<delete_shader>;
using Program = GlName<delete_program>;

Buffer new_buffer() {
  GLuint id = 0;
  glGenBuffers(1, &id);
  return Buffer(id);
}
VertexArray new_vertex_array() {
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  return VertexArray(id);
}
Framebuffer new_framebuffer() {
  GLuint id = 0;
  glGenFramebuffers(1, &id);
  return Framebuffer(id);
}
Renderbuffer new_renderbuffer(GLenum format, int samples, int w, int h) {
  GLuint id = 0;
  glGenRenderbuffers(1, &id);
  glBindRenderbuffer(GL_RENDERBUFFER, id);
  if (samples > 1) glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  else glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
  return Renderbuffer(id);
}

// ---- shaders -----------------------------------------------------------------------------------

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_mvp;
uniform mat3 u_normal_matrix;
out vec3 v_normal;
void main() {
  v_normal = u_normal_matrix * a_normal;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

// Lambert with a fixed sun, a fill light and ambient; u_lit = 0 gives the flat colour exactly (the
// ground, grid and paths keep their palette colours in every view).
constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_normal;
uniform vec3 u_color;
uniform float u_lit;
uniform vec3 u_light_dir;
out vec4 frag_color;
void main() {
  vec3 n = normalize(v_normal);
  float key = max(dot(n, u_light_dir), 0.0);
  // A weak fill from the opposite side keeps the faces turned away from the sun readable.
  float fill = max(dot(n, normalize(vec3(-u_light_dir.xy, 0.4))), 0.0);
  float k = mix(1.0, 0.32 + 0.60 * key + 0.22 * fill, u_lit);
  frag_color = vec4(u_color * k, 1.0);
}
)";

// The ground layers (ground, grid, axes, paths, markers) are unlit: a shader that only
// writes the colour, the same bytes as the lit one's u_lit = 0, for about half the
// rasterisation time under llvmpipe (docs/rendering.md).
constexpr const char* kFlatVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_mvp;
void main() { gl_Position = u_mvp * vec4(a_position, 1.0); }
)";

constexpr const char* kFlatFragmentShader = R"(#version 330 core
uniform vec3 u_color;
out vec4 frag_color;
void main() { frag_color = vec4(u_color, 1.0); }
)";

Shader compile(GLenum type, const char* source) {
  Shader s(glCreateShader(type));
  glShaderSource(s.get(), 1, &source, nullptr);
  glCompileShader(s.get());
  GLint ok = 0;
  glGetShaderiv(s.get(), GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {0};
    glGetShaderInfoLog(s.get(), sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader compile failed: ") + log);
  }
  return s;
}

Program link_program(const char* vertex_source, const char* fragment_source) {
  Shader vs = compile(GL_VERTEX_SHADER, vertex_source);
  Shader fs = compile(GL_FRAGMENT_SHADER, fragment_source);
  Program p(glCreateProgram());
  glAttachShader(p.get(), vs.get());
  glAttachShader(p.get(), fs.get());
  glLinkProgram(p.get());
  GLint ok = 0;
  glGetProgramiv(p.get(), GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = {0};
    glGetProgramInfoLog(p.get(), sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader link failed: ") + log);
  }
  return p;
}

// ---- geometry ----------------------------------------------------------------------------------

struct GpuMesh {
  VertexArray vao;
  Buffer vbo, ebo;
  GLsizei index_count = 0;
};

GpuMesh upload(const Mesh& m) {
  GpuMesh g;
  g.vao = new_vertex_array();
  g.vbo = new_buffer();
  g.ebo = new_buffer();
  glBindVertexArray(g.vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.vertices.size() * sizeof(float)), m.vertices.data(),
               GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.indices.size() * sizeof(std::uint32_t)),
               m.indices.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  glBindVertexArray(0);
  g.index_count = static_cast<GLsizei>(m.indices.size());
  return g;
}

// Flat triangles on (or parallel to) the ground, rebuilt every frame: positions only.
using Triangles = std::vector<float>;

void push(Triangles& t, const Eigen::Vector2d& p, double z) {
  t.push_back(static_cast<float>(p.x()));
  t.push_back(static_cast<float>(p.y()));
  t.push_back(static_cast<float>(z));
}

void add_quad(Triangles& t, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
              const Eigen::Vector2d& d, double z) {
  for (const auto* p : {&a, &b, &c, &a, &c, &d}) push(t, *p, z);
}

// A segment `width_a` wide at a and `width_b` wide at b (a trapezoid when they differ).
void add_segment(Triangles& t, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_a,
                 double width_b, double z) {
  const Eigen::Vector2d dir = b - a;
  if (dir.norm() < 1e-12) return;
  const Eigen::Vector2d n = Eigen::Vector2d(-dir.y(), dir.x()).normalized() / 2.0;
  add_quad(t, a - n * width_a, b - n * width_b, b + n * width_b, a + n * width_a, z);
}

// Width of ground lines so that they are `pixels` wide on screen, never thinner than
// `min_m`. In the top view metres per pixel is constant. In perspective it depends on the
// distance and on how obliquely the line is seen (a line across the view near the horizon
// is foreshortened the most), so the width is measured by projecting a small step along the
// line's ground normal. Without this, far lines break up into dots.
struct LineWidth {
  double metres_per_pixel = 0.0;  // > 0: orthographic
  Eigen::Matrix4d view_projection = Eigen::Matrix4d::Identity();
  double half_w_px = 1.0, half_h_px = 1.0;
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();

  double at(const Eigen::Vector2d& p, const Eigen::Vector2d& normal, double pixels, double min_m) const {
    if (metres_per_pixel > 0.0) return std::max(pixels * metres_per_pixel, min_m);
    constexpr double kStep = 0.01, kMaxWidth = 0.5;  // [m]
    auto screen = [&](const Eigen::Vector2d& q) {
      const Eigen::Vector4d c = view_projection * Eigen::Vector4d(q.x(), q.y(), 0.0, 1.0);
      const double w = std::max(c.w(), 1e-6);
      return Eigen::Vector2d(c.x() / w * half_w_px, c.y() / w * half_h_px);
    };
    const double px_per_m = (screen(p + kStep * normal) - screen(p)).norm() / kStep;
    if (!(px_per_m > pixels / kMaxWidth)) return kMaxWidth;
    return std::max(pixels / px_per_m, min_m);
  }
};

Eigen::Vector2d ground_normal(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double n = d.norm();
  return n > 1e-12 ? Eigen::Vector2d(-d.y() / n, d.x() / n) : Eigen::Vector2d(0.0, 1.0);
}

// A straight line cut into pieces of at most `piece` metres so each piece gets the width of
// its own distance. Pieces farther than max_range_m from the eye (on the ground) are left
// out: without anti-aliasing, lines closer together than a pixel near the horizon only give
// noise.
void add_line(Triangles& t, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const LineWidth& lw,
              double pixels, double min_m, double piece, double max_range_m = 1e9) {
  const double len = (b - a).norm();
  if (!std::isfinite(len)) return;
  // Counted in doubles below 2^53, where they are exact: a line over a far-flung scene has more
  // pieces than an int holds.
  const double pieces = std::clamp(std::ceil(len / piece), 1.0, 9.0e15);
  // Only the pieces that can be within max_range_m of the eye are visited (the test below skips
  // the others): a chase view's grid line across a 10 km scene has 40,000 pieces, a few hundred
  // of them near the eye.
  double first = 0.0, last = pieces;
  if (max_range_m < 1e9 && len > 0.0) {
    const double along = (lw.eye.head<2>() - a).dot(b - a) / (len * len);  // the eye's foot, 0 at a, 1 at b
    const double reach = max_range_m / len;
    first = std::clamp(std::floor((along - reach) * pieces) - 1.0, 0.0, pieces);
    last = std::clamp(std::ceil((along + reach) * pieces) + 1.0, 0.0, pieces);
  }
  const Eigen::Vector2d normal = ground_normal(a, b);
  for (double i = first; i < last; i += 1.0) {
    const Eigen::Vector2d p0 = a + (b - a) * (i / pieces), p1 = a + (b - a) * ((i + 1.0) / pieces);
    if ((0.5 * (p0 + p1) - lw.eye.head<2>()).norm() > max_range_m) continue;
    add_segment(t, p0, p1, lw.at(p0, normal, pixels, min_m), lw.at(p1, normal, pixels, min_m), 0.0);
  }
}

void add_disc(Triangles& t, const Eigen::Vector2d& c, double radius, double z, int segments = 24) {
  constexpr double kTwoPi = 6.28318530717958647692;
  for (int i = 0; i < segments; ++i) {
    const double a0 = kTwoPi * i / segments, a1 = kTwoPi * (i + 1) / segments;
    push(t, c, z);
    push(t, c + radius * Eigen::Vector2d(std::cos(a0), std::sin(a0)), z);
    push(t, c + radius * Eigen::Vector2d(std::cos(a1), std::sin(a1)), z);
  }
}

// A poly-line as a ribbon of `width` metres: a quad per segment plus a disc at every kept
// vertex for round joins. The points are thinned first to within kThinningPx of the line
// (render/polyline.h): a 100 Hz driven path has a point every millimetre or two and llvmpipe
// pays per triangle (13,000 triangles a frame before, at the end of a 30 s circle). In
// perspective a segment stays under 0.25 m, as the grid's pieces, so its width follows the
// distance.
void add_polyline(Triangles& t, const std::vector<Eigen::Vector2d>& points, const LineWidth& lw, double pixels,
                  double min_m, double z) {
  if (points.empty()) return;
  constexpr double kThinningPx = 0.1;
  const PolylineTolerance tolerance = [&lw](const Eigen::Vector2d& p, const Eigen::Vector2d& normal) {
    return lw.at(p, normal, kThinningPx, 0.0);
  };
  const double max_segment_m = lw.metres_per_pixel > 0.0 ? std::numeric_limits<double>::infinity() : 0.25;
  const std::vector<std::size_t> kept = simplify_polyline(points, tolerance, max_segment_m);
  Eigen::Vector2d last = points.front();
  const Eigen::Vector2d n0 = kept.size() > 1 ? ground_normal(last, points[kept[1]]) : Eigen::Vector2d(0, 1);
  add_disc(t, last, lw.at(last, n0, pixels, min_m) / 2.0, z, 8);
  for (std::size_t k = 1; k < kept.size(); ++k) {
    const Eigen::Vector2d& p = points[kept[k]];
    const Eigen::Vector2d n = ground_normal(last, p);
    const double w = lw.at(p, n, pixels, min_m);
    add_segment(t, last, p, lw.at(last, n, pixels, min_m), w, z);
    add_disc(t, p, w / 2.0, z, 8);
    last = p;
  }
}

// An arrow on the ground: a disc at the pose with a pointer along the heading, in a dark
// outline so it reads on top of either path colour.
void add_arrow(Triangles& t, const PoseMarker& m, double size, double grow, double z) {
  const Eigen::Vector2d f(std::cos(m.heading_rad), std::sin(m.heading_rad));
  const Eigen::Vector2d l(-f.y(), f.x());
  const Eigen::Vector2d c = m.position;
  add_disc(t, c, size * 0.3 + grow, z);
  push(t, c + f * (size * 1.2 + 1.6 * grow), z);
  push(t, c + l * (size * 0.45 + grow), z);
  push(t, c - l * (size * 0.45 + grow), z);
}

struct Rect {
  Eigen::Vector2d lo, hi;
};

// Averages factor x factor blocks of a bottom-up RGB buffer (as glReadPixels gives it) into
// `out`, top row first, rounded to nearest in integers: the same bytes on every machine.
void box_filter_down(const std::vector<std::uint8_t>& src, int src_w, int src_h, int factor, Image* out) {
  const int w = src_w / factor, h = src_h / factor;
  const std::size_t row = static_cast<std::size_t>(w) * 3, src_row = static_cast<std::size_t>(src_w) * 3;
  out->width = w;
  out->height = h;
  out->rgb.resize(row * static_cast<std::size_t>(h));
  std::vector<std::uint32_t> sums(row);
  const auto n = static_cast<std::uint32_t>(factor * factor);
  for (int y = 0; y < h; ++y) {
    std::fill(sums.begin(), sums.end(), 0u);
    for (int dy = 0; dy < factor; ++dy) {
      const std::uint8_t* in = src.data() + static_cast<std::size_t>(src_h - 1 - (y * factor + dy)) * src_row;
      for (std::size_t x = 0; x < static_cast<std::size_t>(w); ++x)
        for (std::size_t k = 0; k < static_cast<std::size_t>(factor) * 3; ++k)
          sums[x * 3 + k % 3] += in[x * factor * 3 + k];
    }
    std::uint8_t* dst = out->rgb.data() + static_cast<std::size_t>(y) * row;
    for (std::size_t i = 0; i < row; ++i) dst[i] = static_cast<std::uint8_t>((sums[i] + n / 2) / n);
  }
}

std::string hex(GLenum v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", static_cast<unsigned>(v));
  return buf;
}

}  // namespace

std::vector<Eigen::Vector2d> scene_points(const SceneFrame& frame) {
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(frame.reference_path.size() + frame.driven_path.size() + frame.link_poses.size());
  pts.insert(pts.end(), frame.reference_path.begin(), frame.reference_path.end());
  pts.insert(pts.end(), frame.driven_path.begin(), frame.driven_path.end());
  for (const auto& p : frame.link_poses) pts.emplace_back(p.translation().head<2>());
  for (const auto& box : frame.ground.boxes) pts.insert(pts.end(), box.footprint.begin(), box.footprint.end());
  return pts;
}

struct Renderer::Impl {
  RobotVisual robot;
  OsMesaContext context;
  std::string renderer_name, version;
  Program program;
  GLint u_mvp = -1, u_normal = -1, u_color = -1, u_lit = -1, u_light = -1;
  Program flat_program;
  GLint flat_mvp = -1, flat_color = -1;
  GpuMesh box, cylinder, sphere;
  // The robot's mesh files, each uploaded once; shape_mesh[i] indexes it for shape i (-1: a
  // primitive).
  std::vector<GpuMesh> meshes;
  std::vector<int> shape_mesh;
  VertexArray flat_vao;
  Buffer flat_vbo;
  int default_samples = 0, max_samples = 0;
  int max_renderbuffer_size = 0;
  std::vector<std::uint8_t> supersampled;  // read-back of a supersampled image
  std::vector<std::uint8_t> rgba;          // read-back of a plain one
  // Framebuffers for the current image size and sample count: a multisampled one drawn into
  // and a plain one resolved into and read back.
  int fb_width = 0, fb_height = 0, samples = -1;
  Framebuffer ms_fbo, resolve_fbo;
  Renderbuffer ms_color, ms_depth, resolve_color, resolve_depth;
  Triangles scratch;
  std::vector<Eigen::Vector3f> shape_colours;  // URDF colour, or kRobot when close to a path's
  Eigen::Vector3f main_colour = palette::kRobot;
  std::filesystem::path font_file;             // empty until the first text (find_font())
  std::map<int, Font> fonts;                   // by pixel height

  Font& font(int pixel_height) {
    if (auto it = fonts.find(pixel_height); it != fonts.end()) return it->second;
    if (font_file.empty()) font_file = find_font();
    return fonts.emplace(pixel_height, Font(font_file, pixel_height)).first->second;
  }

  void ensure_framebuffers(int w, int h, int wanted_samples) {
    const int n = std::min(wanted_samples < 0 ? default_samples : wanted_samples, max_samples);
    if (w == fb_width && h == fb_height && n == samples) return;
    samples = n;
    ms_fbo.reset();
    ms_color.reset();
    ms_depth.reset();
    resolve_fbo = new_framebuffer();
    resolve_color = new_renderbuffer(GL_RGBA8, 0, w, h);
    resolve_depth = new_renderbuffer(GL_DEPTH_COMPONENT24, 0, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, resolve_depth.get());
    check_complete("resolve");
    if (samples > 1) {
      ms_fbo = new_framebuffer();
      ms_color = new_renderbuffer(GL_RGBA8, samples, w, h);
      ms_depth = new_renderbuffer(GL_DEPTH_COMPONENT24, samples, w, h);
      glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo.get());
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_color.get());
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ms_depth.get());
      check_complete("multisample");
    }
    fb_width = w;
    fb_height = h;
  }

  static void check_complete(const char* what) {
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error(std::string("the ") + what + " framebuffer is incomplete (status " +
                               hex(status) + ")");
  }

  void set_uniforms(const Eigen::Matrix4d& mvp, const Eigen::Matrix3d& normal_matrix,
                    const Eigen::Vector3f& colour, bool lit) {
    const Eigen::Matrix4f m = mvp.cast<float>();
    const Eigen::Matrix3f n = normal_matrix.cast<float>();
    glUniformMatrix4fv(u_mvp, 1, GL_FALSE, m.data());  // Eigen is column-major, as GL wants
    glUniformMatrix3fv(u_normal, 1, GL_FALSE, n.data());
    glUniform3f(u_color, colour.x(), colour.y(), colour.z());
    glUniform1f(u_lit, lit ? 1.0f : 0.0f);
  }

  void draw_flat(const Triangles& t, const Eigen::Matrix4d& mvp, const Eigen::Vector3f& colour) {
    if (t.empty()) return;
    const Eigen::Matrix4f m = mvp.cast<float>();
    glUseProgram(flat_program.get());
    glUniformMatrix4fv(flat_mvp, 1, GL_FALSE, m.data());
    glUniform3f(flat_color, colour.x(), colour.y(), colour.z());
    glBindVertexArray(flat_vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, flat_vbo.get());
    // Orphan and refill: the driver can keep drawing the previous contents meanwhile.
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(t.size() * sizeof(float)), t.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(t.size() / 3));
  }

  // The ground's boxes: lit solids (perspective views, depth-tested with the robot), or their
  // footprints in flat kObstacle on the ground layer (top views: what a plan shows).
  void draw_ground_boxes(const GroundVisual& ground, const Eigen::Matrix4d& vp) {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    for (const auto& b : ground.boxes) {
      const Eigen::Affine3d model = b.pose * Eigen::Scaling(b.size);
      set_uniforms(vp * model.matrix(), model.linear().inverse().transpose(), palette::kObstacle, true);
      glBindVertexArray(box.vao.get());
      glDrawElements(GL_TRIANGLES, box.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_DEPTH_TEST);
  }
  void draw_ground_footprints(const GroundVisual& ground, const Eigen::Matrix4d& ground_vp) {
    scratch.clear();
    for (const auto& b : ground.boxes)
      for (std::size_t i = 1; i + 1 < b.footprint.size(); ++i)  // a fan: the outline is convex
        for (const auto* p : {&b.footprint[0], &b.footprint[i], &b.footprint[i + 1]}) push(scratch, *p, 0.0);
    draw_flat(scratch, ground_vp, palette::kObstacle);
  }

  const GpuMesh& mesh_of(VisualShape::Kind kind) const {
    switch (kind) {
      case VisualShape::Kind::kBox: return box;
      case VisualShape::Kind::kCylinder: return cylinder;
      case VisualShape::Kind::kSphere: return sphere;
      case VisualShape::Kind::kMesh: break;  // its own, in meshes
    }
    return box;
  }
};

Renderer::Renderer(RobotVisual robot, int msaa_samples, int raster_threads, std::filesystem::path font_file) {
  // llvmpipe reads LP_NUM_THREADS when its screen is created (the first context). Its
  // default, the core count, competes with the physics and encoder threads.
  if (raster_threads >= 0) setenv("LP_NUM_THREADS", std::to_string(raster_threads).c_str(), /*overwrite=*/0);
  for (std::size_t i = 0; i < robot.shapes.size(); ++i) {
    const int link = robot.shapes[i].link;
    if (link < 0 || (!robot.link_names.empty() && link >= static_cast<int>(robot.link_names.size())))
      throw std::invalid_argument("RobotVisual shape " + std::to_string(i) + ": link index " +
                                  std::to_string(link) + " out of range");
    if (robot.shapes[i].kind == VisualShape::Kind::kMesh && !robot.shapes[i].mesh)
      throw std::invalid_argument("RobotVisual shape " + std::to_string(i) + ": a mesh shape without a mesh");
  }
  impl_ = std::make_unique<Impl>();
  Impl& r = *impl_;
  r.robot = std::move(robot);
  r.font_file = std::move(font_file);
  if (!r.font_file.empty()) r.font(13);  // a bad font file fails here, before any frame
  // The robot must not be read as a path: a body colour near a path's or marker's becomes
  // kRobot (the demo URDF's blue deck is near the reference's blue).
  double largest = -1.0;
  for (const auto& shape : r.robot.shapes) {
    Eigen::Vector3f c = shape.rgba.head<3>();
    for (const auto& path : {palette::kReference, palette::kDriven, palette::kStart, palette::kEnd})
      if ((c - path).norm() < palette::kRobotMinDistance) c = palette::kRobot;
    r.shape_colours.push_back(c);
    const double volume = shape.size.cwiseAbs().prod();  // a mirrored mesh's size is negative
    if (volume > largest) {
      largest = volume;
      r.main_colour = c;
    }
  }
  r.context.make_current();
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (!name || !version)
    throw std::runtime_error("OSMesa context has no GL_VERSION: is libGL linked as well as libOSMesa?");
  r.renderer_name = name;
  r.version = version;
  if (r.renderer_name.find("softpipe") != std::string::npos)
    std::cerr << "trackbench render: warning: GL_RENDERER is '" << r.renderer_name
              << "', 10-30x slower than llvmpipe; unset GALLIUM_DRIVER or install llvmpipe\n";

  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  r.max_samples = static_cast<int>(max_samples);
  r.default_samples = std::min(msaa_samples, r.max_samples);
  GLint max_renderbuffer = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_renderbuffer);
  r.max_renderbuffer_size = static_cast<int>(max_renderbuffer);

  r.program = link_program(kVertexShader, kFragmentShader);
  r.flat_program = link_program(kFlatVertexShader, kFlatFragmentShader);
  r.flat_mvp = glGetUniformLocation(r.flat_program.get(), "u_mvp");
  r.flat_color = glGetUniformLocation(r.flat_program.get(), "u_color");
  r.u_mvp = glGetUniformLocation(r.program.get(), "u_mvp");
  r.u_normal = glGetUniformLocation(r.program.get(), "u_normal_matrix");
  r.u_color = glGetUniformLocation(r.program.get(), "u_color");
  r.u_lit = glGetUniformLocation(r.program.get(), "u_lit");
  r.u_light = glGetUniformLocation(r.program.get(), "u_light_dir");

  r.box = upload(make_box());
  r.cylinder = upload(make_cylinder(40));
  r.sphere = upload(make_sphere(16, 32));
  std::map<const TriangleMesh*, int> uploaded;
  for (const auto& shape : r.robot.shapes) {
    int index = -1;
    if (shape.kind == VisualShape::Kind::kMesh) {
      const auto [it, added] = uploaded.emplace(shape.mesh.get(), static_cast<int>(r.meshes.size()));
      if (added) r.meshes.push_back(upload(fitted_mesh(*shape.mesh)));
      index = it->second;
    }
    r.shape_mesh.push_back(index);
  }

  r.flat_vao = new_vertex_array();
  r.flat_vbo = new_buffer();
  glBindVertexArray(r.flat_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, r.flat_vbo.get());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glDisableVertexAttribArray(1);
  glVertexAttrib3f(1, 0.0f, 0.0f, 1.0f);  // flat geometry faces up
  glBindVertexArray(0);
}

Renderer::~Renderer() {
  // GL objects must go while their context is current; the context itself goes last (it is
  // declared before the GL names in Impl, so it is destroyed after them).
  if (impl_) impl_->context.try_make_current();
}

const std::string& Renderer::gl_renderer() const { return impl_->renderer_name; }
const std::string& Renderer::gl_version() const { return impl_->version; }
Eigen::Vector3f Renderer::robot_colour() const { return impl_->main_colour; }

Image Renderer::render(const SceneFrame& frame, const Camera& camera, int width, int height,
                       const DrawOptions& options) {
  Image img;
  render(frame, camera, width, height, options, &img);
  return img;
}

void Renderer::render(const SceneFrame& frame, const Camera& camera, int width, int height,
                      const DrawOptions& options, Image* out) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("Renderer::render: empty image size");
  Impl& r = *impl_;
  r.context.make_current();
  // Supersampled: the framebuffer and viewport are `ss` times larger; everything below is laid
  // out for width x height, so only the sampling density changes.
  constexpr double kMaxSupersampledPixels = 4096.0 * 4096.0;
  int ss = std::max(1, options.supersample);
  if (ss > 1 && (width * static_cast<double>(ss) > r.max_renderbuffer_size ||
                 height * static_cast<double>(ss) > r.max_renderbuffer_size ||
                 static_cast<double>(width) * height * ss * ss > kMaxSupersampledPixels))
    ss = 1;
  const int fb_w = width * ss, fb_h = height * ss;
  r.ensure_framebuffers(fb_w, fb_h, ss > 1 ? 0 : options.msaa_samples);
  glBindFramebuffer(GL_FRAMEBUFFER, r.samples > 1 ? r.ms_fbo.get() : r.resolve_fbo.get());
  glViewport(0, 0, fb_w, fb_h);
  // The top view sees nothing but ground: clearing to its colour gives the same pixels as
  // drawing it, without a full-screen pass of the rasteriser. Perspective views clear to the sky.
  const Eigen::Vector3f& background = camera.orthographic ? palette::kGround : palette::kSky;
  glClearColor(background.x(), background.y(), background.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(r.program.get());
  const Eigen::Vector3f light = Eigen::Vector3f(0.4f, 0.3f, 1.0f).normalized();
  glUniform3f(r.u_light, light.x(), light.y(), light.z());
  const Eigen::Matrix4d vp = camera.view_projection();
  // The ground layers are drawn at z = 0 and sheared onto the ground's plane: z += gradient . xy
  // (so a path point keeps its x, y, as the planar pose does).
  Eigen::Matrix4d onto_ground = Eigen::Matrix4d::Identity();
  onto_ground(2, 0) = frame.ground.gradient.x();
  onto_ground(2, 1) = frame.ground.gradient.y();
  const Eigen::Matrix4d ground_vp = vp * onto_ground;

  const double px = camera.orthographic ? 2.0 * camera.half_height_m / height : 0.0;
  LineWidth lw;
  lw.eye = camera.eye;
  lw.metres_per_pixel = px;
  lw.view_projection = ground_vp;
  lw.half_w_px = width / 2.0;
  lw.half_h_px = height / 2.0;

  // Ground area: what the top view sees, or the scene plus 12 m in perspective (beyond it the
  // sky, which gives the chase view a horizon).
  Rect area;
  if (camera.orthographic) {
    const double hw = 1.0 / camera.projection(0, 0), hh = camera.half_height_m;
    area = {camera.eye.head<2>() - Eigen::Vector2d(hw, hh), camera.eye.head<2>() + Eigen::Vector2d(hw, hh)};
  } else {
    auto pts = scene_points(frame);
    pts.emplace_back(camera.eye.head<2>());
    Eigen::Vector2d lo = pts.front(), hi = pts.front();
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    area = {lo.array() - 12.0, hi.array() + 12.0};
  }
  area.lo = area.lo.array().floor();
  area.hi = area.hi.array().ceil();

  // Painter's order on the ground plane (depth test off): ground, grid, axes, reference,
  // driven path, markers. The camera is always above the ground, so everything the robot
  // covers lies behind it: the robot is drawn after, with the depth test on.
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  Triangles& t = r.scratch;
  t.clear();
  if (!camera.orthographic) {  // the top view was cleared to the ground's colour
    add_quad(t, area.lo, {area.hi.x(), area.lo.y()}, area.hi, {area.lo.x(), area.hi.y()}, 0.0);
    r.draw_flat(t, ground_vp, palette::kGround);
  }

  t.clear();
  // Perspective: lines 1 m apart at ground distance d appear focal * height / d^2 pixels
  // apart; beyond the distance where that drops below 8 px they only alias into dots, so the
  // grid stops there (the plain ground goes on). Cut in 0.25 m pieces.
  const double focal_px = camera.projection(1, 1) * height / 2.0;
  const double grid_range = camera.orthographic
                                ? 1e9
                                : std::clamp(std::sqrt(focal_px * std::max(camera.eye.z(), 0.05) / 8.0), 3.0, 60.0);
  const double piece = camera.orthographic ? 1e9 : 0.25;
  // Only lines in view, and a bounded number of them whatever the coordinates: the top view
  // puts them at its tick step (4-10 across, labelled by the overlay); perspective keeps 1 m
  // inside grid_range of the eye (at most 121 lines of 480 pieces).
  Rect grid = area;
  double step = 1.0;
  if (camera.orthographic) {
    grid = {camera.eye.head<2>() - Eigen::Vector2d(1.0 / camera.projection(0, 0), camera.half_height_m),
            camera.eye.head<2>() + Eigen::Vector2d(1.0 / camera.projection(0, 0), camera.half_height_m)};
    step = tick_step(grid.hi.x() - grid.lo.x());
  } else {
    const Eigen::Vector2d eye = camera.eye.head<2>();
    grid.lo = grid.lo.cwiseMax(eye - Eigen::Vector2d::Constant(grid_range));
    grid.hi = grid.hi.cwiseMin(eye + Eigen::Vector2d::Constant(grid_range));
  }
  const double gx0 = std::ceil(grid.lo.x() / step), gx1 = std::floor(grid.hi.x() / step);
  const double gy0 = std::ceil(grid.lo.y() / step), gy1 = std::floor(grid.hi.y() / step);
  for (int i = 0; i < 256 && gx0 + i <= gx1; ++i) {
    const double x = (gx0 + i) * step;
    add_line(t, {x, grid.lo.y()}, {x, grid.hi.y()}, lw, 1.2, 0.004, piece, grid_range);
  }
  for (int i = 0; i < 256 && gy0 + i <= gy1; ++i) {
    const double y = (gy0 + i) * step;
    add_line(t, {grid.lo.x(), y}, {grid.hi.x(), y}, lw, 1.2, 0.004, piece, grid_range);
  }
  r.draw_flat(t, ground_vp, palette::kGridLine);

  // World axes at the origin, 0.3 m long (REP-103: x red, y green).
  t.clear();
  add_line(t, {0.0, 0.0}, {0.3, 0.0}, lw, 3.0, 0.015, 0.1);
  r.draw_flat(t, ground_vp, palette::kAxisX);
  t.clear();
  add_line(t, {0.0, 0.0}, {0.0, 0.3}, lw, 3.0, 0.015, 0.1);
  r.draw_flat(t, ground_vp, palette::kAxisY);

  if (camera.orthographic) r.draw_ground_footprints(frame.ground, ground_vp);

  // Paths: 3 px wide, and at least 1.5 cm on the ground so they read next to the robot.
  const double path_min_m = camera.orthographic ? 0.0 : 0.015;
  t.clear();
  add_polyline(t, frame.reference_path, lw, 3.0, path_min_m, 0.0);
  r.draw_flat(t, ground_vp, palette::kReference);
  if (options.path_fade_s > 0.0 && frame.driven_t_s.size() == frame.driven_path.size()) {
    // Fading with age: the path cut where its fade level (one of kLevels) changes, oldest
    // first, each piece in kDriven mixed towards the ground by its level. The boundary point
    // belongs to both pieces so the ribbon has no gap.
    constexpr int kLevels = 8;
    const auto level = [&](std::size_t i) {
      const double age = frame.t_s - frame.driven_t_s[i];
      const double f = std::clamp((age - options.path_fade_s) / options.path_fade_s, 0.0, 1.0);
      return static_cast<int>(std::lround(f * kLevels));
    };
    std::vector<Eigen::Vector2d> piece_points;
    std::size_t i = 0;
    while (i < frame.driven_path.size()) {
      const int lv = level(i);
      piece_points.clear();
      std::size_t j = i;
      while (j < frame.driven_path.size() && level(j) == lv) piece_points.push_back(frame.driven_path[j++]);
      if (j < frame.driven_path.size()) piece_points.push_back(frame.driven_path[j]);
      const float w = 0.75f * static_cast<float>(lv) / kLevels;
      t.clear();
      add_polyline(t, piece_points, lw, 3.0, path_min_m, 0.0);
      r.draw_flat(t, ground_vp, (1.0f - w) * palette::kDriven + w * palette::kGround);
      i = j;
    }
  } else {
    t.clear();
    add_polyline(t, frame.driven_path, lw, 3.0, path_min_m, 0.0);
    r.draw_flat(t, ground_vp, palette::kDriven);
  }

  const double marker = camera.orthographic ? std::max(30.0 * px, 0.06) : 0.15;
  for (const auto& m : options.markers) {
    t.clear();
    add_arrow(t, m, marker, camera.orthographic ? 2.0 * px : 0.01, 0.0);
    r.draw_flat(t, ground_vp, Eigen::Vector3f(0.15f, 0.15f, 0.15f));
    t.clear();
    add_arrow(t, m, marker, 0.0, 0.0);
    r.draw_flat(t, ground_vp, m.colour);
  }

  if (options.draw_robot) {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glUseProgram(r.program.get());
    for (std::size_t i = 0; i < r.robot.shapes.size(); ++i) {
      const VisualShape& s = r.robot.shapes[i];
      if (s.link >= static_cast<int>(frame.link_poses.size()))
        throw std::invalid_argument("SceneFrame has " + std::to_string(frame.link_poses.size()) +
                                    " link poses, shape " + std::to_string(i) + " needs link " +
                                    std::to_string(s.link));
      const Eigen::Isometry3d pose = frame.link_poses[static_cast<std::size_t>(s.link)] * s.origin;
      const Eigen::Affine3d model = pose * Eigen::Scaling(s.size);
      const Eigen::Matrix3d normal = model.linear().inverse().transpose();
      const GpuMesh& mesh = s.kind == VisualShape::Kind::kMesh ? r.meshes[static_cast<std::size_t>(r.shape_mesh[i])]
                                                              : r.mesh_of(s.kind);
      r.set_uniforms(vp * model.matrix(), normal, r.shape_colours[i], true);
      glBindVertexArray(mesh.vao.get());
      glDrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_DEPTH_TEST);
  }

  if (!camera.orthographic) r.draw_ground_boxes(frame.ground, vp);

  if (r.samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r.ms_fbo.get());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, r.resolve_fbo.get());
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, r.resolve_fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  if (ss > 1) {
    r.supersampled.resize(static_cast<std::size_t>(fb_w) * static_cast<std::size_t>(fb_h) * 3);
    glReadPixels(0, 0, fb_w, fb_h, GL_RGB, GL_UNSIGNED_BYTE, r.supersampled.data());
    box_filter_down(r.supersampled, fb_w, fb_h, ss, out);
  } else {
    // RGBA is the framebuffer's own layout, which llvmpipe copies out as it is; RGB goes
    // through a conversion per pixel that cost more than dropping alpha here, while the rows
    // are flipped anyway (GL gives them bottom-up; images here are top row first).
    out->width = width;
    out->height = height;
    const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
    r.rgba.resize(w * h * 4);
    out->rgb.resize(w * h * 3);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, r.rgba.data());
    for (std::size_t y = 0; y < h; ++y) {
      const std::uint8_t* src = r.rgba.data() + (h - 1 - y) * w * 4;
      std::uint8_t* dst = out->rgb.data() + y * w * 3;
      // Four bytes a pixel, each store's fourth byte overwritten by the next pixel's first;
      // the row's last pixel takes three, so nothing is written past the row.
      for (std::size_t x = 0; x + 1 < w; ++x) std::memcpy(dst + 3 * x, src + 4 * x, 4);
      std::memcpy(dst + 3 * (w - 1), src + 4 * (w - 1), 3);
    }
  }
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + hex(err) + " while rendering");

  // Legend, title, scale bar and ticks: laid out and painted on the CPU into the read-back
  // image (render/overlay.h).
  OverlayInput in;
  in.width = width;
  in.height = height;
  in.text = options.text;
  if (options.legend) {
    in.legend.push_back({"reference", palette::kReference});
    in.legend.push_back({options.run_name.empty() ? "driven" : options.run_name, palette::kDriven});
    if (options.draw_robot && !r.robot.shapes.empty()) in.legend.push_back({"robot", r.main_colour});
    for (const auto& m : options.markers)
      if (!m.label.empty()) in.legend.push_back({m.label, m.colour});
    if (!options.text)
      for (auto& e : in.legend) e.label.clear();
  }
  if (options.text) {
    if (!options.run_name.empty()) in.title.push_back(options.run_name);
    if (options.show_time) {
      char t_text[48];
      std::snprintf(t_text, sizeof t_text, "t = %.2f s", frame.t_s);
      in.title.push_back(t_text);
    }
    if (camera.orthographic) in.top = TopViewFrame{camera.eye.head<2>(), px};
  }
  const FontFor font = [&r](int pixel_height) -> Font& { return r.font(pixel_height); };
  paint_overlay(layout_overlay(in, font), font, out);
}

}  // namespace trackbench::render
