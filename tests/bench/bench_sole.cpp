// Sole deformation estimator (issue 8): condensation time, one warm control step (contact +
// Newton on the pose) at full stance load, a cold Gauss-Seidel contact solve, and their scaling
// with the mesh: 500, 1500, 5000, 10000 linear tetrahedra (foam; the default sole has 1512).
#include <benchmark/benchmark.h>

#include <array>
#include <map>
#include <memory>

#include "plantar/sole/contact.hpp"
#include "plantar/sole/fem.hpp"
#include "plantar/sole/pose.hpp"

namespace {

using namespace plantar::sole;

const IsotropicMaterial kFoam{0.24e6, 0.31};
const IsotropicMaterial kPvc{7e6, 0.48};
constexpr double kWeight_N = 39.0 * 9.81;
const Eigen::Vector3d kAnkle(0, 0, 0.09);

// Box cells for about `tets` tetrahedra (6 per cell) on the 0.20 x 0.10 x 0.02 m block.
BoxMeshSpec mesh_for(int tets) {
  static const std::map<int, std::array<int, 3>> cells{
      {500, {7, 4, 3}}, {1500, {12, 7, 3}}, {5000, {19, 11, 4}}, {10000, {24, 14, 5}}};
  const auto& c = cells.at(tets);
  return {0.20, 0.10, 0.02, c[0], c[1], c[2]};
}

TetMesh mesh(int tets, bool quadratic) {
  const TetMesh m = make_box_mesh(mesh_for(tets));
  return quadratic ? to_quadratic(m) : m;
}

void BM_Condensation(benchmark::State& state) {
  const bool quadratic = state.range(1) != 0;
  const TetMesh m = mesh(static_cast<int>(state.range(0)), quadratic);
  for (auto _ : state) {
    benchmark::DoNotOptimize(CondensedSole::compute(m, quadratic ? kPvc : kFoam));
  }
  state.counters["tets"] = static_cast<double>(m.element_count());
  state.counters["contacts"] = static_cast<double>(contact_nodes(m).size());
}
BENCHMARK(BM_Condensation)
    ->ArgsProduct({{500, 1500, 5000, 10000}, {0}})
    ->Args({1500, 1})
    ->Unit(benchmark::kMillisecond);

// An estimator in the middle of a stance at full load; each step moves the ZMP by 0.6 mm (the
// walk's pace at 5 ms steps) back and forth around the sole centre.
struct Stance {
  CondensedSole sole;
  PoseEstimator estimator;
  int k = 0;

  Stance(const TetMesh& m, const IsotropicMaterial& mat, double mu)
      : sole(CondensedSole::compute(m, mat)), estimator(sole, mu, kAnkle) {
    estimator.begin_stance(Eigen::Vector2d::Zero(), 0.0);
    for (int i = 1; i <= 20; ++i) {
      estimator.step(target(i / 20.0));
    }
  }

  StanceTarget target(double load_share) {
    const int phase = k++ % 20;
    const double zmp_x = 0.6e-3 * (phase < 10 ? phase - 5 : 15 - phase);
    return {Eigen::Vector3d(0.02 * kWeight_N * load_share, 0, kWeight_N * load_share),
            Eigen::Vector2d(zmp_x, 0.0)};
  }
};

void BM_ControlStepWarmFullLoad(benchmark::State& state) {
  const bool quadratic = state.range(1) != 0;
  Stance s(mesh(static_cast<int>(state.range(0)), quadratic), quadratic ? kPvc : kFoam,
           quadratic ? 0.6 : 0.8);
  double solves = 0;
  for (auto _ : state) {
    const PoseSolution& p = s.estimator.step(s.target(1.0));
    solves += p.contact_solves;
  }
  state.counters["contacts"] = static_cast<double>(s.sole.contact_count());
  state.counters["contact_solves_per_step"] = solves / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ControlStepWarmFullLoad)
    ->ArgsProduct({{500, 1500, 5000, 10000}, {0}})
    ->Args({1500, 1})
    ->Unit(benchmark::kMicrosecond);

// A SOFA-style contact solve: Gauss-Seidel only, from zero forces, at the full-load pose.
void BM_ContactColdGaussSeidel(benchmark::State& state) {
  Stance s(mesh(static_cast<int>(state.range(0)), false), kFoam, 0.8);
  const PoseSolution p = *s.estimator.last();
  ContactOptions gauss_seidel_only;
  gauss_seidel_only.active_set_iterations = 0;
  const ContactSolver solver(s.sole, gauss_seidel_only);
  ContactProblem problem;
  problem.pose = {p.pose.origin_m, p.pose.rotation()};
  problem.friction_coefficient = 0.8;
  for (Eigen::Index i = 0; i < p.contact.position_m.size(); i += 3) {
    problem.reference_m.emplace_back(p.contact.position_m.segment<2>(i));
  }
  int sweeps = 0;
  for (auto _ : state) {
    sweeps = solver.solve(problem).sweeps;
  }
  state.counters["contacts"] = static_cast<double>(solver.contact_count());
  state.counters["sweeps"] = sweeps;
}
BENCHMARK(BM_ContactColdGaussSeidel)->Arg(1500)->Unit(benchmark::kMicrosecond);

}  // namespace
