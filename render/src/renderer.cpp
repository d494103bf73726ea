#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "camera.hpp"
#include "capsule_geometry.hpp"
#include "capsule_raster.hpp"
#include "cell_buffers.hpp"
#include "colour_bar.hpp"
#include "colour_maps.hpp"
#include "myxo/render.hpp"
#include "osmesa_context.hpp"
#include "scene.hpp"
#include "text_overlay.hpp"
#include "tile_pass.hpp"
#include "floor_pass.hpp"
#include "myxo/units.hpp"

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
  TilePass tiles;
  TileBins bins;
  FloorPass floor_pass;
  GLuint fbo = 0, colour_rb = 0;  // MSAA target (samples > 1 only)
  std::vector<float> points;
  std::vector<Chunk> chunks;
  int samples = 1;
  int threads = 1;
  cv::Mat out;
  SceneData scene;
  Camera last_cam;
  float last_vp[4] = {0, 0, 1, 1};

  explicit Impl(const RenderOptions& o) : opt(o), ctx(o.width, o.height) {
    cells.create();
    tiles.create();
    threads = opt.threads > 0 ? opt.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    floor_pass.create();
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    // The top view's tile pass antialiases in its shader and draws one quad: extra samples would only add a blit.
    samples = opt.view == View::Top ? 1 : std::clamp(opt.samples, 1, std::min(4, static_cast<int>(max_samples)));
    if (samples > 1) {  // single-sampled frames go straight to the OSMesa buffer: no blit
      glGenRenderbuffers(1, &colour_rb);
      glBindRenderbuffer(GL_RENDERBUFFER, colour_rb);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, o.width, o.height);
      glGenFramebuffers(1, &fbo);
      glBindFramebuffer(GL_FRAMEBUFFER, fbo);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_rb);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("render: framebuffer with " + std::to_string(samples) + " samples is incomplete");
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    check_gl("renderer setup");
  }
  ~Impl() {
    ctx.make_current();
    cells.destroy();
    tiles.destroy();
    floor_pass.destroy();
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (colour_rb) glDeleteRenderbuffers(1, &colour_rb);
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

  struct TitleFit {
    int font_in = -1;  // the layout font it was fitted for
    std::string shown;
    int font = 0, width = 0;
  } title_fit;

  void fit_title(int layout_font, int room) {
    std::string title = opt.title;
    int font = layout_font, w = text.size(title, font).width;
    if (w > room) {
      font = std::max(layout_font * 2 / 3, layout_font * room / std::max(w, 1));
      w = text.size(title, font).width;
    }
    std::string shown = title;
    while (w > room && !title.empty()) {
      while (!title.empty() && (static_cast<unsigned char>(title.back()) & 0xC0) == 0x80) title.pop_back();
      if (!title.empty()) title.pop_back();  // the lead byte of the last UTF-8 code point
      shown = title + "…";
      w = text.size(shown, font).width;
    }
    title_fit = {layout_font, shown, font, w};
  }

  void furniture(const Frame& f, const Layout& L, const Camera& cam, const Scale& scale) {
    BarStyle st{L.font, {40, 40, 40}};
    const int baseline_top = L.top - L.font * 5 / 8;
    const long minutes = std::lround(std::floor(units::to_min(f.time) + 1e-9));
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%ld:%02ld h", minutes < 0 ? "-" : "", std::labs(minutes) / 60,
                  std::labs(minutes) % 60);
    text.put(out, buf, {L.plot.x, baseline_top}, L.font, st.ink);
    if (!opt.title.empty()) {  // right of the time stamp; a long title shrinks, then is cut with an ellipsis
      const int x0 = L.plot.x + 6 * L.font, room = opt.width - x0 - L.font / 2;
      if (title_fit.font_in != L.font) fit_title(L.font, room);  // once per renderer: the layout is fixed
      text.put(out, title_fit.shown, {std::max(x0, (opt.width - title_fit.width) / 2), baseline_top}, title_fit.font,
               st.ink);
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
    if (opt.view == View::Top) cam = make_top(scene.view, L.plot.width, L.plot.height);
    else if (opt.view == View::Perspective)
      cam = make_perspective(scene.view, 2 * R, L.plot.width, L.plot.height, opt.camera_elevation_rad);
    else cam = make_front(scene.view, 2 * R, L.plot.width, L.plot.height);
    if (opt.view != View::Top) sort_back_to_front(scene, cam, opt.view == View::Front);
    last_cam = cam;
    std::copy(vp, vp + 4, last_vp);

    CapsuleParams cp;
    cp.camera = &cam;
    std::copy(vp, vp + 4, cp.viewport);
    cp.N = f.N;
    cp.radius = static_cast<float>(R);
    cp.shaded = opt.view != View::Top;
    cp.shadows = opt.view == View::Perspective;
    if (!scene.heights.empty()) cp.heights = &scene.heights;
    if (f.periodic) {
      cp.clip[2] = static_cast<float>(scene.bounds.x1);
      cp.clip[3] = static_cast<float>(scene.bounds.y1);
      cp.clip_mode = opt.view == View::Front ? 2 : opt.view == View::Perspective ? 1 : 0;  // top: scissor
    }
    project_cells(scene.positions, scene.instances, cp, points, chunks);
    if (opt.view == View::Top) cells.upload(points, scene.colours);  // 3D: composited on the CPU

    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, W, H);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(kPaperGL[0], kPaperGL[1], kPaperGL[2], 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glViewport(static_cast<GLint>(vp[0]), static_cast<GLint>(vp[1]), L.plot.width, L.plot.height);
    glEnable(GL_BLEND);
    glEnable(GL_SCISSOR_TEST);
    glScissor(static_cast<GLint>(vp[0]), static_cast<GLint>(vp[1]), L.plot.width, L.plot.height);
    auto scissor = [&](double x0, double y0, double x1, double y1) {  // GL window px, within the plot
      const double px0 = std::max<double>(x0, vp[0]), py0 = std::max<double>(y0, vp[1]);
      const double px1 = std::min<double>(x1, vp[0] + vp[2]), py1 = std::min<double>(y1, vp[1] + vp[3]);
      glScissor(static_cast<GLint>(std::lround(px0)), static_cast<GLint>(std::lround(py0)),
                static_cast<GLsizei>(std::max(0L, std::lround(px1 - px0))),
                static_cast<GLsizei>(std::max(0L, std::lround(py1 - py0))));
    };
    if (opt.view == View::Top) {
      const Bounds& box = f.periodic ? scene.bounds : cam.visible;
      scissor(vp[0] + (box.x0 - cam.visible.x0) / cam.um_per_px, vp[1] + (box.y0 - cam.visible.y0) / cam.um_per_px,
              vp[0] + (box.x1 - cam.visible.x0) / cam.um_per_px, vp[1] + (box.y1 - cam.visible.y0) / cam.um_per_px);
      // White single cells (cluster colouring) need a tinted domain to show.
      if (opt.colouring == Colouring::Cluster) glClearColor(0.87f, 0.88f, 0.90f, 1);
      else glClearColor(kBoxGL[0], kBoxGL[1], kBoxGL[2], 1);
      glClear(GL_COLOR_BUFFER_BIT);
      bin_segments(points, chunks, f.N, vp, bins);
      tiles.draw(cells, bins, f.N);  // still scissored to the box: cells split at the edges
    } else if (opt.view == View::Perspective) {
      const double m = 0.08 * std::max(scene.bounds.w(), scene.bounds.h());
      Bounds floor{scene.bounds.x0 - m, scene.bounds.x1 + m, scene.bounds.y0 - m, scene.bounds.y1 + m};
      float box[4] = {0, 0, 0, 0};
      if (f.periodic) std::copy(cp.clip, cp.clip + 4, box);
      floor_pass.draw(cam, floor, box);
    } else {  // front: substrate as a band below z = 0
      Eigen::Vector4f z0 = cam.view_proj * Eigen::Vector4f(static_cast<float>(scene.bounds.cx()),
                                                           static_cast<float>(scene.bounds.cy()), 0, 1);
      const double y0 = vp[1] + (z0.y() / z0.w() + 1) * 0.5 * vp[3];
      scissor(vp[0], vp[1], vp[0] + vp[2], y0);
      glClearColor(0.84f, 0.84f, 0.83f, 1);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    glDisable(GL_SCISSOR_TEST);
    if (fbo) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
      glBlitFramebuffer(0, 0, W, H, 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    glFinish();
    check_gl("draw");
    if (opt.view != View::Top)  // cells over the substrate, in the OSMesa buffer (after the MSAA resolve)
      composite_capsules(points, chunks, scene.colours, cp, ctx.rgba(), W, H, threads);
    cv::Mat rgba(H, W, CV_8UC4, ctx.rgba());
    cv::cvtColor(rgba, out, cv::COLOR_RGBA2BGR);
    if (opt.furniture) furniture(f, L, cam, scene.scale);
    return out;
  }
};

cv::Point2d Renderer::world_to_pixel(double x_m, double y_m, double z_m) const {
  const auto& c = impl_->last_cam;
  const float* vp = impl_->last_vp;
  Eigen::Vector4f q = c.view_proj * Eigen::Vector4f(static_cast<float>(units::to_um(x_m)), static_cast<float>(units::to_um(y_m)),
                                                    static_cast<float>(units::to_um(z_m)), 1.0f);
  const double nx = q.x() / q.w(), ny = q.y() / q.w();
  const double gx = vp[0] + (nx + 1) * 0.5 * vp[2], gy = vp[1] + (ny + 1) * 0.5 * vp[3];
  return {gx, impl_->opt.height - gy};
}

Renderer::Renderer(const RenderOptions& o) : impl_(std::make_unique<Impl>(o)) {}
Renderer::~Renderer() = default;
const cv::Mat& Renderer::draw(const Frame& f) { return impl_->draw(f); }
const RenderOptions& Renderer::options() const { return impl_->opt; }

}  // namespace myxo::render
