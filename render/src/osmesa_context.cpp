#include "osmesa_context.hpp"

#include <GL/osmesa.h>

#include <stdexcept>
#include <string>

namespace myxo::render::detail {

OsmesaContext::OsmesaContext(int width, int height)
    : buffer_(static_cast<size_t>(width) * static_cast<size_t>(height) * 4), w_(width), h_(height) {
  if (width <= 0 || height <= 0)
    throw std::runtime_error("render: image size must be positive, got " + std::to_string(width) +
                             "x" + std::to_string(height));
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx_) throw std::runtime_error("render: OSMesaCreateContextAttribs (GL 3.3 core) failed");
  make_current();
  OSMesaPixelStore(OSMESA_Y_UP, 0);
}

OsmesaContext::~OsmesaContext() {
  if (ctx_) OSMesaDestroyContext(ctx_);
}

void OsmesaContext::make_current() {
  if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, w_, h_))
    throw std::runtime_error("render: OSMesaMakeCurrent failed");
}

}  // namespace myxo::render::detail
