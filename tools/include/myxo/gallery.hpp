#pragma once
// `myxo gallery DIR`: one static page DIR/index.html (HTML + inline CSS and script, no server, no
// external resources; opens from file://) showing every movie `myxo produce` made in DIR, grouped
// by chapter, and every shipped movie not made yet with its estimated cost. docs/GALLERY.md.
#include <string>
#include <vector>

namespace myxo {

// One movie on the page.
struct GalleryEntry {
  std::string name, title, section, figure;  // title: the scenario's description
  int chapter = 0;
  bool produced = false;                     // DIR/<name>/movie.mp4 exists
  std::string status;                        // from produce.json ("not produced" when absent)
  std::string plot, plot_measure;            // analysis PNG (relative to DIR) and what it shows
  std::vector<std::pair<std::string, std::string>> changed;  // key -> "value (default d)"
  double simulated_min = 0, duration_min = 0, wall_s = 0, estimate_s = 0;
  long steps = 0;
  std::string integrator;
  double atol_m = 0;
};

// The entries of DIR: the produced rows of DIR/produce.json, then every shipped movie-* not
// among them (estimate from the size model, scaled by the folder's measured runs when it has any).
std::vector<GalleryEntry> gallery_entries(const std::string& dir);

// HTML-escapes & < > " '.
std::string html_escape(const std::string& s);

// The page's text (gallery_html.cpp).
std::string gallery_html(const std::vector<GalleryEntry>& entries);

// Writes DIR/index.html; returns the number of produced movies on it. Throws std::invalid_argument
// naming DIR when it is not a folder.
int write_gallery(const std::string& dir);

}  // namespace myxo
