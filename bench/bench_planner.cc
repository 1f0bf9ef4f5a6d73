// Micro-benchmarks of the jump NLP's callbacks and of one IPOPT solve (Google Benchmark).
// The headline planner figures come from `bbq bench planner`.
#include <benchmark/benchmark.h>

#include <vector>

#include "bbq/plan/planner.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

struct Fixture {
  JumpProblem problem{MakeProblemData(MakePlannerSetup(LoadConfigOrDefault("")))};
  std::vector<double> w, g, jac, hess, lambda;
  Fixture() {
    JumpRequest r;
    problem.SetRequest(r);
    w.resize(problem.num_variables());
    problem.GeometricGuess(w.data());
    g.resize(problem.num_constraints());
    lambda.assign(problem.num_constraints(), 0.3);
    jac.resize(problem.jacobian_nnz());
    hess.resize(problem.hessian_nnz());
  }
};

void BM_Constraints(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    f.problem.Constraints(f.w.data(), f.g.data());
    benchmark::DoNotOptimize(f.g.data());
  }
}
BENCHMARK(BM_Constraints);

void BM_Jacobian(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    f.problem.JacobianValues(f.w.data(), f.jac.data());
    benchmark::DoNotOptimize(f.jac.data());
  }
}
BENCHMARK(BM_Jacobian);

void BM_Hessian(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    f.problem.HessianValues(f.w.data(), 1.0, f.lambda.data(), f.hess.data());
    benchmark::DoNotOptimize(f.hess.data());
  }
}
BENCHMARK(BM_Hessian);

// One cold plan of the default request with the named solver (no fallback used on it).
void ColdSolve(benchmark::State& state, const char* solver) {
  PlannerSetup setup = MakePlannerSetup(LoadConfigOrDefault(""));  // the default robot
  setup.planner.solver = solver;
  JumpPlanner planner{setup};
  JumpRequest r;
  for (auto _ : state) {
    const Plan p = planner.Solve(r);
    benchmark::DoNotOptimize(p.cost);
    state.counters["iterations"] = p.iterations;
  }
}
void BM_IpoptColdSolve(benchmark::State& state) {
  ColdSolve(state, "ipopt");
}
BENCHMARK(BM_IpoptColdSolve)->Unit(benchmark::kMillisecond);
void BM_FastColdSolve(benchmark::State& state) {
  ColdSolve(state, "fast");
}
BENCHMARK(BM_FastColdSolve)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bbq
