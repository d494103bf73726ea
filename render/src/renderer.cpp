#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "camera.hpp"
#include "capsule_pass.hpp"
#include "cell_buffers.hpp"
#include "colour_bar.hpp"
#include "colour_maps.hpp"
#include "myxo/render.hpp"
#include "osmesa_context.hpp"
#include "scene.hpp"
#include "text_overlay.hpp"
#include "tube_pass.hpp"

namespace myxo::render {
using namespace detail;

namespace {
const cv::Scalar kPaper(245, 246, 247);  // BGR: margins / outside the domain
const float kPaperGL[3] = {247 / 255.0f, 246 / 255.0f, 245 / 255.0f};
const float kBoxGL[3] = {1.0f, 1.0f, 1.0f};

struct Layout {
  cv::Rect plot, legend;
  int font = 12, top = 0, bottom = 0;
};

std::string legend_label(Colouring c) {
  switch (c) {
    case Colouring::Speed: return "speed (µm/min)";
    case Colouring::Strain: return "segment energy (J)";
    default: return "";
  }
}
}  // namespace

struct Renderer::Impl {
  RenderOptions opt;
  OsmesaContext ctx;
  Text text;
  CellBuffers cells;
  CapsulePass flat;
  TubePass tubes;
  GLuint fbo = 0, colour_rb = 0, depth_rb = 0;
  int samples = 1;
  cv::Mat out;
  SceneData scene;
  Camera last_cam;
  float last_vp[4] = {0, 0, 1, 1};

  explicit Impl(const RenderOptions& o) : opt(o), ctx(o.width, o.height) {
    cells.create();
    flat.create();
    tubes.create();
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    samples = std::clamp(opt.samples, 1, std::min(4, static_cast<int>(max_samples)));
    glGenRenderbuffers(1, &depth_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH_COMPONENT24, o.width,
                                     o.height);
    glGenRenderbuffers(1, &colour_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, o.width, o.height);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("render: framebuffer with " + std::to_string(samples) + " samples is incomplete");
    check_gl("renderer setup");
  }
  ~Impl() {
    ctx.make_current();
    cells.destroy();
    flat.destroy();
    tubes.destroy();
    glDeleteFramebuffers(1, &fbo);
    glDeleteRenderbuffers(1, &colour_rb);
    glDeleteRenderbuffers(1, &depth_rb);
  }

  Layout layout(const Scale& scale) const {
    Layout L;
    const int W = opt.width, H = opt.height;
    L.font = std::max(10, static_cast<int>(std::lround(0.028 * H)));
    if (!opt.furniture) {
      L.plot = cv::Rect(0, 0, W, H);
      return L;
    }
    BarStyle st{L.font, {}};
    int legend_w = 0;
    if (opt.colouring == Colouring::Speed || opt.colouring == Colouring::Strain)
      legend_w = colour_bar_width(scale, legend_label(opt.colouring), text, st);
    else if (opt.colouring == Colouring::Orientation)
      legend_w = orientation_legend_width(text, st);
    L.top = L.bottom = static_cast<int>(std::lround(1.9 * L.font));
    const int side = L.font / 2;
    L.plot = cv::Rect(side, L.top, std::max(16, W - 2 * side - legend_w), std::max(16, H - L.top - L.bottom));
    L.legend = cv::Rect(L.plot.x + L.plot.width, L.top, legend_w, L.plot.height);
    return L;
  }

  void furniture(const Frame& f, const Layout& L, const Camera& cam, const Scale& scale) {
    BarStyle st{L.font, {40, 40, 40}};
    const int baseline_top = L.top - L.font * 5 / 8;
    const long minutes = std::lround(std::floor(f.time / 60.0 + 1e-9));
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%ld:%02ld h", minutes < 0 ? "-" : "", std::labs(minutes) / 60,
                  std::labs(minutes) % 60);
    text.put(out, buf, {L.plot.x, baseline_top}, L.font, st.ink);
    if (!opt.title.empty()) {
      int w = text.size(opt.title, L.font).width;
      text.put(out, opt.title, {std::max(L.plot.x + 6 * L.font, (opt.width - w) / 2), baseline_top}, L.font, st.ink);
    }
    if (cam.um_per_px > 0)
      draw_scale_bar(out, {L.plot.x, opt.height - L.bottom / 3}, cam.um_per_px, L.plot.width / 5, text, st);
    if (opt.colouring == Colouring::Speed)
      draw_colour_bar(out, L.legend, viridis, scale, legend_label(opt.colouring), text, st);
    else if (opt.colouring == Colouring::Strain)
      draw_colour_bar(out, L.legend, magma, scale, legend_label(opt.colouring), text, st);
    else if (opt.colouring == Colouring::Orientation)
      draw_orientation_legend(out, L.legend, text, st);
  }

  const cv::Mat& draw(const Frame& f) {
    ctx.make_current();
    build_scene(f, opt, scene);
    const Layout L = layout(scene.scale);
    const int W = opt.width, H = opt.height;
    const float vp[4] = {static_cast<float>(L.plot.x), static_cast<float>(H - L.plot.y - L.plot.height),
                         static_cast<float>(L.plot.width), static_cast<float>(L.plot.height)};
    Camera cam;
    const double R = scene.radius_um;
    if (opt.view == View::Top) cam = make_top(scene.bounds, L.plot.width, L.plot.height);
    else if (opt.view == View::Perspective) cam = make_perspective(scene.bounds, 2 * R, L.plot.width, L.plot.height);
    else cam = make_front(scene.bounds, 2 * R, L.plot.width, L.plot.height);
    if (opt.view != View::Top) sort_back_to_front(scene, cam, opt.view == View::Front);
    cells.upload(scene.positions, scene.colours, scene.instances);
    last_cam = cam;
    std::copy(vp, vp + 4, last_vp);

    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, W, H);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(kPaperGL[0], kPaperGL[1], kPaperGL[2], 1);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glViewport(static_cast<GLint>(vp[0]), static_cast<GLint>(vp[1]), L.plot.width, L.plot.height);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_DEPTH_TEST);

    float clip[4] = {0, 0, 0, 0};
    if (f.periodic) {
      clip[2] = static_cast<float>(scene.bounds.x1);
      clip[3] = static_cast<float>(scene.bounds.y1);
    }
    FlatParams fp;
    fp.view_proj = cam.view_proj;
    fp.N = f.N;
    fp.radius = static_cast<float>(R);
    std::copy(clip, clip + 4, fp.clip);
    if (opt.view == View::Top) {
      glEnable(GL_SCISSOR_TEST);
      auto to_px = [&](double x, double y) {
        return cv::Point2d(vp[0] + (x - cam.visible.x0) / cam.um_per_px, vp[1] + (y - cam.visible.y0) / cam.um_per_px);
      };
      const Bounds& box = f.periodic ? scene.bounds : cam.visible;
      cv::Point2d a = to_px(box.x0, box.y0), b = to_px(box.x1, box.y1);
      glScissor(static_cast<GLint>(std::lround(a.x)), static_cast<GLint>(std::lround(a.y)),
                static_cast<GLsizei>(std::lround(b.x - a.x)), static_cast<GLsizei>(std::lround(b.y - a.y)));
      // White single cells (cluster colouring) need a tinted domain to show.
      if (opt.colouring == Colouring::Cluster) glClearColor(0.87f, 0.88f, 0.90f, 1);
      else glClearColor(kBoxGL[0], kBoxGL[1], kBoxGL[2], 1);
      glClear(GL_COLOR_BUFFER_BIT);
      glScissor(static_cast<GLint>(vp[0]), static_cast<GLint>(vp[1]), L.plot.width, L.plot.height);
      fp.pad = static_cast<float>(R + 2 * cam.um_per_px);
      flat.draw(cells, fp);
      glDisable(GL_SCISSOR_TEST);
    } else {
      TubeParams tp;
      tp.camera = &cam;
      std::copy(vp, vp + 4, tp.viewport);
      tp.N = f.N;
      tp.radius = static_cast<float>(R);
      std::copy(clip, clip + 4, tp.clip);
      const double m = 0.08 * std::max(scene.bounds.w(), scene.bounds.h());
      Bounds floor{scene.bounds.x0 - m, scene.bounds.x1 + m, scene.bounds.y0 - m, scene.bounds.y1 + m};
      float box[4] = {0, 0, 0, 0};
      if (f.periodic) std::copy(clip, clip + 4, box);
      tubes.draw_floor(tp, floor, box);
      fp.shadow = true;
      // Light direction (-0.40, -0.35, 0.85): shadow of the axis (height R) on z = 0.
      fp.shadow_offset[0] = static_cast<float>(0.40 / 0.85 * R);
      fp.shadow_offset[1] = static_cast<float>(0.35 / 0.85 * R);
      fp.pad = static_cast<float>(2 * R);
      if (opt.view == View::Perspective) flat.draw(cells, fp);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      tubes.draw(cells, tp);
      glDisable(GL_DEPTH_TEST);
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, W, H, 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glFinish();
    check_gl("draw");
    cv::Mat rgba(H, W, CV_8UC4, ctx.rgba());
    cv::cvtColor(rgba, out, cv::COLOR_RGBA2BGR);
    if (opt.furniture) furniture(f, L, cam, scene.scale);
    return out;
  }
};

cv::Point2d Renderer::world_to_pixel(double x_m, double y_m, double z_m) const {
  const auto& c = impl_->last_cam;
  const float* vp = impl_->last_vp;
  Eigen::Vector4f q = c.view_proj * Eigen::Vector4f(static_cast<float>(x_m * 1e6), static_cast<float>(y_m * 1e6),
                                                    static_cast<float>(z_m * 1e6), 1.0f);
  const double nx = q.x() / q.w(), ny = q.y() / q.w();
  const double gx = vp[0] + (nx + 1) * 0.5 * vp[2], gy = vp[1] + (ny + 1) * 0.5 * vp[3];
  return {gx, impl_->opt.height - gy};
}

Renderer::Renderer(const RenderOptions& o) : impl_(std::make_unique<Impl>(o)) {}
Renderer::~Renderer() = default;
const cv::Mat& Renderer::draw(const Frame& f) { return impl_->draw(f); }
const RenderOptions& Renderer::options() const { return impl_->opt; }

}  // namespace myxo::render
