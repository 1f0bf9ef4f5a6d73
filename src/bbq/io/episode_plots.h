// The paper's Figs. 6–7 from one episode: planned vs achieved CoM trajectory (trunk pitch, locked
// pitch rate)
// (DIR/trajectory.png) and the commanded ground reaction forces per leg (DIR/grf.png).
// Reads DIR/log.csv (the bbq sim log); the plan is optional (without it only achieved curves).
// A log with a ball sensor (its est_ columns, system/episode.h) also gives DIR/estimate.png: the
// ball estimate's error against the true ball per axis (mm) with its ±2σ band and the
// detections' errors, from the first estimate to the ball's first impact (the hit), the time
// the controller first trusted it marked; a plot that says so if there was no estimate.
#pragma once

#include <string>

#include "bbq/plan/plan.h"

namespace bbq {

// `release_time` is the simulation time of the ball's release (plan times are relative to it).
// Throws std::runtime_error if the log is missing or gnuplot fails.
void RenderEpisodePlots(const std::string& dir, const Plan* plan, double release_time);

}  // namespace bbq
