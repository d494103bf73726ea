#pragma once
// Off-screen renderer for myxo frames (OSMesa/llvmpipe + OpenCV).
// Knows frames, not forces. All inputs SI (m, s, m/s, J); labels in um, min.
// Output images are BGR 8-bit, top row first.
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "myxo/frame.hpp"

namespace myxo::render {

enum class Colouring { Plain, Speed, Strain, Cluster, Orientation };
enum class View { Top, Perspective, Front };

// "plain","speed","strain","cluster","orientation"; throws std::invalid_argument
// listing the allowed values.
Colouring parse_colouring(const std::string&);
// "top","perspective","front"; throws std::invalid_argument.
View parse_view(const std::string&);
std::string to_string(Colouring);
std::string to_string(View);

struct RenderOptions {
  int width = 1280, height = 720;
  Colouring colouring = Colouring::Plain;
  View view = View::Top;
  int samples = 1;                 // MSAA samples (1 = none; capped at 4); perspective and front only.
                                   // Every edge is antialiased without them (docs/RENDER.md)
  std::string title;               // optional title line
  double speed_max_um_min = 8.0;   // colour bar range for speed (0..max)
  double strain_min_J = 0;         // strain colour range; 0,0 = from each frame
  double strain_max_J = 0;
  bool furniture = true;           // time stamp, scale bar, colour bar, title
  double extent_m = 0;             // open domain: fixed view side (0 = fit)
  // Camera override: the square of side camera_extent_m around (camera_x_m, camera_y_m) is fitted
  // into the view (0 / NaN: the domain and its centre); perspective elevation above the substrate.
  double camera_x_m = std::numeric_limits<double>::quiet_NaN();
  double camera_y_m = std::numeric_limits<double>::quiet_NaN();
  double camera_extent_m = 0;
  double camera_elevation_rad = 35 * M_PI / 180;
  int threads = 0;                 // CPU threads compositing the perspective and front views' cells
                                   // (0 = all cores); the image does not depend on it
};

// Which optional Frame fields a colouring needs.
struct Needs {
  bool velocity = false, cluster = false, segment_energy = false;
};
Needs needs(Colouring);

class Renderer {  // owns an OSMesa context; not copyable
 public:
  explicit Renderer(const RenderOptions&);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  // Throws std::invalid_argument if the frame is malformed or lacks a field
  // the colouring needs. The returned image stays valid until the next draw.
  const cv::Mat& draw(const Frame&);
  const RenderOptions& options() const;
  // Image pixel (x right, y down; pixel centres at .5) where world point
  // (x, y) m at height z m lands in the last drawn frame (any view).
  cv::Point2d world_to_pixel(double x_m, double y_m, double z_m = 0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class VideoWriter {  // picks the container by the file name
 public:
  // ".mp4": H.264 ('avc1', yuv420p, needs even width/height); ".avi": MJPEG;
  // a path containing '%' (e.g. out/frame_%05d.png) or ending in '/': PNG
  // sequence (frame_%05d.png inside that directory). Throws std::runtime_error.
  VideoWriter(const std::string& path, double fps, cv::Size size);
  void write(const cv::Mat& bgr);  // must be CV_8UC3 of the given size
  void close();                    // also in destructor; playable after close
  int frames() const { return frames_; }
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int frames_ = 0;
};

void write_png(const std::string& path, const cv::Mat& bgr);

}  // namespace myxo::render
