// bbq plan --ball X,Z[,VX,VZ] --target X[,Z[,Y]] [--ball-y Y[,VY]] [--config FILE] [--solver S]
// bbq plan --cases CASES.csv --out RESULTS.jsonl [--solver S]
// One plan: a readable summary on stderr, the plan JSON on stdout.
// Exit status 0 if every plan is solved, 1 if one is not (or a row is broken), else as
// main.cc. RESULTS.jsonl is written atomically (complete or not at all) and is never an input.
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "apps/bbq/progress.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/plan_json.h"
#include "bbq/io/run_folder.h"
#include "bbq/system/cases.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq::app {
namespace {

struct PlanOptions {
  std::string ball, ball_y, target, config, cases, out;
  std::optional<std::string> solver;  // as given: checked as planner.solver (args.h)
  bool quiet = false;
};

int RunPlan(const PlanOptions& o) {
  Config config = LoadVerbConfig(o.config);  // checks the config's own planner.solver
  ApplyOption(config, o.solver, "planner.solver", "bbq plan", "--solver");
  const PlannerSetup setup = MakePlannerSetup(config);
  JumpPlanner planner(setup);
  if (o.cases.empty()) {
    if (o.ball.empty() || o.target.empty())
      throw std::invalid_argument("bbq plan needs --ball and --target, or --cases");
    const JumpRequest req = ParseRequest("bbq plan", o.ball, o.target, o.ball_y);
    const std::string bad = ValidateRequest(req, setup);
    if (!bad.empty()) throw UsageError("invalid request: " + bad);
    const Plan plan = planner.Solve(req);
    if (!o.quiet) std::cerr << PlanSummary(plan, req);
    std::cout << PlanToJson(plan).dump(2) << "\n";
    std::cout.flush();
    if (!std::cout) throw IoError("cannot write the plan to stdout");
    return plan.status == PlanStatus::kSolved ? kExitOk : kExitFailed;
  }
  if (o.out.empty()) throw std::invalid_argument("--cases needs --out RESULTS.jsonl");
  const CaseFile file = ReadCases(o.cases);
  RefuseInputAsOutput(o.out, {o.cases, o.config});
  AtomicFile results(o.out);
  std::ostream& out = results.stream();
  for (const CaseError& e : file.errors)
    std::cerr << o.cases << ":" << e.line << ": skipped: " << e.message << "\n";
  Progress progress("plan", file.cases.size());
  int solved = 0;
  for (const Case& c : file.cases) {
    nlohmann::ordered_json j;
    j["id"] = c.id;
    j["line"] = c.line;
    const std::string bad = ValidateRequest(c.request, setup);
    if (!bad.empty()) {
      j["status"] = "error";
      j["message"] = "invalid request: " + bad;
      std::cerr << o.cases << ":" << c.line << ": " << bad << "\n";
    } else {
      const Plan plan = planner.Solve(c.request);
      solved += plan.status == PlanStatus::kSolved;
      j.update(PlanToJson(plan));
    }
    out << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    progress.Step();
  }
  for (const CaseError& e : file.errors)
    out << nlohmann::ordered_json{{"id", e.id},
                                  {"line", e.line},
                                  {"status", "error"},
                                  {"message", e.message}}
               .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
        << "\n";
  progress.Done();
  results.Commit();
  std::cerr << "plan: " << solved << " of " << file.cases.size() << " cases solved ("
            << file.errors.size() << " broken rows skipped); results in " << o.out << "\n";
  return solved == static_cast<int>(file.cases.size()) && file.errors.empty() ? kExitOk
                                                                              : kExitFailed;
}

}  // namespace

void RegisterPlan(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "plan a jump for one ball and target, or a case file");
  cmd->add_option("--ball", o->ball, "ball release state X,Z[,VX,VZ] (m, m/s)");
  cmd->add_option("--target", o->target, "landing target X[,Z[,Y]] (m)");
  cmd->add_option("--ball-y", o->ball_y, "the ball's lateral release state Y[,VY] (m, m/s)");
  cmd->add_option("--config", o->config, "YAML file loaded on top of config/default.yaml");
  cmd->add_option("--solver", o->solver, "fast | ipopt (default from config)");
  cmd->add_option("--cases", o->cases, "CASES.csv: one plan per row");
  cmd->add_option("--out", o->out, "RESULTS.jsonl for --cases");
  cmd->add_flag("--quiet", o->quiet, "no summary on stderr");
  Verbs().push_back({cmd, [o] { return RunPlan(*o); }});
}

}  // namespace bbq::app
