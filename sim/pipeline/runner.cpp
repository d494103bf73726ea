#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <system_error>

#include <nlohmann/json.hpp>

#include "myxo/analysis.hpp"
#include "myxo/force_law.hpp"
#include "myxo/h5md.hpp"
#include "myxo/init.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/units.hpp"

namespace myxo {

namespace {

TrajectoryMeta make_meta(const Scenario& s, const ModelParams& m, const Population& pop, const std::string& params_json) {
  TrajectoryMeta meta;
  meta.cells = pop.cells();
  meta.N = m.cell.N;
  meta.dims = pop.dim();
  meta.periodic = m.domain.periodic;
  if (meta.periodic) meta.box[0] = meta.box[1] = m.domain.side;
  if (meta.periodic && meta.dims == 3) meta.box[2] = m.domain.side;  // as Simulation::frame (docs/FORMAT.md)
  meta.width = m.cell.W;
  meta.scenario_text = s.resolved_toml;
  meta.parameters_json = params_json;
  return meta;
}

// A key's SI value as JSON (null when unset).
nlohmann::json key_json(const std::optional<KeyValue>& v) {
  if (!v) return nullptr;
  return std::visit([](const auto& x) { return nlohmann::json(x); }, *v);
}

nlohmann::json params_json(const ModelParams& m) {
  const CellParams& c = m.cell;
  nlohmann::json laws = nlohmann::json::object();  // every registered law: needed, and its keys' SI values
  for (const ForceLaw* law : force_laws()) {
    nlohmann::json keys = nlohmann::json::object();
    for (const Key<ModelParams>& k : law->keys()) keys[k.path] = key_json(k.get(m));
    laws[law->name()] = {{"needed", law->needed(m)}, {"keys", keys}};
  }
  return {
      {"units", "SI (m, s, N)"},
      {"cell", {{"L", c.L}, {"W", c.W}, {"N", c.N}, {"l0", c.l0()}, {"k_l", c.k_l}, {"k_a", c.k_a},
                {"k_c", c.k_c}, {"F_e", c.F_e}, {"v_b", c.v_b}, {"zeta_t", c.zeta_t()}, {"zeta_n", c.zeta_n()},
                {"engine", c.engine == EngineKind::Rear ? "rear" : "distributed"}}},
      {"reversal", {{"enabled", m.reversal.enabled}, {"mean", m.reversal.mean}, {"sd", m.reversal.sd}}},
      {"domain", {{"periodic", m.domain.periodic}, {"side", m.domain.side}}},
      {"rules", m.rules == Rules::Chapter3 ? "chapter3" : "chapter2"},
      {"contacts", {{"enabled", m.contacts}, {"bending_limiter", m.bending_limiter},
                    {"parallel", m.parallel_contacts == ParallelContacts::Interval ? "interval" : "thesis"}}},
      {"restriction", {{"enabled", m.restriction.enabled}, {"free_tip", m.restriction.free_tip},
                       {"drag_ratio", m.restriction.drag_ratio}, {"F_c", m.restriction.F_c},
                       {"alpha_c", m.restriction.alpha_c}}},
      {"solver", {{"integrator", m.solver.integrator}, {"atol", m.solver.atol}, {"max_step", m.max_step()},
                  {"initial_step", m.solver.initial_step}, {"min_step", m.solver.min_step},
                  {"jacobian", m.solver.jacobian}}},
      {"force_laws", laws},
  };
}

std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "request_stop must be async-signal-safe");

[[noreturn]] void cannot_write(const std::string& path, int err) {
  throw std::runtime_error(path + ": cannot write (" + std::error_code(err, std::generic_category()).message() + ")");
}

// `text` and a newline into path + ".tmp", every write and the close checked, then renamed over
// `path` (atomic: a reader never sees half a summary). On failure the temporary file is removed.
void write_text(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp", all = text + "\n";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) cannot_write(path, errno);
  for (size_t done = 0; done < all.size();) {
    const ssize_t w = ::write(fd, all.data() + done, all.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());
      cannot_write(path, err);
    }
    done += static_cast<size_t>(w);
  }
  if (::close(fd) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    cannot_write(path, err);
  }
}

}  // namespace

void request_stop(int signal) {
  int none = 0;
  g_stop.compare_exchange_strong(none, signal != 0 ? signal : -1);
}

int stop_requested() { return g_stop.load(); }

std::string summary_json(const Scenario& s, const ModelParams& m, const RunResult& r,
                         const std::vector<std::string>& force_terms, const std::string& status,
                         const std::string& error) {
  const double sim_min = (r.simulated - r.started) / 60.0;  // this invocation's, like wall_s
  nlohmann::json j = {
      {"myxo_version", "0.1.0"},
      {"status", status},
      {"scenario", {{"name", s.name}, {"description", s.description}, {"source", s.source}, {"seed", s.seed},
                    {"threads", s.threads}}},
      {"parameters", params_json(m)},
      {"force_terms", force_terms},
      {"counts", {{"accepted_steps", r.stats.accepted}, {"rejected_steps", r.stats.rejected},
                  {"rhs_evaluations", r.stats.rhs_evaluations}, {"explicit_steps", r.stats.explicit_steps},
                  {"reversals", r.stats.reversals},
                  {"frames", r.frames}}},
      {"timing", {{"simulated_s", r.simulated}, {"started_at_s", r.started}, {"wall_s", r.stats.wall_seconds},
                  {"wall_s_per_simulated_min", sim_min > 0 ? r.stats.wall_seconds / sim_min : 0.0},
                  {"resumed", r.resumed}}},
      {"integrator_advice", r.advice},
  };
  if (!error.empty()) j["error"] = error;
  return j.dump(2);
}

RunResult run_scenario(const Scenario& s, const RunOptions& opt) {
  const ModelParams& m = s.model;
  RunResult result;
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<TrajectoryWriter> writer;
  const double interval = s.output.frame_interval, duration = s.output.duration;
  const std::string pjson = params_json(m).dump();
  long next_frame = 0;
  int64_t step_base = 0;  // accepted steps before a resume

  // A write failed: close the trajectory (its flushed frames stay readable), say "error" in the
  // summary if the disk allows, and throw one line saying what was and was not written.
  auto write_failed = [&](const std::exception& e) {
    std::string msg = e.what();
    try {
      if (writer) writer->close();
    } catch (const std::exception&) {  // nothing more to flush; keep the first error
    }
    if (sim) {
      result.stats = sim->stats();
      result.simulated = sim->time();
    }
    if (!opt.summary.empty()) {
      try {
        write_text(opt.summary, summary_json(s, m, result, sim ? sim->force_terms() : std::vector<std::string>{},
                                             "error", msg));
        msg += "; " + opt.summary + (writer ? " now says \"error\" (written once the trajectory was closed)" : " says \"error\"");
      } catch (const std::exception& e2) {
        msg += "; " + opt.summary + " could not be written either (" + e2.what() + ")";
      }
    }
    throw std::runtime_error(msg);
  };
  auto stop = [&] { return opt.stop ? opt.stop() : stop_requested() != 0; };
  auto interrupt = [&] {
    result.interrupted = true;
    try {
      if (writer) writer->close();
      if (!opt.summary.empty())
        write_text(opt.summary, summary_json(s, m, result, sim->force_terms(), "interrupted"));
    } catch (const std::exception& e) {
      write_failed(e);
    }
    if (!opt.stop)
      throw RunInterrupted("interrupted by signal " + std::to_string(stop_requested()) +
                           (opt.trajectory.empty() ? std::string() : "; " + opt.trajectory + " holds every finished frame"));
  };

  if (!opt.stop && stop_requested() != 0)  // a sweep's next run after a signal: nothing to start
    throw RunInterrupted("interrupted by signal " + std::to_string(stop_requested()) + " before the run started");
  if (opt.resume && !opt.trajectory.empty() && std::filesystem::exists(opt.trajectory)) {
    ResumeState rs;
    Population pop;
    int ck_frame = 0;
    {
      const TrajectoryReader reader(opt.trajectory);
      if (!reader.has_checkpoint())
        throw ScenarioError(opt.trajectory + ": no checkpoint to resume from; run without --resume");
      if (reader.meta().scenario_text != s.resolved_toml)
        throw ScenarioError(opt.trajectory + ": was written by a different scenario (or other --set values); cannot "
                            "resume (nothing was written)");
      const Checkpoint ck = reader.checkpoint();
      ck_frame = reader.checkpoint_frame();
      pop = init::from_frame(reader.read(ck_frame));
      rs = {ck.time, ck.next_step_size, ck.rng_state, ck.t_last_reversal, ck.T_R};
      result.frames = ck_frame + 1;
      step_base = ck.step;
    }
    sim = std::make_unique<Simulation>(m, std::move(pop), s.seed, s.threads);
    sim->restore(rs);
    try {
      writer = std::make_unique<TrajectoryWriter>(
          TrajectoryWriter::append(opt.trajectory, rs.time, make_meta(s, m, sim->population(), pjson)));
    } catch (const std::exception& e) {
      write_failed(e);
    }
    next_frame = ck_frame + 1;
    result.resumed = true;
    result.started = result.simulated = rs.time;
  } else {
    sim = std::make_unique<Simulation>(m, initial_population(s, m), s.seed, s.threads);
    try {
      if (!opt.trajectory.empty())
        writer = std::make_unique<TrajectoryWriter>(opt.trajectory, make_meta(s, m, sim->population(), pjson));
    } catch (const std::exception& e) {
      write_failed(e);
    }
  }

  try {
    if (!opt.scenario_copy.empty()) write_text(opt.scenario_copy, s.resolved_toml);  // after the resume checks
  } catch (const std::exception& e) {
    write_failed(e);
  }
  const long last = static_cast<long>(std::floor(duration / interval + 1e-9));
  auto frame_time = [&](long k) { return k > last ? duration : k * interval; };
  const long total = last + (frame_time(last) < duration - 1e-9 ? 1 : 0);
  int64_t steps_at_frame = 0;
  // Cluster tracking only when a sink uses the ids.
  std::unique_ptr<analysis::ClusterTracker> tracker;
  analysis::ClusterOptions cluster_options;
  if (opt.needs.cluster) tracker = std::make_unique<analysis::ClusterTracker>();
  for (long k = next_frame; k <= total; ++k) {
    const double t = frame_time(k);
    try {
      if (!sim->advance_to(t, {}, stop)) {  // a signal: the partial interval is dropped
        interrupt();
        break;
      }
    } catch (const IntegrationError& e) {
      // Unstable: every finished frame is in the file already (flushed with its checkpoint);
      // close it, say "failed" in the summary with the message, and let the error go on.
      try {
        if (writer) writer->close();
      } catch (const std::exception&) {  // the frames are flushed already; keep the run's own error
      }
      result.stats = sim->stats();
      result.simulated = sim->time();
      result.advice = sim->integrator_advice();
      if (!opt.summary.empty()) write_text(opt.summary, summary_json(s, m, result, sim->force_terms(), "failed", e.what()));
      throw;
    }
    sim->sync_point();
    Frame f = sim->frame(opt.needs.velocity, opt.needs.segment_energy);
    if (tracker) f.cluster = tracker->next(f, cluster_options);
    result.stats = sim->stats();
    steps_at_frame = step_base + result.stats.accepted;
    try {
      if (writer) {
        ResumeState rs = sim->resume_state();
        const Checkpoint ck{rs.time, steps_at_frame, rs.next_step, rs.rng_state, std::move(rs.t_last_reversal),
                            std::move(rs.T_R)};
        writer->write(f, steps_at_frame, &ck);
      }
      ++result.frames;
      result.simulated = sim->time();
      if (!opt.summary.empty())
        write_text(opt.summary, summary_json(s, m, result, sim->force_terms(), k == total ? "complete" : "running"));
    } catch (const std::exception& e) {
      write_failed(e);
    }
    if (opt.on_frame) opt.on_frame(f, *sim);
    if (k < total && stop()) {
      interrupt();
      break;
    }
  }
  if (writer) writer->close();
  result.advice = sim->integrator_advice();
  return result;
}

}  // namespace myxo
