// Headless rendering of a Simulation (OSMesa software GL, loaded at run time with dlopen so
// that nothing links GL unless a video is asked for) and an MP4/PNG writer that pipes raw RGB
// frames to ffmpeg (started with an argument vector in the file's folder, no shell; it writes
// a temporary name that is renamed when the file is complete). Without a Renderer, no GL is
// touched.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bbq/io/atomic_file.h"
#include "bbq/io/process.h"
#include "bbq/sim/simulation.h"

namespace bbq {

// An RGB image, 3 bytes per pixel, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

// Side view (camera on -y looking at +y, x to the right) following the scene's action area.
struct CameraView {
  double lookat_x = 0.5, lookat_y = 0.0, lookat_z = 0.5;  // m
  double distance = 2.8;                                  // m
  double azimuth = 90.0;                                  // deg (MuJoCo free camera)
  double elevation = -8.0;                                // deg
};

class Renderer {
 public:
  // Throws std::runtime_error if OSMesa cannot be loaded or the size exceeds the scene's
  // offscreen buffer (<visual><global offwidth offheight> in models/aliengo/scene.xml).
  Renderer(const Simulation& sim, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Image Render(const Simulation& sim, const CameraView& view = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Pipes frames to `ffmpeg` (H.264 MP4, yuv420p). Throws IoError if ffmpeg cannot be started
// (StartError) or if it stops or fails in Write and Close (with its first lines of stderr). The
// file appears at `path` only after a successful Close(); dropped before, nothing is left.
class VideoWriter {
 public:
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();
  void Write(const Image& frame);
  void Close();

 private:
  AtomicOutput out_;
  AtomicOutput log_;  // ffmpeg's stderr, quoted in errors, never kept
  std::unique_ptr<Process> ffmpeg_;
  int width_, height_;
};

// Frames side by side (same height) with a 4-pixel white gap, written as PNG through ffmpeg.
// Throws IoError as VideoWriter; the file is complete or not there.
void WriteStripPng(const std::string& path, const std::vector<Image>& frames);

}  // namespace bbq
