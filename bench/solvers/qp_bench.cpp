// The dense QP solver on the condensed unicycle MPC QP (tests/solvers/qp_mpc_problems.h): horizon
// 10, 20, 40 (2 inputs: n = 2N variables, 2N rate rows, 2N bounds), cold and warm-started from the
// previous tick's solution shifted. Printed, never asserted (docs/solver.md has this machine's figures).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "solvers/dense_qp.h"
#include "tests/solvers/qp_mpc_problems.h"

namespace {

using trackbench::solvers::DenseQpSolver;
using trackbench::solvers::QpProblem;
using trackbench::solvers::QpResult;
using trackbench::solvers::QpWarmStart;

// A closed-loop sequence of 40 ticks from a saturating error, as tests/solvers/qp_warm_start_test.cpp.
struct Sequence {
  std::vector<QpProblem> problems;
  std::vector<QpWarmStart> warm;  // warm[k]: the solution of tick k - 1 shifted
};

Sequence make_sequence(int horizon) {
  trackbench::solvers::testing::UnicycleMpc mpc;
  mpc.horizon = horizon;
  DenseQpSolver solver;
  Sequence s;
  Eigen::Vector3d e(0.6, -0.5, 0.4);
  Eigen::Vector2d u_prev = Eigen::Vector2d::Zero();
  QpResult previous;
  for (int tick = 0; tick < 40; ++tick) {
    s.problems.push_back(mpc.problem(e, u_prev));
    const QpResult r = solver.solve(s.problems.back());
    s.warm.push_back(tick == 0 ? QpWarmStart{} : trackbench::solvers::testing::shifted(previous));
    u_prev = r.x.head<2>();
    e = mpc.a() * e + mpc.b() * u_prev + 0.01 * Eigen::Vector3d(std::sin(0.7 * tick), std::cos(0.5 * tick), 0.0);
    previous = r;
  }
  return s;
}

void BM_QpMpcCold(benchmark::State& state) {
  const Sequence s = make_sequence(static_cast<int>(state.range(0)));
  DenseQpSolver solver;
  size_t k = 1;
  double iterations = 0, solves = 0;
  for (auto _ : state) {
    const QpResult r = solver.solve(s.problems[k]);
    benchmark::DoNotOptimize(r.x.data());
    iterations += r.iterations;
    solves += 1;
    k = k + 1 < s.problems.size() ? k + 1 : 1;
  }
  state.counters["iterations"] = iterations / solves;
}

void BM_QpMpcWarm(benchmark::State& state) {
  const Sequence s = make_sequence(static_cast<int>(state.range(0)));
  DenseQpSolver solver;
  size_t k = 1;
  double iterations = 0, solves = 0;
  for (auto _ : state) {
    const QpResult r = solver.solve(s.problems[k], s.warm[k]);
    benchmark::DoNotOptimize(r.x.data());
    iterations += r.iterations;
    solves += 1;
    k = k + 1 < s.problems.size() ? k + 1 : 1;
  }
  state.counters["iterations"] = iterations / solves;
}

BENCHMARK(BM_QpMpcCold)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpMpcWarm)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
