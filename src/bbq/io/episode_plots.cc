#include "bbq/io/episode_plots.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <stdexcept>

#include "bbq/io/plot.h"
#include "bbq/model/planar.h"

namespace bbq {
namespace {

std::string Fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

// Vertical event lines (jump, take-off, hit) as gnuplot arrows.
std::string EventLines(const Plan* plan, double t0) {
  if (!plan || plan->solution.empty()) return "";
  std::string s;
  const double t[3] = {plan->t_jump, plan->t_takeoff, plan->t_hit};
  const char* name[3] = {"jump", "take-off", "hit"};
  for (int i = 0; i < 3; ++i) {
    const std::string x = Fmt("%.4f", t0 + t[i]);
    s += "set arrow from " + x + ", graph 0 to " + x +
         ", graph 1 nohead dt 2 lc rgb '#555555'\n";
    s += "set label '" + std::string(name[i]) + "' at " + x + ", graph 0.97 offset 0.3,0 font ',9'\n";
  }
  return s;
}

}  // namespace

void RenderEpisodePlots(const std::string& dir, const Plan* plan, double release_time) {
  namespace fs = std::filesystem;
  if (!fs::exists(fs::path(dir) / "log.csv"))
    throw std::runtime_error(dir + "/log.csv: no episode log to plot");
  const bool planned = plan && !plan->solution.empty();
  double t_lo = release_time, t_hi = release_time + 1.0;
  std::vector<PlotData> data;
  if (planned) {
    // Planned CoM: the stance knots, then the ballistic flight to the hit.
    PlotData d{"plan_traj", {"t", "x", "z", "pitch", "vx", "vz", "pitch_rate"}, {}, true};
    for (size_t k = 0; k < plan->states.size(); ++k) {
      std::vector<double> row = {release_time + plan->t[k]};
      for (int i = 0; i < 6; ++i) row.push_back(plan->states[k][i]);
      d.rows.push_back(row);
    }
    constexpr int kFlightSamples = 20;
    for (int i = 1; i <= kFlightSamples; ++i) {
      const double tau = (plan->t_hit - plan->t_takeoff) * i / kFlightSamples;
      Vector6d q;
      PlanarFlight(plan->takeoff_state.data(), tau, plan->gravity, q.data());
      std::vector<double> row = {release_time + plan->t_takeoff + tau};
      for (int j = 0; j < 6; ++j) row.push_back(q[j]);
      d.rows.push_back(row);
    }
    data.push_back(d);
    t_lo = release_time + plan->t_jump - 0.1;
    t_hi = release_time + plan->t_hit + 0.3;
  }
  // The time range: around the jump, within what the log covers (else all of it).
  double t_end = 0.0;
  {
    std::ifstream log(fs::path(dir) / "log.csv");
    std::string line, last;
    while (std::getline(log, line))
      if (!line.empty()) last = line;
    t_end = std::atof(last.c_str());
  }
  const std::string range =
      t_lo < t_end ? "set xrange [" + Fmt("%.4f", t_lo) + ":" + Fmt("%.4f", std::min(t_hi, t_end)) +
                         "]\n"
                   : "";
  const std::string events = EventLines(plan, release_time);
  const std::string common =
      "set datafile separator ','\nset datafile columnheaders\nset grid\n"
      "set key bmargin center horizontal font ',9'\n" +
      range + events;

  std::string s =
      "set terminal pngcairo size 1000,900 font ',11'\nset output 'trajectory.png'\n"
      "set multiplot layout 2,1 title 'Whole-robot CoM, trunk pitch, locked pitch rate L_y/I_yy: planned (dashed) vs achieved (solid)'\n" +
      common +
      "set ylabel 'position [m]'\nset y2label 'pitch [rad]'\nset y2tics\nset ytics nomirror\n"
      "set xlabel 'simulation time [s]'\n"
      "plot 'log.csv' using 't':'com_x' with lines lw 2 lc rgb '#1f77b4' title 'x',"
      " '' using 't':'com_z' with lines lw 2 lc rgb '#d62728' title 'z',"
      " '' using 't':'base_pitch' axes x1y2 with lines lw 2 lc rgb '#e6a800' title 'pitch'";
  if (planned)
    s += ", 'plan_traj.dat' using 1:2 with lines dt 2 lw 2 lc rgb '#1f77b4' title 'x plan',"
         " '' using 1:3 with lines dt 2 lw 2 lc rgb '#d62728' title 'z plan',"
         " '' using 1:4 axes x1y2 with lines dt 2 lw 2 lc rgb '#e6a800' title 'pitch plan'";
  s += "\nset ylabel 'linear velocity [m/s]'\nset y2label 'pitch rate [rad/s]'\n"
       "plot 'log.csv' using 't':'vcom_x' with lines lw 2 lc rgb '#1f77b4' title 'vx',"
       " '' using 't':'vcom_z' with lines lw 2 lc rgb '#d62728' title 'vz',"
       " '' using 't':(column('L_y')/column('Ic_yy')) axes x1y2 with lines lw 2 lc rgb '#e6a800'"
       " title 'pitch rate (locked)'";
  if (planned)
    s += ", 'plan_traj.dat' using 1:5 with lines dt 2 lw 2 lc rgb '#1f77b4' title 'vx plan',"
         " '' using 1:6 with lines dt 2 lw 2 lc rgb '#d62728' title 'vz plan',"
         " '' using 1:7 axes x1y2 with lines dt 2 lw 2 lc rgb '#e6a800' title 'pitch rate plan'";
  s += "\nunset multiplot\n";
  RenderPlot(dir, "trajectory", s, data);

  std::string g =
      "set terminal pngcairo size 1000,700 font ',11'\nset output 'grf.png'\n"
      "set multiplot layout 2,2 title 'Commanded ground reaction forces (world frame, ground on robot)'\n" +
      common + "set ylabel 'GRF [N]'\nset xlabel 'simulation time [s]'\n";
  for (const char* leg : {"FR", "FL", "RR", "RL"}) {
    const std::string L(leg);
    g += "set title '" + L + "'\nplot 'log.csv' using 't':'grf_" + L +
         "_x' with lines lw 2 lc rgb '#1f77b4' title 'f_x', '' using 't':'grf_" + L +
         "_y' with lines lw 2 lc rgb '#ff7f0e' title 'f_y', '' using 't':'grf_" + L +
         "_z' with lines lw 2 lc rgb '#e6a800' title 'f_z'\n";
  }
  g += "unset multiplot\n";
  RenderPlot(dir, "grf", g, {});
}

}  // namespace bbq
