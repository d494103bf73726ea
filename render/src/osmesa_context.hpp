#pragma once
// One OSMesa (llvmpipe) GL 4.5 core context rendering into a top-down RGBA buffer.
#include <vector>

struct osmesa_context;

namespace myxo::render::detail {

class OsmesaContext {
 public:
  OsmesaContext(int width, int height);  // throws std::runtime_error
  ~OsmesaContext();
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;
  void make_current();
  unsigned char* rgba() { return buffer_.data(); }  // row 0 = top of image
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  osmesa_context* ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
  int w_, h_;
};

}  // namespace myxo::render::detail
