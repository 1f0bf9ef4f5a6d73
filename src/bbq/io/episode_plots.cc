#include "bbq/io/episode_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "bbq/io/plot.h"
#include "bbq/model/planar.h"

namespace bbq {
namespace {

// The log columns the plots read (the first is t). phase and ball_trunk_contact are optional:
// they mark the rows the decimation keeps.
const std::vector<std::string>& PlotColumns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"t",      "com_x",  "com_z", "base_pitch",
                                  "vcom_x", "vcom_z", "L_y",   "Ic_yy"};
    for (const char* leg : {"FR", "FL", "RR", "RL"})
      for (const char* ax : {"x", "y", "z"}) n.push_back(std::string("grf_") + leg + "_" + ax);
    return n;
  }();
  return names;
}

// The log columns the estimate plot reads: those of a log with a ball sensor (system/episode.h),
// in this order (EstimateColumn).
const std::vector<std::string>& EstimateColumns() {
  static const std::vector<std::string> names = {
      "ball_x",         "ball_y", "ball_z", "ball_vz", "ball_robot_contact",
      "meas_t_capture", "meas_x", "meas_y", "meas_z",  "est_valid",
      "est_trusted",    "est_x",  "est_y",  "est_z",   "est_sx",
      "est_sy",         "est_sz"};
  return names;
}
enum EstimateColumn {
  kBallX = 0,  // ball_x, ball_y, ball_z: the truth
  kBallVz = 3,
  kRobotContact = 4,
  kMeasT = 5,
  kMeasX = 6,  // meas_x, meas_y, meas_z
  kEstValid = 9,
  kEstTrusted = 10,
  kEstX = 11,   // est_x, est_y, est_z
  kEstSx = 14,  // est_sx, est_sy, est_sz
};

constexpr size_t kMaxRows = 3000;

struct LogColumns {
  std::vector<std::vector<double>> rows;  // PlotColumns() per row
  std::vector<int> phase;                 // phase id per row (changes matter, not values)
  std::vector<bool> hit;                  // ball_trunk_contact per row
  // EstimateColumns() per row if the log has est_valid (empty cells NaN), else empty.
  std::vector<std::vector<double>> estimate;
};

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> f;
  size_t a = 0;
  while (true) {
    const size_t b = line.find(',', a);
    f.push_back(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a));
    if (b == std::string_view::npos) return f;
    a = b + 1;
  }
}

// A cell's number; NaN for an empty cell (a missing value of the log).
double Cell(std::string_view f) {
  return f.empty() ? std::nan("") : std::strtod(std::string(f).c_str(), nullptr);
}

LogColumns ReadLogColumns(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + ": empty log");
  const std::vector<std::string_view> header = Split(line);
  auto index = [&](const std::string& name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  };
  auto indices = [&](const std::vector<std::string>& names) {
    std::vector<int> idx;
    for (const std::string& c : names) {
      idx.push_back(index(c));
      if (idx.back() < 0) throw std::runtime_error(path.string() + ": no column " + c);
    }
    return idx;
  };
  const std::vector<int> idx = indices(PlotColumns());
  const std::vector<int> est_idx =
      index("est_valid") >= 0 ? indices(EstimateColumns()) : std::vector<int>();
  auto cells = [](const std::vector<std::string_view>& f, const std::vector<int>& at) {
    std::vector<double> row(at.size(), std::nan(""));
    for (size_t k = 0; k < at.size(); ++k)
      if (at[k] < static_cast<int>(f.size())) row[k] = Cell(f[at[k]]);
    return row;
  };
  const int phase_col = index("phase"), hit_col = index("ball_trunk_contact");
  LogColumns out;
  std::vector<std::string> phases;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string_view> f = Split(line);
    out.rows.push_back(cells(f, idx));
    if (!est_idx.empty()) out.estimate.push_back(cells(f, est_idx));
    int ph = 0;
    if (phase_col >= 0 && phase_col < static_cast<int>(f.size())) {
      const auto it = std::find(phases.begin(), phases.end(), f[phase_col]);
      ph = static_cast<int>(it - phases.begin());
      if (it == phases.end()) phases.emplace_back(f[phase_col]);
    }
    out.phase.push_back(ph);
    out.hit.push_back(hit_col >= 0 && hit_col < static_cast<int>(f.size()) && f[hit_col] == "1");
  }
  return out;
}

// The rows plotted (see RenderEpisodePlots): inside [t_lo, t_hi] (with one row either side) if
// `ranged`, decimated to about kMaxRows keeping the event rows.
PlotData SelectRows(const LogColumns& log, bool ranged, double t_lo, double t_hi) {
  std::vector<size_t> in;
  for (size_t i = 0; i < log.rows.size(); ++i) {
    const double t = log.rows[i][0];
    const bool next_in = i + 1 < log.rows.size() && log.rows[i + 1][0] >= t_lo;
    const bool prev_in = i > 0 && log.rows[i - 1][0] <= t_hi;
    if (!ranged || (t >= t_lo && t <= t_hi) || (t < t_lo && next_in) || (t > t_hi && prev_in))
      in.push_back(i);
  }
  const size_t stride = std::max<size_t>(1, (in.size() + kMaxRows - 1) / kMaxRows);
  PlotData d{"plot_log", PlotColumns(), {}, true};
  for (size_t k = 0; k < in.size(); ++k) {
    const size_t i = in[k];
    const bool event = [&] {
      for (size_t j : {i, i + 1})  // this row or the next changes phase / touches
        if (j > 0 && j < log.rows.size() &&
            (log.phase[j] != log.phase[j - 1] || log.hit[j] != log.hit[j - 1]))
          return true;
      return false;
    }();
    if (k % stride == 0 || k + 1 == in.size() || event) d.rows.push_back(log.rows[i]);
  }
  return d;
}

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
    s += "set arrow from " + x + ", graph 0 to " + x + ", graph 1 nohead dt 2 lc rgb '#555555'\n";
    s += "set label '" + std::string(name[i]) + "' at " + x +
         ", graph 0.97 offset 0.3,0 font ',9'\n";
  }
  return s;
}

// DIR/estimate.png from the log's estimate columns (RenderEpisodePlots), rows t = log.rows[i][0].
// The plotted span: from the first row with an estimate to the ball's first impact, the first
// row that touches the robot or whose ball_vz rises (in free flight gravity and drag only
// lower it: the floor), or the log's end. Errors in mm, estimate minus the truth of the row;
// a detection's error is against the truth at its capture time (linear between the rows).
void RenderEstimatePlot(const std::string& dir, const LogColumns& log) {
  constexpr double kImpactDvz = 0.01;  // m/s, a rise of ball_vz from one row to the next
  const std::vector<std::vector<double>>& e = log.estimate;
  auto t_of = [&](size_t i) { return log.rows[i][0]; };
  size_t first = 0;
  while (first < e.size() && e[first][kEstValid] != 1.0) ++first;
  size_t end = first;  // one past the last row plotted
  bool hit = false;
  while (end < e.size()) {
    hit = e[end][kRobotContact] == 1.0;
    if (hit || (end > first && e[end][kBallVz] > e[end - 1][kBallVz] + kImpactDvz)) break;
    ++end;
  }
  // Per row with an estimate: t, its error (ex, ey, ez) and 2σ (bx, by, bz), mm.
  PlotData est{"estimate_log", {"t", "ex", "ey", "ez", "bx", "by", "bz"}, {}, true};
  double t_trusted = std::nan("");
  for (size_t i = first; i < end; ++i) {
    if (e[i][kEstValid] != 1.0) continue;
    std::vector<double> row = {t_of(i)};
    for (int a = 0; a < 3; ++a) row.push_back(1e3 * (e[i][kEstX + a] - e[i][kBallX + a]));
    for (int a = 0; a < 3; ++a) row.push_back(2e3 * e[i][kEstSx + a]);
    est.rows.push_back(std::move(row));
    if (!std::isfinite(t_trusted) && e[i][kEstTrusted] == 1.0) t_trusted = t_of(i);
  }
  PlotData meas{"estimate_meas", {"t", "mx", "my", "mz"}, {}, true};  // capture time, error
  for (size_t i = first; i < end && !est.rows.empty(); ++i) {
    const double tc = e[i][kMeasT];
    if (!std::isfinite(tc) || tc < est.rows.front()[0]) continue;
    size_t j = i;  // the truth's rows j - 1, j around the capture time
    while (j > 0 && t_of(j - 1) > tc) --j;
    if (j == 0) continue;
    const double f = (tc - t_of(j - 1)) / std::max(t_of(j) - t_of(j - 1), 1e-12);
    std::vector<double> row = {tc};
    for (int a = 0; a < 3; ++a) {
      const double truth = e[j - 1][kBallX + a] + f * (e[j][kBallX + a] - e[j - 1][kBallX + a]);
      row.push_back(1e3 * (e[i][kMeasX + a] - truth));
    }
    meas.rows.push_back(std::move(row));
  }

  std::string s =
      "set terminal pngcairo size 1000,900 font ',11'\nset output 'estimate.png'\n"
      "set datafile separator ','\nset datafile columnheaders\nset grid\n";
  if (est.rows.empty()) {
    s += "unset border\nunset tics\nset xrange [0:1]\nset yrange [0:1]\n"
         "set label 'no ball estimate before the first impact of the ball' at 0.5,0.5 center\n"
         "plot 2 notitle\n";
    RenderPlot(dir, "estimate", s, {});
    return;
  }
  const double t0 = est.rows.front()[0], t1 = std::max(est.rows.back()[0], t0 + 1e-3);
  s += "set xrange [" + Fmt("%.4f", t0) + ":" + Fmt("%.4f", t1) + "]\n";
  if (std::isfinite(t_trusted)) {
    const std::string x = Fmt("%.4f", t_trusted);
    s += "set arrow from " + x + ", graph 0 to " + x + ", graph 1 nohead dt 2 lc rgb '#555555'\n";
    s += "set label 'trusted' at " + x + ", graph 0.93 offset 0.3,0 font ',9'\n";
  }
  const std::string title = std::string("Ball estimate minus the true ball with its ±2σ band, ") +
                            "and the detections minus the truth" + (hit ? ", to the hit" : "");
  s += "set multiplot layout 3,1 title '" + title + "'\nset key top right font ',9'\n";
  for (const std::string ax : {"x", "y", "z"}) {
    if (ax == "z") s += "set xlabel 'simulation time [s]'\n";
    s += "set ylabel '" + ax + " error [mm]'\n";
    s += "plot 'estimate_log.dat' using 't':(-column('b" + ax + "')):'b" + ax +
         "' with filledcurves fc rgb '#1f77b4' fs transparent solid 0.2 noborder title '±2σ'";
    s += ", '' using 't':'e" + ax + "' with lines lw 2 lc rgb '#1f77b4' title 'estimate'";
    if (!meas.rows.empty())
      s += ", 'estimate_meas.dat' using 't':'m" + ax +
           "' with points pt 7 ps 0.4 lc rgb '#d62728' title 'detection'";
    s += "\nunset key\n";  // on the first panel only
  }
  s += "unset multiplot\n";
  RenderPlot(dir, "estimate", s, {est, meas});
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
  // The log's rows, only the columns the plots show, into plot_log.dat (gnuplot parsing every
  // column of a 10-s log took ~2 s CPU per episode): the rows inside the plotted time range
  // (around the jump; all of them without a plan reaching into the log), at most kMaxRows of
  // them: beyond that every n-th row, plus every row where the phase changes or the ball
  // touches the trunk (and the row before), so no event drops out of the plots.
  const LogColumns cols = ReadLogColumns(fs::path(dir) / "log.csv");
  const double t_end = cols.rows.empty() ? 0.0 : cols.rows.back()[0];
  const bool ranged = t_lo < t_end;
  const double t_hi_shown = std::min(t_hi, t_end);
  const std::string range =
      ranged ? "set xrange [" + Fmt("%.4f", t_lo) + ":" + Fmt("%.4f", t_hi_shown) + "]\n" : "";
  data.push_back(SelectRows(cols, ranged, t_lo, t_hi_shown));
  const std::string events = EventLines(plan, release_time);
  const std::string common =
      "set datafile separator ','\nset datafile columnheaders\nset grid\n"
      "set key bmargin center horizontal font ',9'\n" +
      range + events;

  std::string s =
      "set terminal pngcairo size 1000,900 font ',11'\nset output 'trajectory.png'\n"
      "set multiplot layout 2,1 title 'Whole-robot CoM, trunk pitch, locked pitch rate L_y/I_yy: "
      "planned (dashed) vs achieved (solid)'\n" +
      common +
      "set ylabel 'position [m]'\nset y2label 'pitch [rad]'\nset y2tics\nset ytics nomirror\n"
      "set xlabel 'simulation time [s]'\n"
      "plot 'plot_log.dat' using 't':'com_x' with lines lw 2 lc rgb '#1f77b4' title 'x',"
      " '' using 't':'com_z' with lines lw 2 lc rgb '#d62728' title 'z',"
      " '' using 't':'base_pitch' axes x1y2 with lines lw 2 lc rgb '#e6a800' title 'pitch'";
  if (planned)
    s += ", 'plan_traj.dat' using 1:2 with lines dt 2 lw 2 lc rgb '#1f77b4' title 'x plan',"
         " '' using 1:3 with lines dt 2 lw 2 lc rgb '#d62728' title 'z plan',"
         " '' using 1:4 axes x1y2 with lines dt 2 lw 2 lc rgb '#e6a800' title 'pitch plan'";
  s += "\nset ylabel 'linear velocity [m/s]'\nset y2label 'pitch rate [rad/s]'\n"
       "plot 'plot_log.dat' using 't':'vcom_x' with lines lw 2 lc rgb '#1f77b4' title 'vx',"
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
      "set multiplot layout 2,2 title 'Commanded ground reaction forces (world frame, ground on "
      "robot)'\n" +
      common + "set ylabel 'GRF [N]'\nset xlabel 'simulation time [s]'\n";
  for (const char* leg : {"FR", "FL", "RR", "RL"}) {
    const std::string L(leg);
    g += "set title '" + L + "'\nplot 'plot_log.dat' using 't':'grf_" + L +
         "_x' with lines lw 2 lc rgb '#1f77b4' title 'f_x', '' using 't':'grf_" + L +
         "_y' with lines lw 2 lc rgb '#ff7f0e' title 'f_y', '' using 't':'grf_" + L +
         "_z' with lines lw 2 lc rgb '#e6a800' title 'f_z'\n";
  }
  g += "unset multiplot\n";
  RenderPlot(dir, "grf", g, {});
  if (!cols.estimate.empty()) RenderEstimatePlot(dir, cols);
}

}  // namespace bbq
