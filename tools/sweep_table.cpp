// Sweep outputs: table.csv's text and the plot of the final alignment against the first axis
// (myxo/sweep.hpp, docs/SWEEP.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "myxo/output.hpp"
#include "sweep_internal.hpp"

namespace myxo::sweep_detail {

namespace fs = std::filesystem;
using output::gnuplot_quote;

namespace {

std::string num(double v) { return output::number(v, 10); }

bool numeric(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(v);
}

}  // namespace

std::string table_text(const SweepSpec& spec, const std::vector<Job>& jobs) {
  std::string t = sweep_table_header(spec) + "\n";
  for (const Job& j : jobs) {
    const SweepRow& r = j.row;
    t += output::csv_field(fs::path(r.dir).filename().string());
    for (const auto& [k, v] : spec.axes) t += "," + output::csv_field(r.params.at(k));
    t += "," + std::to_string(r.seed) + "," + num(r.final_alignment) + "," + num(r.mean_alignment) + "," +
         num(r.mean_speed_over_vb) + "," + num(r.mean_max_cluster_size) + "," + num(r.s_lead * 1e6) + "," +
         num(r.s_trail * 1e6) + "," + num(r.flailing_ratio) + "," + num(r.wall_s) + "," +
         (r.skipped ? "true" : "false") + "," + output::csv_field(r.status) + "\n";
  }
  return t;
}

void plot_sweep(const SweepSpec& spec, const std::vector<Job>& jobs, const fs::path& out_dir) {
  if (spec.axes.empty()) return;
  const std::string& axis = spec.axes[0].first;
  std::vector<double> xs;
  for (const std::string& v : spec.axes[0].second) {
    double x;
    if (!numeric(display_text(v), x)) return;  // not numeric: no plot
    xs.push_back(x);
  }
  const bool flailing = spec.plot == "flailing_ratio";
  auto measure = [&](const SweepRow& r) { return flailing ? r.flailing_ratio : r.final_alignment; };
  // Series: one per combination of the other axes, in spec order.
  std::vector<std::string> labels;
  std::map<std::string, std::map<double, std::vector<double>>> data;  // label -> x -> final alignments
  for (const Job& j : jobs) {
    std::string label;
    for (size_t a = 1; a < spec.axes.size(); ++a)
      label += (label.empty() ? "" : ", ") + spec.axes[a].first + " = " + j.row.params.at(spec.axes[a].first);
    if (label.empty()) label = flailing ? "s_t / s_l" : "final alignment";
    if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    double x;
    if (j.row.status == "complete" && std::isfinite(measure(j.row)) && numeric(j.row.params.at(axis), x))
      data[label][x].push_back(measure(j.row));
  }
  if (data.empty()) return;  // no finished run: nothing to draw
  const std::string stem = axis;  // e.g. cell.bending
  std::ostringstream dat;
  dat << "# " << axis << " " << spec.plot << "_mean " << spec.plot << "_min " << spec.plot << "_max seeds\n";
  for (size_t i = 0; i < labels.size(); ++i) {
    dat << "# " << labels[i] << "\n";
    for (const auto& [x, v] : data[labels[i]]) {
      double sum = 0;
      for (double y : v) sum += y;
      dat << num(x) << " " << num(sum / v.size()) << " " << num(*std::min_element(v.begin(), v.end())) << " "
          << num(*std::max_element(v.begin(), v.end())) << " " << v.size() << "\n";
    }
    if (data[labels[i]].empty()) dat << "nan nan nan nan 0\n";  // keep the index numbering
    dat << "\n\n";
  }
  const fs::path dat_path = out_dir / (stem + ".dat"), png = out_dir / (stem + ".png");
  output::write_file_atomic(dat_path.string(), dat.str());
  if (!output::gnuplot_available()) {
    std::fprintf(stderr, "myxo sweep: note: gnuplot not found on PATH; %s not drawn (data in %s)\n",
                 png.string().c_str(), dat_path.string().c_str());
    return;
  }
  const double lo = *std::min_element(xs.begin(), xs.end()), hi = *std::max_element(xs.begin(), xs.end());
  const std::string unit = unit_of(axis);
  std::ostringstream g;
  g << "set terminal png size 900,600 noenhanced\n"
    << "set output " << gnuplot_quote(png.string()) << "\n"
    << "set xlabel " << gnuplot_quote(axis + (unit.empty() ? "" : " (" + unit + ")")) << "\n"
    << "set ylabel "
    << gnuplot_quote(flailing ? "s_t / s_l, trailing over leading path length (mean over seeds, min/max bars)"
                              : "final alignment C (mean over seeds, min/max bars)")
    << "\n" << (flailing ? "set logscale y\nset yrange [0.9:*]\n" : "set yrange [-1:1]\n")
    << "set key outside bottom center horizontal\nset grid\n"
    << "set offsets graph 0.05, graph 0.05, 0, 0\n";
  if (lo > 0 && hi / lo >= 10) g << "set logscale x\nset format x \"%.1e\"\n";
  g << "plot ";
  for (size_t i = 0; i < labels.size(); ++i)
    g << (i ? ", \\\n     " : "") << gnuplot_quote(dat_path.string()) << " index " << i
      << " using 1:2:3:4 with yerrorlines pointtype 7 title " << gnuplot_quote(labels[i]);
  if (flailing) g << ", \\\n     1.05 with lines dashtype 2 linecolor rgb \"gray\" title \"s_t / s_l = 1.05 (thesis B_f criterion)\"";
  g << "\n";
  try {
    output::run_gnuplot(g.str(), png.string());  // the script in <stem>.png.gp, messages in <stem>.png.log
  } catch (const std::exception& e) {
    std::fprintf(stderr, "myxo sweep: note: %s\n", e.what());
  }
}

}  // namespace myxo::sweep_detail
