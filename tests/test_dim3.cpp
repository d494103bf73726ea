// The 3D model's core (thesis 6.2, docs/MODEL.md D27): one code path for D = 2 and D = 3.
// A 3D cell on a plane moves as the 2D one; the 3D angular spring is the gradient of its energy;
// the 3D drag, contacts, trajectory files and both integrators.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "myxo/analysis.hpp"
#include "myxo/anisotropic_drag.hpp"
#include "myxo/forces.hpp"
#include "myxo/h5md.hpp"
#include "myxo/init.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/rng.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::open_plane;

namespace {
constexpr double um = 1e-6;

// The population with a z column of the given heights (one per particle, or z0 for all).
Population lift(const Population& p2, double z0, Rng* jitter = nullptr, double dz = 0) {
  Population p3 = p2;
  p3.r.resize(p2.r.rows(), 3);
  for (Eigen::Index i = 0; i < p2.r.rows(); ++i) {
    p3.r(i, 0) = p2.r(i, 0);
    p3.r(i, 1) = p2.r(i, 1);
    p3.r(i, 2) = z0 + (jitter ? jitter->uniform(-dz, dz) : 0.0);
  }
  return p3;
}

double bend_energy(const AngularSpring& as, const Population& pop, const Positions& r) {
  BodyAxes ax;
  return *as.energy(ForceContext{pop, r, ax, nullptr}, 0, pop.cells());
}
}  // namespace

// Rounding only: rosenbrock's 30 x 30 (3D) and 20 x 20 (2D) Jacobian blocks differ in their last
// bits and its step sizes follow them (2.2e-12 relative after 20 s with the within-cell Jacobian).
TEST_CASE("a 3D cell on a plane (z = 0.25 um) has the 2D cell's x, y trajectory (1e-11 relative)") {
  for (const char* integ : {"dopri5", "rosenbrock"}) {
    const std::string name = integ;
    CAPTURE(name);
    const ModelParams m = open_plane(integ);
    const Population p2 = init::straight(m.cell, 0.5, 0.3);  // bent tail: springs and engine all act
    Simulation s2(m, p2, 1, 1), s3(m, lift(p2, 0.25 * um), 1, 1);
    s2.advance_to(20.0);
    s3.advance_to(20.0);
    const Positions &r2 = s2.population().r, &r3 = s3.population().r;
    REQUIRE(r3.cols() == 3);
    const double scale = r2.cwiseAbs().maxCoeff();
    for (Eigen::Index p = 0; p < r2.rows(); ++p) {
      CHECK(std::abs(r3(p, 0) - r2(p, 0)) <= 1e-11 * scale);
      CHECK(std::abs(r3(p, 1) - r2(p, 1)) <= 1e-11 * scale);
      CHECK(r3(p, 2) == 0.25 * um);
    }
    CHECK((r2.row(0) - p2.r.row(0)).norm() > 1 * um);  // it did glide (v_b = 4 um/min)
    const Frame f = s3.frame(true, false);
    CHECK(f.dims == 3);
    CHECK(f.position.size() == static_cast<size_t>(3 * r3.rows()));
  }
}

TEST_CASE("3D angular spring: minus the central-difference gradient of its energy, no net force or torque") {
  Rng rng(11);
  const int N = 8;
  const double l0 = 0.5 * um, k_a = 1e-15;
  Population pop;
  pop.resize(1, N, 3);
  Eigen::Vector3d x(0, 0, 0.25 * um);
  for (int i = 0; i < N; ++i) {
    pop.r.row(i) = x.transpose();
    const Eigen::Vector3d step(rng.uniform(0.5, 1), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
    x += l0 * rng.uniform(0.8, 1.2) * step.normalized();
  }
  const AngularSpring as(k_a, 0.1 * l0);
  Positions F = Positions::Zero(N, 3);
  BodyAxes ax;
  as.add(ForceContext{pop, pop.r, ax, nullptr}, 0, 1, F);
  const double h = 1e-7 * l0;
  double fmax = F.cwiseAbs().maxCoeff();
  REQUIRE(fmax > 0);
  for (int p = 0; p < N; ++p)
    for (int d = 0; d < 3; ++d) {
      Positions rp = pop.r, rm = pop.r;
      rp(p, d) += h;
      rm(p, d) -= h;
      const double grad = (bend_energy(as, pop, rp) - bend_energy(as, pop, rm)) / (2 * h);
      CAPTURE(p);
      CAPTURE(d);
      CHECK(std::abs(F(p, d) + grad) <= 1e-6 * fmax);
    }
  Eigen::Vector3d total = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (int p = 0; p < N; ++p) {
    const Eigen::Vector3d r = pop.r.row(p), f = F.row(p);
    total += f;
    torque += r.cross(f);
  }
  CHECK(total.norm() <= 1e-12 * fmax);
  CHECK(torque.norm() <= 1e-12 * fmax * x.norm());
  // A straight chain bends nothing.
  Population straight;
  straight.resize(1, 3, 3);
  for (int i = 0; i < 3; ++i) straight.r.row(i) = Eigen::RowVector3d(i * l0, 0, 0.25 * um);
  Positions F0 = Positions::Zero(3, 3);
  as.add(ForceContext{straight, straight.r, ax, nullptr}, 0, 1, F0);
  CHECK(F0.isZero(0));
}

TEST_CASE("3D body axes are orthonormal; the drag gives F/zeta^t along t and F/zeta^n along n and b") {
  Rng rng(5);
  Population pop;
  pop.resize(1, 6, 3);
  Eigen::Vector3d x(0, 0, 0);
  for (int i = 0; i < 6; ++i) {
    pop.r.row(i) = x.transpose();
    x += 0.5 * um * Eigen::Vector3d(rng.uniform(0.5, 1), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)).normalized();
  }
  BodyAxes ax;
  compute_body_axes(pop, pop.r, 0, 1, ax);
  const double zt = 2.0, zn = 5.0;
  const AnisotropicDrag drag(zt, zn);
  for (int p = 0; p < 6; ++p) {
    const Eigen::Vector3d t = ax.t.row(p), n = ax.n.row(p), b = ax.b.row(p);
    CHECK(std::abs(t.norm() - 1) < 1e-14);
    CHECK(std::abs(n.norm() - 1) < 1e-14);
    CHECK(std::abs(b.norm() - 1) < 1e-14);
    CHECK(std::abs(t.dot(n)) < 1e-14);
    CHECK(std::abs(t.dot(b)) < 1e-14);
    CHECK(std::abs(n.z()) < 1e-14);  // n is horizontal
  }
  for (int k = 0; k < 3; ++k) {
    Positions F(6, 3), v(6, 3);
    for (int p = 0; p < 6; ++p) F.row(p) = (k == 0 ? ax.t : k == 1 ? ax.n : ax.b).row(p) * 3.0;
    drag.velocity(ax, F, 0, 6, v);
    const double zeta = k == 0 ? zt : zn;
    CHECK((v - F / zeta).cwiseAbs().maxCoeff() < 1e-14);
  }
  // A vertical tangent: n from x instead of z, still orthonormal.
  Population up;
  up.resize(1, 2, 3);
  up.r.row(1) = Eigen::RowVector3d(0, 0, 0.5 * um);
  compute_body_axes(up, up.r, 0, 1, ax);
  const Eigen::Vector3d t = ax.t.row(0), n = ax.n.row(0), b = ax.b.row(0);
  CHECK(std::abs(std::abs(t.z()) - 1) < 1e-15);
  CHECK(std::abs(n.norm() - 1) < 1e-15);
  CHECK(std::abs(t.dot(n)) < 1e-15);
  CHECK(std::abs(b.dot(t)) + std::abs(b.dot(n)) < 1e-15);
}

TEST_CASE("3D contact: two crossing segments one above the other (dz < W) are pushed apart along z") {
  const double W = 0.5 * um, k_c = 0.01, dz = 0.3 * um;
  Population pop;
  pop.resize(2, 2, 3);
  pop.r.row(0) = Eigen::RowVector3d(-1 * um, 0, 0);
  pop.r.row(1) = Eigen::RowVector3d(1 * um, 0, 0);
  pop.r.row(2) = Eigen::RowVector3d(0, -1 * um, dz);  // along y, right above cell 0's middle
  pop.r.row(3) = Eigen::RowVector3d(0, 1 * um, dz);
  NeighbourGrid grid;
  grid.build(pop, pop.r, W, 0.0);
  const SegmentContact sc(k_c, W, 0.0);
  Positions F = Positions::Zero(4, 3);
  BodyAxes ax;
  sc.add(ForceContext{pop, pop.r, ax, &grid}, 0, 2, F);
  const double f = k_c * (W - dz);
  CHECK(F(0, 2) == doctest::Approx(-0.5 * f).epsilon(1e-12));
  CHECK(F(1, 2) == doctest::Approx(-0.5 * f).epsilon(1e-12));
  CHECK(F(2, 2) == doctest::Approx(0.5 * f).epsilon(1e-12));
  CHECK(F(3, 2) == doctest::Approx(0.5 * f).epsilon(1e-12));
  CHECK(F.leftCols(2).cwiseAbs().maxCoeff() < 1e-12 * f);
  // Farther than W apart in z: no contact, although they cross in x, y.
  pop.r(2, 2) = pop.r(3, 2) = 1.1 * W;
  grid.build(pop, pop.r, W, 0.0);
  F.setZero();
  sc.add(ForceContext{pop, pop.r, ax, &grid}, 0, 2, F);
  CHECK(F.isZero(0));
}

TEST_CASE("a 3D population runs 1 s with dopri5 and rosenbrock, and its frames round-trip through H5MD bit for bit") {
  const std::string path = std::filesystem::temp_directory_path() / "myxo_test_dim3.h5";
  for (const char* integ : {"dopri5", "rosenbrock"}) {
    const std::string name = integ;
    CAPTURE(name);
    ModelParams m;
    m.domain.periodic = true;
    m.domain.side = 8 * um;
    m.solver.integrator = integ;
    Rng rng(3);
    const Population p3 = lift(init::random(m.cell, 5, m.domain.side, false, rng), 0.25 * um, &rng, 0.05 * um);
    Simulation sim(m, p3, 9, 1);
    REQUIRE_NOTHROW(sim.advance_to(1.0));
    CHECK(sim.population().r.allFinite());
    CHECK(sim.stats().accepted > 0);
    CHECK(sim.stats().explicit_steps < sim.stats().accepted);  // rosenbrock: implicit steps, 3N unknowns per block
    const Frame f = sim.frame(true, true);
    REQUIRE(f.dims == 3);
    test::write_trajectory(path, f, m.domain.side);
    const TrajectoryReader reader(path);
    CHECK(reader.dimension() == 3);
    const Frame g = reader.read(0);
    CHECK(g.dims == 3);
    CHECK(g.position == f.position);
    CHECK(g.velocity == f.velocity);
    const Population back = init::from_frame(g);
    CHECK(back.dim() == 3);
    CHECK(back.r == sim.population().r);
  }
  std::filesystem::remove(path);
}

TEST_CASE("analysis of a 3D frame measures the substrate plane (x, y): as the 2D frame's") {
  ModelParams m;
  m.domain.periodic = true;
  m.domain.side = 12 * um;
  Rng rng(4);
  const Population p2 = init::random(m.cell, 12, m.domain.side, false, rng);
  Simulation s2(m, p2, 2, 1), s3(m, lift(p2, 0.25 * um), 2, 1);
  const Frame a2 = s2.frame(true, false), a3 = s3.frame(true, false);
  s2.advance_to(30.0);
  s3.advance_to(30.0);
  Frame b2 = s2.frame(true, false), b3 = s3.frame(true, false);
  // With contacts and periodic images on the plane too, the 3D run follows the 2D one.
  double worst = 0;
  for (int p = 0; p < b2.particles(); ++p)
    for (int k = 0; k < 2; ++k) worst = std::max(worst, std::abs(b3.position[3 * p + k] - b2.position[2 * p + k]));
  MESSAGE("largest x, y difference of the 3D run after 30 s: " << worst << " m");
  CHECK(worst <= 1e-12 * m.domain.side);
  // The 3D frame with exactly the 2D run's x, y and z raised.
  for (int p = 0; p < b2.particles(); ++p) {
    b3.position[3 * p] = b2.position[2 * p];
    b3.position[3 * p + 1] = b2.position[2 * p + 1];
    b3.position[3 * p + 2] += 0.1 * um;
  }
  CHECK(analysis::alignment(b3) == analysis::alignment(b2));
  CHECK(analysis::mean_speed_from_displacement(a3, b3) == analysis::mean_speed_from_displacement(a2, b2));
  CHECK(analysis::mean_speed(b3) == doctest::Approx(analysis::mean_speed(b2)).epsilon(1e-9));
  const analysis::Clusters c2 = analysis::find_clusters(b2), c3 = analysis::find_clusters(b3);
  CHECK(c3.label == c2.label);
  CHECK(c3.max_size == c2.max_size);
}
