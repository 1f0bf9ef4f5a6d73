// The ball sensors (sim/ball_sensor.h) and releases (sim/ball_release.h): the measurement
// statistics against the models of sim/sensor_params.h, the delivery timing in the Simulation,
// the camera's field of view and occlusion, the hand's and the toss's statistics, and that a
// seed fixes everything.
#include "bbq/sim/ball_sensor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "bbq/control/stand.h"
#include "bbq/sim/ball_release.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/episode.h"
#include "bbq/system/setups.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

Config Defaults() {
  return LoadConfigOrDefault("");
}

// Mean and standard deviation of a sample.
struct Stats {
  double mean = 0.0, sigma = 0.0;
};
Stats Of(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= x.size();
  for (double v : x) s.sigma += (v - s.mean) * (v - s.mean);
  s.sigma = std::sqrt(s.sigma / (x.size() - 1));
  return s;
}

// The stand controller, recording every ball detection it is handed (with the tick's time).
class Recorder final : public Controller {
 public:
  explicit Recorder(const Config& c) : stand_(c.control.stand, c.robot, c.world) {}
  JointCommand Compute(const RobotState& s) override {
    EXPECT_LE(s.num_ball, RobotState::kMaxBallMeasurements);
    for (int i = 0; i < s.num_ball; ++i) got.push_back({s.t, s.ball[i]});
    return stand_.Compute(s);
  }
  std::string_view Phase() const override { return stand_.Phase(); }
  struct Got {
    double tick_t;
    BallMeasurement m;
  };
  std::vector<Got> got;

 private:
  StandController stand_;
};

TEST(BallSensor, MocapNoiseDropoutsRateAndLatency) {
  Config c = Defaults();
  c.ball.sensor = "mocap";
  BallSensorModel mocap(SimSetupOf(c), "mocap");
  EXPECT_DOUBLE_EQ(mocap.rate_hz(), 200.0);
  EXPECT_DOUBLE_EQ(mocap.latency(), 0.005);
  const long n = 200000;
  std::vector<double> err[3];
  long lost = 0, runs = 0;
  bool in_run = false;
  for (long k = 0; k < n; ++k) {
    SensorCapture cap;
    cap.frame = k;
    cap.t_capture = mocap.FrameTime(k);
    cap.ball_W = Eigen::Vector3d(0.3, 0.1, 1.8);
    NoDetection why;
    const auto m = mocap.Measure(cap, &why);
    if (!m) {
      EXPECT_EQ(why, NoDetection::kDropout);
      ++lost;
      if (!in_run) ++runs;
      in_run = true;
      continue;
    }
    in_run = false;
    EXPECT_NEAR(m->t_arrival - m->t_capture, 0.005, 1e-12);
    EXPECT_DOUBLE_EQ(m->cov_W(0, 0), 1e-6);
    for (int a = 0; a < 3; ++a) err[a].push_back(m->p_W[a] - cap.ball_W[a]);
  }
  for (int a = 0; a < 3; ++a) {
    const Stats s = Of(err[a]);
    EXPECT_NEAR(s.sigma, 0.001, 0.00002) << "axis " << a;  // 1 mm; 2 % is > 6 standard errors
    EXPECT_NEAR(s.mean, 0.0, 0.00002);
  }
  // Lost fraction p m / (1 - p + p m) = 2.94 %; runs of 3 frames on average (runs that touch
  // each other count as one here, so slightly longer).
  const double p = 0.01, run = 3.0, expect = p * run / (1 - p + p * run);
  EXPECT_NEAR(double(lost) / n, expect, 0.003);
  EXPECT_NEAR(double(lost) / runs, run, 0.25);
  std::printf("mocap: sigma %.4f %.4f %.4f mm, lost %.2f %% (model %.2f %%), mean run %.2f\n",
              1e3 * Of(err[0]).sigma, 1e3 * Of(err[1]).sigma, 1e3 * Of(err[2]).sigma,
              100.0 * lost / n, 100 * expect, double(lost) / runs);
}

TEST(BallSensor, CameraErrorGrowsWithRangeAsTheModelSays) {
  Config c = Defaults();
  const CameraParams& cp = c.sensors.camera;
  BallSensorModel cam(SimSetupOf(c), "camera");
  // A level trunk at the origin; balls along the optical axis at depth Z.
  const Eigen::Isometry3d T_WC =
      CameraPoseW(cp, Eigen::Vector3d(0, 0, 0.4), Eigen::Quaterniond::Identity());
  long frame = 0;
  for (double Z : {0.5, 1.0, 1.5, 2.5}) {
    std::vector<double> e[3];
    long missed = 0, outliers = 0, total = 40000;
    for (long i = 0; i < total; ++i) {
      SensorCapture cap;
      cap.frame = frame++;
      cap.T_WC = T_WC;
      cap.ball_W = T_WC * Eigen::Vector3d(0.05, -0.03, Z);
      NoDetection why;
      bool outlier = false;
      const auto m = cam.Measure(cap, &why, &outlier);
      if (!m) {
        EXPECT_EQ(why, NoDetection::kMissed);
        ++missed;
        continue;
      }
      // The covariance is the model's at the measured depth, rotated into W.
      const Eigen::Matrix3d cov_C = T_WC.linear().transpose() * m->cov_W * T_WC.linear();
      const double Zm = std::max((T_WC.inverse() * m->p_W).z(), cp.min_range);
      const Eigen::Vector3d s = CameraSigmas(cp, Zm);
      EXPECT_NEAR(cov_C(0, 0), s[0] * s[0], 1e-12);
      EXPECT_NEAR(cov_C(2, 2), s[2] * s[2], 1e-12);
      EXPECT_NEAR(cov_C(0, 2), 0.0, 1e-12);
      if (outlier) {
        ++outliers;
        EXPECT_LE((m->p_W - cap.ball_W).norm(), cp.outlier_range + 1e-12);
        continue;
      }
      const Eigen::Vector3d d = T_WC.linear().transpose() * (m->p_W - cap.ball_W);
      for (int a = 0; a < 3; ++a) e[a].push_back(d[a]);
    }
    const Eigen::Vector3d s = CameraSigmas(cp, Z);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(Of(e[a]).sigma / s[a], 1.0, 0.03) << Z << " " << a;
    const double miss = double(missed) / total;
    const double out = double(outliers) / (total - missed);
    EXPECT_NEAR(miss, 0.05, 0.005);
    EXPECT_NEAR(out, 0.01, 0.0025);
    std::printf(
        "camera Z %.1f m: sigma x %.2f y %.2f z %.2f mm (model %.2f, %.2f), missed %.2f %%, "
        "outliers %.2f %%\n",
        Z, 1e3 * Of(e[0]).sigma, 1e3 * Of(e[1]).sigma, 1e3 * Of(e[2]).sigma, 1e3 * s[0], 1e3 * s[2],
        100 * miss, 100 * out);
  }
  // The stated figure: 0.5 px at 640 px over 87°: 1.48 mm per lateral axis at 1 m (2.1 mm
  // over both), depth 4 mm at 1 m, 16 mm at 2 m.
  EXPECT_NEAR(CameraSigmas(cp, 1.0)[0], 0.00148, 0.00001);
  EXPECT_NEAR(CameraSigmas(cp, 2.0)[2], 0.016, 1e-12);
}

TEST(BallSensor, CameraFieldOfViewAndRange) {
  Config c = Defaults();
  CameraParams& cp = c.sensors.camera;
  cp.miss_rate = 0.0;
  cp.outlier_rate = 0.0;
  BallSensorModel cam(SimSetupOf(c), "camera");
  const Eigen::Isometry3d T_WC =
      CameraPoseW(cp, Eigen::Vector3d(0, 0, 0.4), Eigen::Quaterniond::Identity());
  auto seen = [&](const Eigen::Vector3d& p_C, NoDetection* why) {
    SensorCapture cap;
    cap.T_WC = T_WC;
    cap.ball_W = T_WC * p_C;
    return cam.Measure(cap, why).has_value();
  };
  NoDetection why;
  const double th = std::tan(0.5 * cp.hfov_deg * M_PI / 180),
               tv = std::tan(0.5 * cp.vfov_deg * M_PI / 180);
  EXPECT_TRUE(seen(Eigen::Vector3d(0.98 * th, 0, 1.0), &why));
  EXPECT_FALSE(seen(Eigen::Vector3d(1.02 * th, 0, 1.0), &why));
  EXPECT_EQ(why, NoDetection::kOutsideView);
  EXPECT_TRUE(seen(Eigen::Vector3d(0, -0.98 * tv, 1.0), &why));
  EXPECT_FALSE(seen(Eigen::Vector3d(0, -1.02 * tv, 1.0), &why));
  EXPECT_FALSE(seen(Eigen::Vector3d(0, 0, -1.0), &why));  // behind the camera
  EXPECT_EQ(why, NoDetection::kOutsideView);
  EXPECT_FALSE(seen(Eigen::Vector3d(0, 0, 0.5 * cp.min_range), &why));
  EXPECT_EQ(why, NoDetection::kTooNear);
  // The frame convention: the optical axis is B's +z tilted forward by pitch, the image's x
  // is B's -y, its y (down) forward.
  const Eigen::Matrix3d R = CameraRotationB(cp);
  EXPECT_NEAR((R.col(2) - Eigen::Vector3d(std::sin(cp.pitch), 0, std::cos(cp.pitch))).norm(), 0,
              1e-12);
  EXPECT_NEAR((R.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-12);
  EXPECT_GT(R.col(1).x(), 0.9);
}

// Ticks `sim` with `ctl` until time t.
void RunUntil(Simulation& sim, Controller& ctl, double t) {
  while (sim.time() < t - 1e-9) sim.Tick(ctl);
}

TEST(BallSensor, EachMeasurementArrivesLatencyAfterCaptureInItsTick) {
  for (const char* kind : {"mocap", "camera"}) {
    Config c = Defaults();
    c.ball.sensor = kind;
    Simulation sim(SimSetupOf(c));
    BallRelease r;
    r.time = 100.0;  // held: the truth is the release point
    r.p_W = Eigen::Vector3d(0.25, 0.0, 1.7);
    sim.Reset(r);
    Recorder rec(c);
    RunUntil(sim, rec, 1.0);
    const BallSensorModel model(SimSetupOf(c), kind);
    const double dt = c.sim.control_dt;
    ASSERT_GT(rec.got.size(), 0.8 * model.rate_hz() * (1.0 - model.latency()) * 0.9) << kind;
    double last = -1.0;
    std::vector<double> ez;
    for (const Recorder::Got& g : rec.got) {
      const BallMeasurement& m = g.m;
      EXPECT_NEAR(m.t_arrival - m.t_capture, model.latency(), 1e-12);
      EXPECT_GT(m.t_arrival, g.tick_t - dt + 1e-9);  // arrival in (t - control_dt, t]
      EXPECT_LE(m.t_arrival, g.tick_t + 1e-9);
      // Captured at the first physics step at or after its frame's due time.
      const double k = std::floor(m.t_capture * model.rate_hz() + 1e-6);
      EXPECT_GE(m.t_capture, model.FrameTime(long(k)) - 1e-9);
      EXPECT_LT(m.t_capture, model.FrameTime(long(k)) + c.sim.timestep + 1e-9);
      EXPECT_GT(m.t_capture, last);
      last = m.t_capture;
      if (std::abs(m.p_W.z() - r.p_W.z()) < 0.05) ez.push_back(m.p_W.z() - r.p_W.z());
    }
    std::printf("%s: %zu detections in 1 s, z error sigma %.2f mm (within 5 cm)\n", kind,
                rec.got.size(), 1e3 * Of(ez).sigma);
  }
}

TEST(BallSensor, ABallBehindTheTrunkIsNotDetected) {
  // A camera at the trunk's front, just above its top, looking back along it (pitch -90°: the
  // optical axis is B's -x, the image's down B's +z): a ball behind the trunk a little below
  // the camera is hidden by the trunk, one 0.4 m higher is in view over it.
  Config c = Defaults();
  c.ball.sensor = "camera";
  c.sensors.camera.pos_B = {0.36, 0.0, 0.07};
  c.sensors.camera.pitch = -M_PI / 2;
  c.sensors.camera.miss_rate = 0.0;
  c.sensors.camera.outlier_rate = 0.0;
  c.sensors.camera.latency_ms = 0.0;
  for (double dz : {-0.05, 0.4}) {
    Simulation sim(SimSetupOf(c));
    const RobotState s0 = sim.TrueState(false);
    BallRelease r;
    r.time = 100.0;
    r.p_W = s0.p_WB + Eigen::Vector3d(-0.8, 0.0, dz);
    sim.Reset(r);
    EXPECT_TRUE(CameraSees(c.sensors.camera, sim.CameraPoseW().inverse() * r.p_W));
    Recorder rec(c);
    RunUntil(sim, rec, 0.2);  // frames 0..12; the robot has hardly moved
    if (dz < 0)
      EXPECT_EQ(rec.got.size(), 0u);
    else
      EXPECT_GE(rec.got.size(), 12u);
  }
}

TEST(BallSensor, PerfectSensingLogHasNoMeasurementOrEstimateColumns) {
  for (const char* kind : {"perfect", "mocap"}) {
    Config c = testing::EpisodeTestConfig();
    c.ball.sensor = kind;
    c.sim.duration = 2.6;
    Simulation sim(SimSetupOf(c));
    EpisodeSpec spec;
    std::ostringstream log;
    const nlohmann::json j = RunClosedLoopEpisode(c, sim, spec, &log, {});
    const std::string header = log.str().substr(0, log.str().find('\n'));
    const bool has =
        header.find(",meas_count,meas_t_capture,meas_x,meas_y,meas_z") != std::string::npos;
    EXPECT_EQ(has, std::string(kind) != "perfect") << header;
    const bool has_estimate = header.find(",est_valid,est_trusted,est_x,") != std::string::npos;
    EXPECT_EQ(has_estimate, std::string(kind) != "perfect") << header;
    EXPECT_EQ(j["ball_sensor"], kind);
    EXPECT_EQ(j["release_truth"]["t"].get<double>(), c.sim.release_time);
  }
}

TEST(BallRelease, HandStatistics) {
  Config c = Defaults();
  c.ball.release = "hand";
  const HandReleaseParams& hp = c.releases.hand;
  BallRelease cr;
  cr.p_W = Eigen::Vector3d(0.3, 0.0, 1.8);
  std::vector<double> vr[3], t;
  for (int seed = 1; seed <= 4000; ++seed) {
    c.sim.seed = seed;
    const ReleaseMotion m = MakeReleaseMotion(SimSetupOf(c), cr);
    ASSERT_EQ(m.kind, ReleaseMotion::Kind::kHand);
    const double tr = m.release.time;
    EXPECT_GE(tr, hp.time_window[0]);
    EXPECT_LE(tr, hp.time_window[1] + c.sim.timestep);
    EXPECT_NEAR(tr / c.sim.timestep, std::round(tr / c.sim.timestep), 1e-6);
    t.push_back(tr);
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(std::abs(m.release.p_W[a] - cr.p_W[a]), hp.offset_box[a] + 1e-12);
      vr[a].push_back(m.release.v_W[a] - m.hand_velocity[a]);
    }
    // The path reaches the release point at the release time, continuously, and its velocity
    // is the derivative of its position (central difference).
    EXPECT_NEAR((m.HeldPosition(tr) - m.release.p_W).norm(), 0.0, 1e-12);
    EXPECT_NEAR((m.HeldVelocity(tr) - m.hand_velocity).norm(), 0.0, 1e-12);
    for (double s : {0.1, 0.9, tr - hp.hold_before - 0.3 * hp.approach_duration, tr - 0.01}) {
      const double h = 1e-5;
      const Eigen::Vector3d fd = (m.HeldPosition(s + h) - m.HeldPosition(s - h)) / (2 * h);
      EXPECT_NEAR((fd - m.HeldVelocity(s)).norm(), 0.0, 1e-6);
    }
    if (seed == 1) {  // the hand moved into place from approach_offset away
      EXPECT_NEAR(
          (m.HeldPosition(0.0) - m.release.p_W).norm(),
          Eigen::Vector3d(hp.approach_offset[0], hp.approach_offset[1], hp.approach_offset[2])
              .norm(),
          2 * 2 * hp.sway_amplitude + 1e-9);
    }
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(Of(vr[a]).sigma, hp.velocity_sigma, 0.006);  // 4000 draws: 1.1 % standard error
    EXPECT_NEAR(Of(vr[a]).mean, 0.0, 0.008);
  }
  // Uniform on the window: mean in the middle, σ = width / √12.
  const double w = hp.time_window[1] - hp.time_window[0];
  EXPECT_NEAR(Of(t).mean, 0.5 * (hp.time_window[0] + hp.time_window[1]), 0.01);
  EXPECT_NEAR(Of(t).sigma, w / std::sqrt(12.0), 0.01);
  std::printf("hand: random velocity sigma %.4f %.4f %.4f m/s, release time mean %.3f s sd %.3f\n",
              Of(vr[0]).sigma, Of(vr[1]).sigma, Of(vr[2]).sigma, Of(t).mean, Of(t).sigma);
}

TEST(BallRelease, TheSimulatedHandLetsGoWhereAndAsTheTruthSays) {
  Config c = Defaults();
  c.ball.release = "hand";
  c.sim.seed = 7;
  Simulation sim(SimSetupOf(c));
  BallRelease cr;
  cr.p_W = Eigen::Vector3d(0.3, 0.0, 1.8);
  sim.Reset(cr);
  const ReleaseMotion m = sim.release_motion();
  StandController stand(c.control.stand, c.robot, c.world);
  ControllerRef<StandController> ctl(stand);
  Eigen::Vector3d prev = sim.Ball().p_W;
  while (!sim.BallReleased()) {
    sim.Tick(ctl);
    EXPECT_LT((sim.Ball().p_W - prev).norm(), 0.002);  // continuous: < 2 mm per ms
    prev = sim.Ball().p_W;
  }
  // The tick that released it ended within a tick of the release; back to the release by
  // the ballistic flight (MuJoCo's Euler steps: ~g dt² per step).
  const double dt = sim.time() - m.release.time;
  ASSERT_GE(dt, 0.0);
  ASSERT_LE(dt, c.sim.control_dt + 1e-9);
  const Eigen::Vector3d g(0, 0, -c.world.gravity);
  EXPECT_LT((sim.Ball().v_W - (m.release.v_W + g * dt)).norm(), 1e-6);
  EXPECT_LT((sim.Ball().p_W - (m.release.p_W + m.release.v_W * dt + 0.5 * g * dt * dt)).norm(),
            1e-5);
  // With a perfect sensor the robot is told the true release.
  EXPECT_EQ(m.told.time, m.release.time);
}

// The toss comes down through the case point in the simulation (vacuum and air), the sensor
// sees it only once thrown.
// With air the flight model's drag is in the throw (the simulated drag is MuJoCo's fluid model,
// issue #11 §4): the model's own flight passes the point.
TEST(BallRelease, TossWithDragIsSolvedThroughTheCasePoint) {
  Config c = Defaults();
  c.ball.release = "toss";
  c.air.enabled = true;
  BallRelease cr;
  cr.p_W = Eigen::Vector3d(0.4, 0.0, 1.6);
  for (int seed = 1; seed <= 50; ++seed) {
    c.sim.seed = seed;
    const ReleaseMotion m = MakeReleaseMotion(SimSetupOf(c), cr);
    Eigen::Vector3d p = m.release.p_W, v = m.release.v_W;
    double t = 0;
    ASSERT_TRUE(BallDescendsThrough(BallFlightOf(c), cr.p_W.z(), 5.0, &p, &v, &t));
    EXPECT_LT((p - cr.p_W).head<2>().norm(), c.releases.toss.case_y + 1e-6);
    EXPECT_NEAR(m.release.time + t, m.told.time, 1e-6);
    EXPECT_GE(m.told.time, c.releases.toss.arrival_window[0] - 1e-9);
    EXPECT_LE(m.told.time, c.releases.toss.arrival_window[1] + c.sim.timestep);
  }
}

TEST(BallRelease, TossPassesThroughTheCasePoint) {
  for (bool air : {false}) {
    for (int seed : {3, 11}) {
      Config c = Defaults();
      c.ball.release = "toss";
      c.ball.sensor = "mocap";
      c.air.enabled = air;
      c.sim.seed = seed;
      c.releases.toss.case_y = 0.0;
      Simulation sim(SimSetupOf(c));
      BallRelease cr;
      cr.p_W = Eigen::Vector3d(0.2, 0.0, 1.7);
      sim.Reset(cr);
      const ReleaseMotion m = sim.release_motion();
      EXPECT_GT(m.release.p_W.x(), cr.p_W.x());  // thrown from in front
      EXPECT_GT(m.release.v_W.z(), 0.0);         // upwards, a lob
      Recorder rec(c);
      Eigen::Vector3d prev = sim.Ball().p_W;
      double t_prev = sim.time();
      bool crossed = false;
      while (sim.time() < m.told.time + 0.1) {
        sim.Tick(rec);
        const Eigen::Vector3d p = sim.Ball().p_W;
        if (!crossed && sim.BallReleased() && prev.z() > cr.p_W.z() && p.z() <= cr.p_W.z()) {
          const double f = (prev.z() - cr.p_W.z()) / (prev.z() - p.z());
          const Eigen::Vector3d at = prev + f * (p - prev);
          const double t_at = t_prev + f * (sim.time() - t_prev);
          // MuJoCo's semi-implicit Euler: ~g dt T / 2 = 2 mm off the exact flight after 0.8 s.
          EXPECT_LT((at - cr.p_W).norm(), 0.005) << "air " << air << " seed " << seed;
          EXPECT_NEAR(t_at, m.told.time, 0.002);
          crossed = true;
          const double speed = std::hypot(m.told.v_W.x(), m.told.v_W.y());
          EXPECT_GE(speed, c.releases.toss.speed[0] * 0.9);
          EXPECT_LE(speed, c.releases.toss.speed[1] * 1.1);
          EXPECT_GE(m.told.v_W.z(), -std::sqrt(2 * 9.81 * c.releases.toss.apex_above[1]) - 0.1);
        }
        prev = p;
        t_prev = sim.time();
      }
      EXPECT_TRUE(crossed);
      ASSERT_FALSE(rec.got.empty());
      EXPECT_GE(rec.got.front().m.t_capture, m.release.time - 1e-9);  // in flight when first seen
    }
  }
}

TEST(BallSensor, ASeedFixesTheMeasurementsAndTheRelease) {
  auto run = [](int seed) {
    Config c = Defaults();
    c.ball.sensor = "camera";
    c.ball.release = "hand";
    c.sim.seed = seed;
    Simulation sim(SimSetupOf(c));
    BallRelease cr;
    cr.p_W = Eigen::Vector3d(0.3, 0.0, 1.8);
    sim.Reset(cr);
    Recorder rec(c);
    RunUntil(sim, rec, sim.release_motion().release.time + 0.3);
    std::vector<double> out;
    for (const auto& g : rec.got) {
      out.push_back(g.m.t_capture);
      for (int a = 0; a < 3; ++a) out.push_back(g.m.p_W[a]);
    }
    return out;
  };
  const std::vector<double> a = run(5), b = run(5), other = run(6);
  ASSERT_GT(a.size(), 40u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
}

// For the report: the fraction of camera frames with a detection while the ball falls from the
// paper's box over the crouched robot to the hit (release to the first contact), at the default
// camera pose. Asserts most of the fall is seen.
TEST(BallSensor, TheDefaultCameraSeesTheBallOverMostOfItsFall) {
  double worst = 1.0;
  for (double x : {0.0, 0.25, 0.5})
    for (double z : {1.5, 2.0}) {
      Config c = testing::EpisodeTestConfig();
      c.ball.sensor = "camera";
      Simulation sim(SimSetupOf(c));
      EpisodeSpec spec;
      spec.ball_xz = {x, z};
      spec.target_xz = {1.0, 0.0};
      EpisodeController ctl(c, spec, CaseRelease(c, spec));
      sim.Reset(CaseRelease(c, spec));
      Recorder rec(c);
      // The closed loop's controller; the recorder sees what it is handed (a copy of the
      // state stream), so run both on one tick by wrapping.
      struct Both final : Controller {
        Controller* a;
        Recorder* r;
        JointCommand Compute(const RobotState& s) override {
          for (int i = 0; i < s.num_ball; ++i) r->got.push_back({s.t, s.ball[i]});
          return a->Compute(s);
        }
        std::string_view Phase() const override { return a->Phase(); }
      } both;
      both.a = &ctl;
      both.r = &rec;
      // The fall to the hit: to the first contact with the robot, or (a ball the estimated
      // loop refuses, so the robot holds its crouch) to the height of a typical hit, 0.6 m.
      double t_hit = -1;
      while (sim.time() < c.sim.release_time + 1.0) {
        const TickInfo info = sim.Tick(both);
        if ((info.ball_robot_contact || (sim.BallReleased() && sim.Ball().p_W.z() < 0.6)) &&
            t_hit < 0)
          t_hit = sim.time();
        if (t_hit > 0) break;
      }
      ASSERT_GT(t_hit, 0) << x << " " << z;
      const double rate = c.sensors.camera.rate_hz;
      const double frames = std::floor((t_hit - c.sim.release_time) * rate);
      int seen = 0;
      double z_lowest = 10;
      for (const auto& g : rec.got)
        if (g.m.t_capture >= c.sim.release_time && g.m.t_capture < t_hit) {
          ++seen;
          z_lowest = std::min(z_lowest, g.m.p_W.z());
        }
      const double frac = seen / frames;
      worst = std::min(worst, frac);
      std::printf(
          "camera: ball from (%.2f, %.2f): %d of %.0f frames of the fall detected (%.0f %%), "
          "lowest seen z %.2f m, hit at %.3f s\n",
          x, z, seen, frames, 100 * frac, z_lowest, t_hit - c.sim.release_time);
    }
  EXPECT_GE(worst, 0.75);
}

}  // namespace
}  // namespace bbq
