#pragma once
// A scenario: everything one run needs, read from a TOML file (user units) and
// converted to SI here (the one place user units become SI: the factors are the keys' units,
// myxo/keys.hpp). Bad input throws ScenarioError with a one-line message
// naming the file, the key and the allowed range.
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/params.hpp"

namespace myxo {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class InitKind {
  Straight,       // one straight cell, trailing particle offset (thesis 2.3)
  TwoRandom,      // two cells, random orientations, leading particles in an L x L square (2.3)
  Random,         // random positions and orientations, no overlaps
  AlignedRandom,  // all along +-x, random positions, no overlaps
  AlignedPacked,  // aligned and densely packed lattice (2.A, Fig 2.7)
  Spiral,         // one spirally arranged aggregate (5.3, docs/MODEL.md D32)
  H5md,           // a frame of an H5MD trajectory
  Csv,            // CSV of particle positions: cell, particle, x, y (um) + engine direction
  Dropped,        // 3D: random 3D orientations above the substratum (6.2, 6.3; model.dim = 3)
};

struct InitParams {
  InitKind kind = InitKind::Random;
  int cells = 1;
  double offset_fraction = 0.01;  // Straight: trailing particle offset as a fraction of W
  double square = 0.0;            // TwoRandom: side of the square for leading particles, m (0: L)
  double angle = 0.0;             // Straight: orientation of the cell axis, rad
  bool random_direction = false;  // Aligned*: true: each cell heads +x or -x at random; false: all +x
  std::string file;               // H5md / Csv: path, relative to the scenario file
  int frame = -1;                 // H5md: frame index (-1: last)
  double height = 0;              // Dropped: top of the slab the cells are placed in, m (0: automatic)
  double roughness = 0;           // model.dim = 3: 2D starts lie at W/2 + uniform [0, roughness), m
  double jitter = 0;              // every particle moved by uniform [-jitter, jitter] in x and y, m (D75)
};

struct OutputParams {
  double duration = 60.0;        // simulated time, s
  double frame_interval = 10.0;  // simulated time between frames, s
  double fps = 25.0;             // movie frames per second
  std::string colouring = "plain";  // plain | speed | strain | cluster | orientation
  double speed_max = 0;             // speed colouring: top of the colour bar, m/s; 0: 2 v_b
  int width = 1280, height = 720;   // movie size, pixels
  std::string title;                // optional title line
  std::string view = "top";         // top | perspective | front
  // Camera: the square of side camera_extent (m) around (camera_x, camera_y) (m) is fitted into
  // the view; NaN / 0: the domain's centre / the periodic box or the cells' bounding box.
  double camera_x = std::numeric_limits<double>::quiet_NaN();
  double camera_y = std::numeric_limits<double>::quiet_NaN();
  double camera_extent = 0;
  double camera_elevation = 35 * M_PI / 180;  // perspective: the view's angle above the substrate, rad
};

struct Scenario {
  std::string name;         // file stem, e.g. "movie-2.6"
  std::string description;  // one line, shown by `myxo list`
  std::string source;       // path of the file it was read from ("" for built-in)
  ModelParams model;  // SI, ready to run (cell.bending already converted to k^a by its law)
  InitParams init;
  OutputParams output;
  uint64_t seed = 1;
  int threads = 0;  // 0: all cores
  // The scenario's TOML table after all overrides (init.file made absolute),
  // serialised: exactly what was run. Parsing it again gives this Scenario.
  std::string resolved_toml;
};

// Parses a scenario file. Throws ScenarioError.
Scenario load_scenario(const std::string& path);
// Parses TOML text (for tests); `origin` is used in error messages.
Scenario parse_scenario(const std::string& toml_text, const std::string& origin);
// Applies "section.key=value" overrides (the CLI's --set), in user units,
// with the same validation as the file. Throws ScenarioError.
// An override of cell.bending / cell.k_angular (domain.side / domain.density)
// replaces the other key of the pair.
void apply_override(Scenario& s, const std::string& assignment);
// Applies several overrides at once, validating only the end result (so
// "init.kind=csv" and "init.file=x.csv" may be given together).
void apply_overrides(Scenario& s, const std::vector<std::string>& assignments);
// Re-validates the cross-key constraints (after overrides).
void validate(const Scenario& s);
// The directory holding the shipped scenarios (set at build time, overridable
// by the MYXO_SCENARIOS environment variable).
std::string scenarios_dir();
// Every key the scenario schema knows, dotted ("cell.speed"), in schema order: the core's, then
// each registered force law's.
std::vector<std::string> scenario_keys();
// The user unit of a key as the schema states it ("um", "pN", "degrees"; "" for a key without a
// unit or an unknown key).
std::string scenario_key_unit(const std::string& key);
// The key tables of docs/SCENARIOS.md (Markdown, one table per section), from the schema.
std::string scenario_keys_markdown();

}  // namespace myxo
