// The paper's Figs. 6–7 from one episode: planned vs achieved CoM trajectory (trunk pitch, locked
// pitch rate)
// (DIR/trajectory.png) and the commanded ground reaction forces per leg (DIR/grf.png).
// Reads DIR/log.csv (the bbq sim log); the plan is optional (without it only achieved curves).
#pragma once

#include <string>

#include "bbq/plan/plan.h"

namespace bbq {

// `release_time` is the simulation time of the ball's release (plan times are relative to it).
// Throws std::runtime_error if the log is missing or gnuplot fails.
void RenderEpisodePlots(const std::string& dir, const Plan* plan, double release_time);

}  // namespace bbq
