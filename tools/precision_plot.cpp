// The work-precision plot (myxo/precision.hpp, docs/NUMERICS.md): 2x2 panels via gnuplot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "myxo/output.hpp"
#include "myxo/precision.hpp"
#include "precision_internal.hpp"

namespace myxo {

using precision_detail::kNaN;
using precision_detail::num;

void plot_precision(const PrecisionReport& r, const std::string& png_path) {
  // Data: one gnuplot index block per integrator, in the order of first appearance.
  std::vector<std::string> integrators;
  for (const PrecisionRow& w : r.rows)
    if (!w.reference && std::find(integrators.begin(), integrators.end(), w.integrator) == integrators.end())
      integrators.push_back(w.integrator);
  const PrecisionRow& ref = r.reference();
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  // Which panels have anything to draw on a log scale.
  bool has[4] = {false, false, false, false};
  bool norev = false;  // some cells reversed before the horizon: show the error without them too
  std::ostringstream dat;
  dat << "# wall_s pos_err_max_um speed_err_below speed_err_above C_err_below C_err_above power_rel "
         "power_quad_rel atol_m pos_err_rms_um speed_err C_err pos_err_max_norev_um\n";
  for (const std::string& integ : integrators) {
    dat << "# " << integ << "\n";
    std::vector<const PrecisionRow*> rows;
    for (const PrecisionRow& w : r.rows)
      if (!w.reference && w.integrator == integ && w.failed < w.seeds) rows.push_back(&w);
    std::sort(rows.begin(), rows.end(), [](auto* a, auto* b) { return a->atol > b->atol; });
    for (const PrecisionRow* w : rows) {
      if (!positive(w->wall_s)) continue;
      has[0] |= positive(w->pos_err_max_um);
      has[1] |= positive(w->speed_err);
      has[2] |= positive(w->alignment_err);
      has[3] |= positive(w->power_rel);
      auto split = [&](double e, int below, bool want_below) {
        return num(below == (want_below ? 1 : 0) || (!want_below && below < 0) ? e : kNaN);
      };
      dat << num(w->wall_s) << " " << num(w->pos_err_max_um) << " " << split(w->speed_err, w->speed_below, true) << " "
          << split(w->speed_err, w->speed_below, false) << " " << split(w->alignment_err, w->alignment_below, true)
          << " " << split(w->alignment_err, w->alignment_below, false) << " " << num(w->power_rel) << " "
          << num(w->power_quad_rel) << " " << num(w->atol) << " " << num(w->pos_err_rms_um) << " "
          << num(w->speed_err) << " " << num(w->alignment_err) << " " << num(w->pos_err_max_norev_um) << "\n";
      norev |= positive(w->pos_err_max_norev_um) && w->pos_err_max_norev_um < w->pos_err_max_um;
    }
    if (rows.empty()) dat << "nan nan nan nan nan nan nan nan nan nan nan nan nan\n";  // keep the index numbering
    dat << "\n\n";
  }
  const std::string dat_path = png_path + ".dat";
  output::write_file_atomic(dat_path, dat.str());
  const std::string D = output::gnuplot_quote(dat_path);
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  std::ostringstream g;
  char head[512];
  std::snprintf(head, sizeof head, "%s: %d cell%s, %.4g s simulated, %zu seed%s%s; reference %s at atol %.3g m",
                r.scenario.c_str(), r.cells, r.cells == 1 ? "" : "s", r.duration, r.seeds.size(), r.seeds.size() == 1 ? "" : "s",
                r.deterministic ? " (the scene does not depend on the seed)" : "", ref.integrator.c_str(), ref.atol);
  g << "set terminal pngcairo size 1400,1000 font \"DejaVu Sans,10\"\n"
    << "set output " << output::gnuplot_quote(png_path) << "\n"
    << "set multiplot layout 2,2 title " << output::gnuplot_quote(head) << "\n"
    << "set logscale xy\nset grid\nset format x \"10^{%L}\"\nset format y \"10^{%L}\"\n"
    << "set xlabel \"wall time per run (s)\"\nset key below maxrows 3\n";
  auto curves = [&](int ycol, const std::string& what, int pt) {
    std::ostringstream c;
    for (size_t i = 0; i < integrators.size(); ++i)
      c << (i ? ", \\\n     " : "") << D << " index " << i << " using 1:" << ycol << " with linespoints lw 2 pt " << pt
        << " ps 1.5 lc rgb \"" << colours[i % 5] << "\" title " << output::gnuplot_quote(integrators[i] + what);
    return c.str();
  };
  auto labels = [&](int ycol) {  // atol next to each point of the first column
    std::ostringstream c;
    for (size_t i = 0; i < integrators.size(); ++i)
      c << ", \\\n     " << D << " index " << i << " using 1:" << ycol
        << ":(sprintf(\"%.1e\", $9)) with labels offset char 0,1 font \",8\" tc rgb \"" << colours[i % 5]
        << "\" notitle";
    return c.str();
  };
  auto empty_panel = [&](const std::string& why) {
    g << "unset logscale xy\nset xrange [0:1]\nset yrange [0:1]\nunset tics\nset label 1 "
      << output::gnuplot_quote(why)
      << " at graph 0.5, 0.5 center\nplot -1 notitle\nunset label 1\nset tics\nset autoscale xy\nset logscale xy\n";
  };
  // (a)
  g << "set title " << output::gnuplot_quote("(a) positions at t = " + num(r.horizon, 4) + " s vs the reference, same seed") << "\n"
    << "set ylabel \"max error over particles (um)\"\n";
  if (has[0]) {
    g << "plot " << curves(2, norev ? ": all cells" : "", 7) << labels(2);
    if (norev)
      for (size_t i = 0; i < integrators.size(); ++i)
        g << ", \\\n     " << D << " index " << i << " using 1:13 with linespoints dt 2 lw 1.5 pt 6 ps 1.2 lc rgb \""
          << colours[i % 5] << "\" title "
          << output::gnuplot_quote(integrators[i] + ": cells that reversed in neither run (reversal timing left out)");
    g << "\n";
  }
  else
    empty_panel("no position error to show");
  // (b) with the seed spread
  auto observable = [&](int k, const char* title, const char* ylabel, int col_below, int col_all, double ci) {
    g << "set title " << output::gnuplot_quote(title) << "\nset ylabel " << output::gnuplot_quote(ylabel) << "\n";
    if (!has[k]) {
      empty_panel(k == 2 && r.cells < 2 ? "C needs at least two cells" : "no error to show");
      return;
    }
    std::ostringstream p;
    for (size_t i = 0; i < integrators.size(); ++i) {
      const std::string c = colours[i % 5];
      // the line through all points, filled symbols below the spread, open ones above
      p << (i ? ", \\\n     " : "") << D << " index " << i << " using 1:" << col_all << " with lines lw 2 lc rgb \"" << c << "\" title "
        << output::gnuplot_quote(integrators[i]) << ", \\\n     " << D << " index " << i << " using 1:" << col_below
        << " with points pt 7 ps 1.5 lc rgb \"" << c << "\" notitle, \\\n     " << D << " index " << i << " using 1:"
        << col_below + 1 << " with points pt 6 ps 1.5 lc rgb \"" << c << "\" notitle";
    }
    if (std::isfinite(ci) && ci > 0) {  // the constant sets the y range and the key, the arrow spans the panel
      g << "set arrow 3 from graph 0, first " << num(ci) << " to graph 1, first " << num(ci)
        << " nohead dt 2 lw 2 lc rgb \"black\"\n";
      p << ", \\\n     " << num(ci) << " with lines dt 2 lw 2 lc rgb \"black\" title "
        << output::gnuplot_quote("95% seed spread of the reference mean (filled: error below it)");
    } else
      g << "set label 2 " << output::gnuplot_quote(r.deterministic ? "deterministic scene: no seed-to-seed spread"
                                                                      : "spread undefined (one seed)")
        << " at graph 0.02, 0.95\n";
    g << "plot " << p.str() << labels(col_below) << "\nunset label 2\nunset arrow 3\n";
  };
  observable(1, "(b) time-mean speed / v_b over the run: |mean - reference mean|", "error (units of v_b)", 3, 11,
             ref.speed.ci95);
  observable(2, "(b) time-mean alignment C over the run: |mean - reference mean|", "error in C", 5, 12,
             ref.alignment.ci95);
  // (c)
  g << "set title \"(c) power balance |R| / integral P_{diss} (no reference needed)\"\n"
    << "set ylabel \"relative residual\"\n";
  if (has[3]) {
    g << "plot " << curves(7, "", 7) << labels(7);
    for (size_t i = 0; i < integrators.size(); ++i)
      g << ", \\\n     " << D << " index " << i << " using 1:8 with linespoints dt 3 lw 1 pt 6 lc rgb \""
        << colours[i % 5] << "\" title " << output::gnuplot_quote(integrators[i] + ": |cubic - trapezoid| (quadrature)");
    if (positive(ref.power_rel) && positive(ref.wall_s))
      g << ", \\\n     '-' using 1:2 with points pt 3 ps 2 lc rgb \"black\" title "
        << output::gnuplot_quote("reference " + ref.integrator + " " + num(ref.atol, 3)) << "\n"
        << num(ref.wall_s) << " " << num(ref.power_rel) << "\ne";
    g << "\n";
  } else {
    empty_panel("no residual to show");
  }
  g << "unset multiplot\n";
  output::run_gnuplot(g.str(), png_path);
}

}  // namespace myxo
