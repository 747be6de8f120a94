#include "renderer.h"

// osmesa.h brings gl.h, which glext.h extends: the order matters.
// clang-format off
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/glext.h>
// clang-format on

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "scene/scene.h"

namespace facet::render {
namespace {

using Mat4 = Eigen::Matrix4d;

Mat4 lookAt(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized(), s = f.cross(up).normalized(), u = s.cross(f);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Mat4 projection(const Camera& c, double aspect) {
  Mat4 p = Mat4::Zero();
  const double n = c.near_clip, f = c.far_clip;
  if (c.orthographic) {
    const double t = c.half_height, r = t * aspect;
    p(0, 0) = 1 / r;
    p(1, 1) = 1 / t;
    p(2, 2) = -2 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1;
  } else {
    const double t = 1 / std::tan(0.5 * c.fov_deg * kPi / 180);
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = -(f + n) / (f - n);
    p(2, 3) = -2 * f * n / (f - n);
    p(3, 2) = -1;
  }
  return p;
}

Vec3 slerp(const Vec3& a, const Vec3& b, double t) {
  const double c = std::clamp(a.dot(b), -1.0, 1.0), th = std::acos(c);
  if (th < 1e-9) return a;
  return ((std::sin((1 - t) * th) * a + std::sin(t * th) * b) / std::sin(th)).normalized();
}

struct MeshData {
  std::vector<float> v;  // x y z nx ny nz per vertex, triangles
  void vertex(const Vec3& p, const Vec3& n) {
    for (int k = 0; k < 3; ++k) v.push_back(static_cast<float>(p[k]));
    for (int k = 0; k < 3; ++k) v.push_back(static_cast<float>(n[k]));
  }
  void tri(const Vec3& a, const Vec3& na, const Vec3& b, const Vec3& nb, const Vec3& c,
           const Vec3& nc) {
    vertex(a, na), vertex(b, nb), vertex(c, nc);
  }
};

// The particle as it is: each face its own flat polygon (moved out by the rounding radius),
// and for a rounded shape the cylinder strips along the edges and the sphere caps at the
// corners that the rounding sweeps.
MeshData polyhedronMesh(const ConvexPolyhedron& core, double r) {
  MeshData m;
  const auto& V = core.verts();
  for (const PolyFace& f : core.faces()) {
    const Vec3 off = r * f.normal;
    for (size_t k = 1; k + 1 < f.verts.size(); ++k)
      m.tri(V[f.verts[0]] + off, f.normal, V[f.verts[k]] + off, f.normal, V[f.verts[k + 1]] + off,
            f.normal);
  }
  if (r <= 0) return m;
  const int seg = 4;
  for (const PolyEdge& e : core.edges()) {
    const Vec3 n0 = core.faces()[e.face0].normal, n1 = core.faces()[e.face1].normal;
    for (int s = 0; s < seg; ++s) {
      const Vec3 a = slerp(n0, n1, double(s) / seg), b = slerp(n0, n1, double(s + 1) / seg);
      m.tri(V[e.a] + r * a, a, V[e.b] + r * a, a, V[e.b] + r * b, b);
      m.tri(V[e.a] + r * a, a, V[e.b] + r * b, b, V[e.a] + r * b, b);
    }
  }
  for (size_t v = 0; v < V.size(); ++v) {
    const std::vector<int>& fs = core.vertexFaces(static_cast<int>(v));
    Vec3 c = Vec3::Zero();
    for (int f : fs) c += core.faces()[f].normal;
    c.normalize();
    for (size_t i = 0; i < fs.size(); ++i) {
      const Vec3 a = core.faces()[fs[i]].normal, b = core.faces()[fs[(i + 1) % fs.size()]].normal;
      for (int s = 0; s < seg; ++s) {
        const Vec3 p = slerp(a, b, double(s) / seg), q = slerp(a, b, double(s + 1) / seg);
        m.tri(V[v] + r * c, c, V[v] + r * p, p, V[v] + r * q, q);
      }
    }
  }
  return m;
}

MeshData sphereMesh(double r) {
  MeshData m;
  const int st = 12, sl = 24;
  auto p = [&](int i, int j) {
    const double th = kPi * i / st, ph = 2 * kPi * j / sl;
    return Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int i = 0; i < st; ++i)
    for (int j = 0; j < sl; ++j) {
      const Vec3 a = p(i, j), b = p(i + 1, j), c = p(i + 1, j + 1), d = p(i, j + 1);
      m.tri(r * a, a, r * b, b, r * c, c);
      m.tri(r * a, a, r * c, c, r * d, d);
    }
  return m;
}

MeshData discMesh(double r, double t) {
  MeshData m;
  const int sl = 32;
  for (int j = 0; j < sl; ++j) {
    const double a = 2 * kPi * j / sl, b = 2 * kPi * (j + 1) / sl;
    const Vec3 na(std::cos(a), 0, std::sin(a)), nb(std::cos(b), 0, std::sin(b));
    const Vec3 y(0, 0.5 * t, 0);
    m.tri(r * na - y, na, r * nb - y, nb, r * nb + y, nb);
    m.tri(r * na - y, na, r * nb + y, nb, r * na + y, na);
    m.tri(y, Vec3::UnitY(), r * na + y, Vec3::UnitY(), r * nb + y, Vec3::UnitY());
    m.tri(-y, -Vec3::UnitY(), r * nb - y, -Vec3::UnitY(), r * na - y, -Vec3::UnitY());
  }
  return m;
}

MeshData quadMesh(double hx, double hy) {  // in the local x-y plane, normal +z
  MeshData m;
  const Vec3 n = Vec3::UnitZ();
  m.tri({-hx, -hy, 0}, n, {hx, -hy, 0}, n, {hx, hy, 0}, n);
  m.tri({-hx, -hy, 0}, n, {hx, hy, 0}, n, {-hx, hy, 0}, n);
  return m;
}

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
uniform mat4 mvp;
uniform mat4 model;
out vec3 wn;
void main() {
  wn = mat3(model) * nrm;
  gl_Position = mvp * vec4(pos, 1.0);
})";

const char* kFragment = R"(#version 330 core
in vec3 wn;
uniform vec4 color;
uniform vec3 light;
out vec4 frag;
void main() {
  float d = abs(dot(normalize(wn), light));
  frag = vec4(color.rgb * (0.3 + 0.7 * d), color.a);
})";

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("render: shader compile failed: ") + log);
  }
  return s;
}

Rgb ramp(double u) {  // blue -> cyan -> green -> yellow -> red
  u = std::clamp(u, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4 * u - 3), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4 * u - 2), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4 * u - 1), 0.0, 1.0);
  return {static_cast<uint8_t>(255 * r), static_cast<uint8_t>(255 * g),
          static_cast<uint8_t>(255 * b)};
}

}  // namespace

struct Renderer::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;
  GLuint program = 0;
  GLint uMvp = -1, uModel = -1, uColor = -1, uLight = -1;
  struct Mesh {
    GLuint vao = 0, vbo = 0;
    GLsizei count = 0;
  };
  std::map<int, Mesh> shapes;
  const Model* model = nullptr;
  Mesh plate, floor;

  Mesh upload(const MeshData& d) {
    Mesh m;
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
    glBufferData(GL_ARRAY_BUFFER, d.v.size() * sizeof(float), d.v.data(), GL_STATIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    m.count = static_cast<GLsizei>(d.v.size() / 6);
    return m;
  }
  void release(Mesh& m) {
    if (m.vbo) glDeleteBuffers(1, &m.vbo);
    if (m.vao) glDeleteVertexArrays(1, &m.vao);
    m = Mesh{};
  }
  const Mesh& shapeMesh(const Model& mdl, int shape) {
    if (model != &mdl) {
      for (auto& [k, m] : shapes) release(m);
      shapes.clear();
      model = &mdl;
    }
    auto it = shapes.find(shape);
    if (it != shapes.end()) return it->second;
    const Shape& s = mdl.shapes[shape];
    MeshData d = s.type == ShapeType::Disc
                     ? discMesh(s.sweep_radius, s.volume / (kPi * s.sweep_radius * s.sweep_radius))
                 : s.type == ShapeType::Sphere ? sphereMesh(s.sweep_radius)
                                               : polyhedronMesh(s.core, s.sweep_radius);
    return shapes[shape] = upload(d);
  }
  void draw(const Mesh& m, const Mat4& vp, const Mat4& model4, Rgb c, float alpha) {
    const Eigen::Matrix4f mvp = (vp * model4).cast<float>(), mf = model4.cast<float>();
    glUniformMatrix4fv(uMvp, 1, GL_FALSE, mvp.data());
    glUniformMatrix4fv(uModel, 1, GL_FALSE, mf.data());
    glUniform4f(uColor, c.r / 255.f, c.g / 255.f, c.b / 255.f, alpha);
    glBindVertexArray(m.vao);
    glDrawArrays(GL_TRIANGLES, 0, m.count);
  }
};

Renderer::Renderer(int width, int height) : impl_(new Impl), width_(width), height_(height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw std::invalid_argument("render: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is out of range (16 to 8192)");
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         4,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         5,
                         0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) throw std::runtime_error("render: cannot create an OSMesa 4.5 core context");
  impl_->buffer.resize(4 * static_cast<size_t>(width) * height);
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, width, height))
    throw std::runtime_error("render: OSMesaMakeCurrent failed");
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  impl_->program = glCreateProgram();
  glAttachShader(impl_->program, vs);
  glAttachShader(impl_->program, fs);
  glLinkProgram(impl_->program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  impl_->uMvp = glGetUniformLocation(impl_->program, "mvp");
  impl_->uModel = glGetUniformLocation(impl_->program, "model");
  impl_->uColor = glGetUniformLocation(impl_->program, "color");
  impl_->uLight = glGetUniformLocation(impl_->program, "light");
  impl_->floor = impl_->upload(quadMesh(1.0, 1.0));
  impl_->plate = impl_->upload(quadMesh(0.5, 0.5));
  glViewport(0, 0, width, height);
}

Renderer::~Renderer() {
  if (impl_->ctx) {
    for (auto& [k, m] : impl_->shapes) impl_->release(m);
    impl_->release(impl_->floor);
    impl_->release(impl_->plate);
    if (impl_->program) glDeleteProgram(impl_->program);
    OSMesaDestroyContext(impl_->ctx);
  }
}

Eigen::Vector2d Renderer::project(const Camera& c, const Vec3& p) const {
  const Mat4 vp = projection(c, double(width_) / height_) * lookAt(c.eye, c.target, c.up);
  const Eigen::Vector4d q = vp * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  return {(q.x() / q.w() + 1) * 0.5 * width_, (1 - q.y() / q.w()) * 0.5 * height_};
}

Image Renderer::draw(const SceneView& view, const State& state, const Camera& cam,
                     const FrameStyle& style) {
  const Model& m = *view.model;
  Impl& I = *impl_;
  OSMesaMakeCurrent(I.ctx, I.buffer.data(), GL_UNSIGNED_BYTE, width_, height_);
  glClearColor(style.background.r / 255.f, style.background.g / 255.f, style.background.b / 255.f,
               1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(I.program);
  const Vec3 fwd = (cam.target - cam.eye).normalized(), right = fwd.cross(cam.up).normalized();
  const Vec3 light = (-fwd + 0.6 * cam.up - 0.4 * right).normalized();
  glUniform3f(I.uLight, float(light.x()), float(light.y()), float(light.z()));
  const Mat4 vp = projection(cam, double(width_) / height_) * lookAt(cam.eye, cam.target, cam.up);
  auto pose = [&](int i) {
    Mat4 t = Mat4::Identity();
    t.block<3, 3>(0, 0) = state.q[i].toRotationMatrix();
    t.block<3, 1>(0, 3) = state.x[i];
    return t;
  };
  std::vector<int> plates, glass;
  // The cut (walls = cut): the plane through the target along the camera's up direction
  // facing the camera (upright, so a vertical wall's triangles are cut along clean lines).
  Vec3 cut_normal = cam.eye - cam.target;
  cut_normal -= cam.up.normalized() * cam.up.normalized().dot(cut_normal);
  if (cut_normal.squaredNorm() == 0) cut_normal = cam.eye - cam.target;
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    if (i < state.active.size() && !state.active[i]) continue;
    const Body& b = m.bodies[i];
    const Shape& s = m.shapes[b.shape];
    const int ii = static_cast<int>(i);
    if (b.mobility == Mobility::Dynamic) {
      const int set = i < view.set_of.size() ? view.set_of[i] : -1;
      const Rgb c =
          style.color == ColorMode::Speed ? ramp(state.v[i].norm() / style.speed_max)
          : style.color == ColorMode::Spin
              ? ramp((i < state.w.size() ? state.w[i].norm() : 0.0) / style.speed_max)
              : kindColor(set >= 0 && set < int(view.set_names.size()) ? view.set_names[set] : "",
                          set);
      I.draw(I.shapeMesh(m, b.shape), vp, pose(ii), c, 1);
    } else if (style.walls) {
      if (s.type == ShapeType::Plane) {
        const Vec3 n = state.q[i] * Vec3::UnitZ();
        if (view.plates && std::abs(n.y()) > 0.99) {
          plates.push_back(ii);
        } else {
          I.draw(I.floor, vp, pose(ii), {205, 205, 210}, 1);
        }
      } else {
        const bool gate = static_cast<int>(i) == view.gate;
        if (style.wall_mode == FrameStyle::Walls::Cut && !gate &&
            (state.x[i] - cam.target).dot(cut_normal) > 0)
          continue;
        if (style.wall_mode == FrameStyle::Walls::Transparent && !gate) {
          glass.push_back(ii);
          continue;
        }
        I.draw(I.shapeMesh(m, b.shape), vp, pose(ii), gate ? Rgb{90, 90, 96} : Rgb{150, 150, 158},
               1);
      }
    }
  }
  if (!glass.empty()) {  // after every opaque body, without writing depth
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    for (int g : glass)
      I.draw(I.shapeMesh(m, m.bodies[g].shape), vp, pose(g), {170, 200, 235}, 0.18f);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  if (style.plates && !plates.empty()) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    for (int p : plates) {
      // The plate: a rectangle in the plane spanning the hopper's width and height.
      Mat4 t = Mat4::Identity();
      const Vec3 n = state.q[p] * Vec3::UnitZ();
      t.block<3, 1>(0, 0) = Vec3::UnitX() * view.plate_width;
      t.block<3, 1>(0, 1) = Vec3::UnitZ() * (view.plate_top - view.plate_bottom);
      t.block<3, 1>(0, 2) = n;
      t.block<3, 1>(0, 3) = Vec3(0, state.x[p].y(), 0.5 * (view.plate_top + view.plate_bottom));
      I.draw(I.plate, vp, t, {170, 200, 235}, 0.12f);
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glFinish();
  Image img(width_, height_);
  for (int y = 0; y < height_; ++y) {
    const unsigned char* row = &I.buffer[4 * static_cast<size_t>(height_ - 1 - y) * width_];
    for (int x = 0; x < width_; ++x) img.set(x, y, {row[4 * x], row[4 * x + 1], row[4 * x + 2]});
  }
  if (!style.overlay) return img;
  // Time stamp, scale bar (orthographic), legend.
  const Rgb ink{20, 20, 25};
  char t[64];
  std::snprintf(t, sizeof t, "t = %.3f s", state.time);
  img.text(12, 12, t, ink, 2);
  if (cam.orthographic) {
    const double ppm = pixelsPerMetre(cam);
    double len = 1e-3;
    for (double cand : {1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1, 0.2, 0.5, 1.0, 2.0})
      if (cand * ppm <= 0.2 * width_) len = cand;
    const int px = static_cast<int>(std::lround(len * ppm));
    img.fillRect(12, height_ - 20, 12 + px, height_ - 14, ink);
    char lab[32];
    std::snprintf(lab, sizeof lab, len < 0.01 ? "%.0f mm" : "%.0f cm",
                  len < 0.01 ? len * 1e3 : len * 1e2);
    img.text(12, height_ - 40, lab, ink, 2);
  }
  if (style.color == ColorMode::Set) {
    int y = 12;
    for (size_t k = 0; k < view.set_names.size(); ++k) {
      const int w = Image::textWidth(view.set_names[k]);
      img.fillRect(width_ - 36 - w, y, width_ - 22 - w, y + 14,
                   kindColor(view.set_names[k], int(k)));
      img.text(width_ - 14 - w, y, view.set_names[k], ink, 2);
      y += 20;
    }
  } else {
    const int x0 = width_ - 40, y0 = 40, h = std::min(200, height_ / 2);
    for (int y = 0; y < h; ++y)
      img.fillRect(x0, y0 + y, x0 + 16, y0 + y + 1, ramp(1 - double(y) / h));
    char top[32];
    std::snprintf(top, sizeof top, style.color == ColorMode::Spin ? "%.2g rad/s" : "%.2g m/s",
                  style.speed_max);
    img.text(x0 - Image::textWidth(top) + 16, y0 - 20, top, ink, 2);
    img.text(x0 - 16, y0 + h + 4, "0", ink, 2);
  }
  return img;
}

Rgb kindColor(const std::string& name, int index) {
  if (name.find("d4") == 0 && name.size() == 2) return {200, 40, 40};
  if (name == "d6") return {235, 225, 200};
  if (name == "d8") return {40, 90, 200};
  if (name == "d10") return {40, 160, 70};
  if (name == "d20") return {240, 140, 30};
  if (name.find("sphere") != std::string::npos || name == "gumball") return {230, 110, 170};
  static const Rgb palette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127}};
  return palette[(index < 0 ? 0 : index) % 8];
}

SceneView sceneView(const Scene& sc, const BuiltScene& b) {
  SceneView v;
  v.model = &b.model;
  v.set_of = b.set_of;
  v.gate = b.gate;
  for (const ParticleSet& p : sc.particles) v.set_names.push_back(p.name);
  if (sc.hopper.enabled && !sc.two_d) {
    v.plates = true;
    v.plate_width = sc.hopper.width + 2 * sc.hopper.wall_thickness;
    v.plate_bottom = b.exit_z;
    v.plate_top = sc.hopper.height;
  }
  return v;
}

Camera sceneCamera(const Scene& sc, const BuiltScene& b) {
  const Scene::Render& r = sc.render;
  Camera c = cameraPreset(r.camera, sc, b, double(r.width) / r.height, r.distance, r.fov);
  if (r.custom_view) {
    c.eye = r.eye;
    c.target = r.target;
    const Vec3 f = (c.target - c.eye).normalized();
    c.up = std::abs(f.z()) > 0.99 ? Vec3::UnitY() : Vec3::UnitZ();
  }
  if (r.half_height > 0) c.half_height = r.half_height;
  return c;
}

FrameStyle sceneStyle(const Scene& sc) {
  FrameStyle s;
  s.color = sc.render.color;
  s.speed_max = sc.render.speed_max;
  s.wall_mode = sc.render.walls == "cut"           ? FrameStyle::Walls::Cut
                : sc.render.walls == "transparent" ? FrameStyle::Walls::Transparent
                                                   : FrameStyle::Walls::Solid;
  return s;
}

Camera cameraPreset(const std::string& name, const Scene& sc, const BuiltScene& b, double aspect,
                    double distance, double fov_deg) {
  // The region to frame: the hopper (down to where particles leave), else the particles
  // with fixed starts and the box walls.
  Vec3 lo(-0.1, 0, -0.1), hi(0.1, 0, 0.1);
  if (sc.hopper.enabled) {
    const double hx = 0.5 * sc.hopper.width + sc.hopper.wall_thickness;
    lo = Vec3(-hx, 0, b.exit_z - 0.01);
    hi = Vec3(hx, 0, sc.hopper.height + 0.01);
  } else {
    bool any = false;
    for (int i : b.particles) {
      const Body& body = b.model.bodies[i];
      if (sc.particles[b.set_of[i]].positions.empty()) continue;
      const double r = b.model.shapes[body.shape].bounding_radius;
      const Vec3 p = body.x0;
      if (!any) lo = p - Vec3::Constant(r), hi = p + Vec3::Constant(r), any = true;
      lo = lo.cwiseMin(p - Vec3::Constant(4 * r));
      hi = hi.cwiseMax(p + Vec3::Constant(4 * r));
    }
  }
  const Vec3 centre = 0.5 * (lo + hi);
  Camera c;
  c.target = Vec3(centre.x(), 0, centre.z());
  c.eye = c.target - Vec3(0, 2, 0);
  c.up = Vec3::UnitZ();
  c.half_height = 0.55 * std::max(hi.z() - lo.z(), (hi.x() - lo.x()) / aspect);
  if (name == "front") return c;
  if (name == "orifice") {
    const double o = sc.hopper.enabled ? sc.hopper.orifice : 0.1;
    c.target = Vec3(0, 0, 0);
    c.eye = c.target - Vec3(0, 2, 0);
    c.half_height = 1.25 * o;
    return c;
  }
  if (name == "perspective") {
    c.orthographic = false;
    c.fov_deg = fov_deg;
    c.eye = c.target - Vec3(0, distance, 0) + Vec3(0, 0, 0.15 * distance);
    return c;
  }
  throw std::invalid_argument("unknown camera '" + name +
                              "' (expected \"front\", \"orifice\" or \"perspective\")");
}

}  // namespace facet::render
