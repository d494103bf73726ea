#include <stdexcept>

#include "myxo/render.hpp"

namespace myxo::render {

Colouring parse_colouring(const std::string& s) {
  if (s == "plain") return Colouring::Plain;
  if (s == "speed") return Colouring::Speed;
  if (s == "strain") return Colouring::Strain;
  if (s == "cluster") return Colouring::Cluster;
  if (s == "orientation") return Colouring::Orientation;
  throw std::invalid_argument("unknown colouring '" + s + "' (allowed: plain, speed, strain, cluster, orientation)");
}

View parse_view(const std::string& s) {
  if (s == "top") return View::Top;
  if (s == "perspective") return View::Perspective;
  if (s == "front") return View::Front;
  throw std::invalid_argument("unknown view '" + s + "' (allowed: top, perspective, front)");
}

std::string to_string(Colouring c) {
  switch (c) {
    case Colouring::Plain: return "plain";
    case Colouring::Speed: return "speed";
    case Colouring::Strain: return "strain";
    case Colouring::Cluster: return "cluster";
    case Colouring::Orientation: return "orientation";
  }
  return "?";
}

std::string to_string(View v) {
  switch (v) {
    case View::Top: return "top";
    case View::Perspective: return "perspective";
    case View::Front: return "front";
  }
  return "?";
}

Needs needs(Colouring c) {
  Needs n;
  n.velocity = c == Colouring::Speed;
  n.cluster = c == Colouring::Cluster;
  n.segment_energy = c == Colouring::Strain;
  return n;
}

}  // namespace myxo::render
