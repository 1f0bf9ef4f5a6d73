// Registration of the bbq verbs. Each verb file defines a Register<Verb>(CLI::App&) that adds
// its subcommand and sets app.callback-free state; Run dispatches to the parsed one.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "bbq/system/config.h"

namespace bbq::app {

// A verb: its subcommand and the function that runs it after parsing.
struct Verb {
  CLI::App* command;
  std::function<int()> run;
};

// The whole command line: parses argv, runs the verb, maps errors to the exit codes of
// io/errors.h (printing one "bbq: error: ..." line on stderr). Never throws. `version` is what
// --version prints.
int Main(int argc, char** argv, const std::string& version);

std::vector<Verb>& Verbs();
// The --robot flag of this command line (empty: not given).
std::string& RobotFlag();
// Every verb's configuration: LoadConfigOrDefault(path, RobotFlag()) (system/config.h).
Config LoadVerbConfig(const std::string& path);
void RegisterCommands(CLI::App& app);
int Run(CLI::App& app);

// One per verb file.
void RegisterConfig(CLI::App& app);
void RegisterPlan(CLI::App& app);
void RegisterBench(CLI::App& app);
void RegisterBenchMpc(CLI::App* bench);  // adds `mpc` under the `bench` subcommand
void RegisterBenchSim(CLI::App* bench);  // adds `sim` under the `bench` subcommand
void RegisterSim(CLI::App& app);
void RegisterBatch(CLI::App& app);  // also the hidden `batch-worker`
void RegisterMerge(CLI::App& app);
void RegisterCases(CLI::App& app);
void RegisterReport(CLI::App& app);
void RegisterCompare(CLI::App& app);

}  // namespace bbq::app
