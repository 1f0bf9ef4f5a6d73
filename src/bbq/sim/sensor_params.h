// Ball sensors (config section `sensors`; ball.sensor picks one, model/params.h). Pure structs:
// the sensor models themselves live in sim/ (they need the true ball), the estimator that reads
// their measurements in estimate/ (it must run on hardware too).
//
// mocap: an external motion-capture system: every period, the ball centre with isotropic
// Gaussian noise σ, delivered `latency` later; a frame is lost with probability dropout (the
// marker occluded), in runs of dropout_run frames on average.
//
// camera: a camera fixed to the trunk, looking out of the trunk top. Its frame C (OpenCV's:
// z along the optical axis, x right, y down in the image) is placed in the trunk frame B by
// position pos_B and the rotation R_BC = Ry(pitch) · R_up, where R_up turns C's optical axis
// onto B's +z (straight up) with the image's x along B's −y; pitch tilts the axis forward
// (positive about B's y, towards +x). The detection of a ball at range Z (depth along the
// optical axis) has, per axis of C:
//   lateral (x, y): σ = pixel_sigma · Z / f,  f = (width / 2) / tan(hfov / 2) pixels
//                   (pixel_sigma = 0.5 px at 640 px, hfov 87°: 2.1 mm at 1 m);
//   depth (z):      σ = depth_sigma_1m · Z²  (stereo depth: σ_Z = Z² σ_d / (f b), the RMS
//                   model of Intel's RealSense D400 datasheet; 4 mm at 1 m from a ball fit
//                   over many pixels);
// no detection when the ball centre is outside the field of view, nearer than min_range, or
// the line of sight from the camera to the ball crosses a robot body; otherwise missed with
// probability miss_rate and, if detected, replaced by an outlier (uniform within
// outlier_range m of the true position) with probability outlier_rate.
#pragma once

#include <array>

namespace bbq {

struct MocapParams {
  double rate_hz = 200.0;    // Hz
  double latency_ms = 5.0;   // ms
  double sigma = 0.001;      // m, per axis
  double dropout = 0.01;     // -, probability that a frame starts a dropout
  double dropout_run = 3.0;  // frames, mean length of a dropout

  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, 1.0, 2000.0, "Hz");
    v("latency_ms", latency_ms, 0.0, 500.0, "ms");
    v("sigma", sigma, 0.0, 0.1, "m");
    v("dropout", dropout, 0.0, 0.5, "-");
    v("dropout_run", dropout_run, 1.0, 100.0, "frames");
  }
};

struct CameraParams {
  // Chosen so that the camera sees a ball falling over the crouched robot from the paper's box
  // (x 0-0.5 m, z 1.5-2.0 m) over most of its fall: 81-88 % of the frames from the release to
  // the hit have a detection (the 5 % misses included), down to 0.69-0.93 m
  // (tests/sim/ball_sensor_test.cc); the first guess (0.28 m, 0.35 rad) never saw a ball at x = 0.
  std::array<double, 3> pos_B = {0.10, 0.0, 0.06};  // m, optical centre in the trunk frame
  double pitch = 0.15;            // rad, optical axis tilted forward from straight up
  double hfov_deg = 87.0;         // deg, horizontal field of view (D435-like)
  double vfov_deg = 58.0;         // deg, vertical field of view
  int width = 160, height = 106;  // px, image of camera_render (the model scales to 640 px)
  double rate_hz = 60.0;          // Hz
  double latency_ms = 30.0;       // ms, exposure to controller
  double pixel_sigma = 0.5;       // px at 640 px width
  double depth_sigma_1m = 0.004;  // m at 1 m range, ∝ range²
  double min_range = 0.1;         // m
  double miss_rate = 0.05;        // -
  double outlier_rate = 0.01;     // -
  double outlier_range = 0.5;     // m

  template <class V>
  void visit(V& v) {
    v("pos_B", pos_B, -2.0, 2.0, "m");
    v("pitch", pitch, -1.6, 1.6, "rad");
    v("hfov_deg", hfov_deg, 1.0, 170.0, "deg");
    v("vfov_deg", vfov_deg, 1.0, 170.0, "deg");
    v("width", width, 16, 4096, "px");
    v("height", height, 16, 4096, "px");
    v("rate_hz", rate_hz, 1.0, 1000.0, "Hz");
    v("latency_ms", latency_ms, 0.0, 500.0, "ms");
    v("pixel_sigma", pixel_sigma, 0.0, 20.0, "px");
    v("depth_sigma_1m", depth_sigma_1m, 0.0, 0.5, "m");
    v("min_range", min_range, 0.0, 10.0, "m");
    v("miss_rate", miss_rate, 0.0, 1.0, "-");
    v("outlier_rate", outlier_rate, 0.0, 1.0, "-");
    v("outlier_range", outlier_range, 0.0, 10.0, "m");
  }
};

struct SensorParams {
  MocapParams mocap;
  CameraParams camera;

  template <class V>
  void visit(V& v) {
    v.section("mocap", mocap);
    v.section("camera", camera);
  }
};

}  // namespace bbq
