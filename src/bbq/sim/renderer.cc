#include "bbq/sim/renderer.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "bbq/io/errors.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/offscreen_gl.h"

namespace bbq {
namespace {

constexpr unsigned kGlRgba = 0x1908;          // GL_RGBA = OSMESA_RGBA
constexpr unsigned kGlUnsignedByte = 0x1401;  // GL_UNSIGNED_BYTE

// ffmpeg reading raw RGB frames of w x h from stdin, writing `out` (a temporary name in its
// folder: ffmpeg runs there and gets the bare name, which starts with '.', never with '-').
std::unique_ptr<Process> StartFfmpeg(const AtomicOutput& out, const AtomicOutput& log, int w, int h,
                                     const std::vector<std::string>& output_args) {
  std::vector<std::string> argv = {
      "ffmpeg",   "-y",       "-loglevel", "error", "-f",
      "rawvideo", "-pix_fmt", "rgb24",     "-s",    std::to_string(w) + "x" + std::to_string(h)};
  argv.insert(argv.end(), output_args.begin(), output_args.end());
  argv.push_back(out.temp().filename().string());
  ProcessOptions o;
  o.cwd = out.temp().parent_path().string();
  if (o.cwd.empty()) o.cwd = ".";
  o.stdin_pipe = true;
  o.err = Redirect::File(log.temp().string());
  return std::make_unique<Process>(argv, o);
}

}  // namespace

OffscreenGl::OffscreenGl(const mjModel* m) {
  // RTLD_GLOBAL: MuJoCo's GL loader looks OSMesa up among the loaded libraries.
  for (const char* name : {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
    lib_ = dlopen(name, RTLD_NOW | RTLD_GLOBAL);
    if (lib_) break;
  }
  if (!lib_) throw std::runtime_error("cannot load libOSMesa (install libosmesa6)");
  // The few OSMesa entry points we need (GL/osmesa.h), resolved with dlsym.
  using CreateContextExtFn =
      void* (*)(unsigned format, int depth, int stencil, int accum, void* share);
  auto create = reinterpret_cast<CreateContextExtFn>(dlsym(lib_, "OSMesaCreateContextExt"));
  make_current_ = reinterpret_cast<MakeCurrentFn>(dlsym(lib_, "OSMesaMakeCurrent"));
  destroy_ = reinterpret_cast<DestroyContextFn>(dlsym(lib_, "OSMesaDestroyContext"));
  if (!create || !make_current_ || !destroy_) throw std::runtime_error("libOSMesa lacks symbols");
  ctx_ = create(kGlRgba, 24, 8, 0, nullptr);
  if (!ctx_) throw std::runtime_error("OSMesaCreateContextExt failed");
  // The window buffer only needs to exist; MuJoCo renders to its own offscreen framebuffer.
  buffer_w_ = m->vis.global.offwidth;
  buffer_h_ = m->vis.global.offheight;
  buffer_.resize(static_cast<size_t>(buffer_w_) * buffer_h_ * 4);
  MakeCurrent();
  mjr_defaultContext(&con_);
  mjr_makeContext(m, &con_, mjFONTSCALE_100);
  made_ = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  if (con_.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("no offscreen GL buffer");
}

OffscreenGl::~OffscreenGl() {
  if (made_) {
    if (make_current_) make_current_(ctx_, buffer_.data(), kGlUnsignedByte, buffer_w_, buffer_h_);
    mjr_freeContext(&con_);
  }
  if (ctx_ && destroy_) destroy_(ctx_);
  // The library stays loaded: MuJoCo keeps function pointers into it.
}

void OffscreenGl::MakeCurrent() {
  if (!make_current_(ctx_, buffer_.data(), kGlUnsignedByte, buffer_w_, buffer_h_))
    throw std::runtime_error("OSMesaMakeCurrent failed");
}

struct Renderer::Impl {
  std::unique_ptr<OffscreenGl> gl;
  int width = 0, height = 0;
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  bool made = false;
};

Renderer::Renderer(const Simulation& sim, int width, int height) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  const mjModel* m = sim.handles().m;
  if (width > m->vis.global.offwidth || height > m->vis.global.offheight)
    throw std::runtime_error("video size " + std::to_string(width) + "x" + std::to_string(height) +
                             " exceeds the scene's offscreen buffer " +
                             std::to_string(m->vis.global.offwidth) + "x" +
                             std::to_string(m->vis.global.offheight));
  I.gl = std::make_unique<OffscreenGl>(m);
  I.width = width;
  I.height = height;
  mjv_defaultScene(&I.scn);
  mjv_defaultCamera(&I.cam);
  mjv_defaultOption(&I.opt);
  mjv_makeScene(m, &I.scn, 2000);
  I.made = true;
  // Software GL: shadows and reflections cost most of a frame (~250 ms -> see
  // `bbq sim --video` printout); the side view does not need them.
  I.scn.flags[mjRND_SHADOW] = 0;
  I.scn.flags[mjRND_REFLECTION] = 0;
}

Renderer::~Renderer() {
  Impl& I = *impl_;
  if (I.made) mjv_freeScene(&I.scn);
}

Image Renderer::Render(const Simulation& sim, const CameraView& view) {
  Impl& I = *impl_;
  const Simulation::Handles& h = sim.handles();
  I.cam.type = mjCAMERA_FREE;
  I.cam.lookat[0] = view.lookat_x;
  I.cam.lookat[1] = view.lookat_y;
  I.cam.lookat[2] = view.lookat_z;
  I.cam.distance = view.distance;
  I.cam.azimuth = view.azimuth;
  I.cam.elevation = view.elevation;
  mjv_updateScene(h.m, h.d, &I.opt, nullptr, &I.cam, mjCAT_ALL, &I.scn);
  I.gl->MakeCurrent();
  const mjrRect rect{0, 0, I.width, I.height};
  mjr_render(rect, &I.scn, I.gl->context());
  Image img;
  img.width = I.width;
  img.height = I.height;
  std::vector<unsigned char> raw(static_cast<size_t>(I.width) * I.height * 3);
  mjr_readPixels(raw.data(), nullptr, rect, I.gl->context());
  // GL rows are bottom to top.
  img.rgb.resize(raw.size());
  const size_t row = static_cast<size_t>(I.width) * 3;
  for (int y = 0; y < I.height; ++y)
    std::memcpy(img.rgb.data() + y * row, raw.data() + (I.height - 1 - y) * row, row);
  return img;
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : out_(path), log_(path + ".log"), width_(width), height_(height) {
  // "-r" before "-i -" is the input's frame rate; "-f mp4": the temporary name has no extension.
  ffmpeg_ = StartFfmpeg(out_, log_, width, height,
                        {"-r", std::to_string(fps), "-i", "-", "-c:v", "libx264", "-pix_fmt",
                         "yuv420p", "-preset", "veryfast", "-crf", "23", "-f", "mp4"});
}

VideoWriter::~VideoWriter() = default;  // ~Process waits; the AtomicOutputs remove temporaries

void VideoWriter::Write(const Image& frame) {
  if (!ffmpeg_) throw std::runtime_error("video " + out_.path().string() + " already closed");
  if (frame.width != width_ || frame.height != height_)
    throw std::runtime_error("frame size differs from the video's");
  if (!ffmpeg_->Write(frame.rgb.data(), frame.rgb.size())) {
    const int status = ffmpeg_->Wait();
    throw IoError("ffmpeg stopped while writing " + out_.path().string() + " (exit status " +
                  std::to_string(status) + "): " + LogHead(log_.temp()));
  }
}

void VideoWriter::Close() {
  if (!ffmpeg_) return;
  const int status = ffmpeg_->Wait();
  ffmpeg_.reset();
  if (status != 0)
    throw IoError("ffmpeg failed to write " + out_.path().string() + " (exit status " +
                  std::to_string(status) + "): " + LogHead(log_.temp()));
  out_.Commit();
}

void WriteStripPng(const std::string& path, const std::vector<Image>& frames) {
  if (frames.empty()) throw std::runtime_error("no frames for " + path);
  constexpr int kGap = 4;  // px, white
  const int h = frames[0].height;
  int w = 0;
  for (const Image& f : frames) {
    if (f.height != h) throw std::runtime_error("strip frames differ in height");
    w += f.width;
  }
  w += kGap * (static_cast<int>(frames.size()) - 1);
  std::vector<uint8_t> strip(static_cast<size_t>(w) * h * 3, 255);
  int x0 = 0;
  for (const Image& f : frames) {
    for (int y = 0; y < h; ++y)
      std::memcpy(strip.data() + (static_cast<size_t>(y) * w + x0) * 3,
                  f.rgb.data() + static_cast<size_t>(y) * f.width * 3,
                  static_cast<size_t>(f.width) * 3);
    x0 += f.width + kGap;
  }
  AtomicOutput out(path), log(path + ".log");
  std::unique_ptr<Process> ffmpeg = StartFfmpeg(
      out, log, w, h, {"-i", "-", "-frames:v", "1", "-c:v", "png", "-f", "image2", "-update", "1"});
  const bool fed = ffmpeg->Write(strip.data(), strip.size());
  const int status = ffmpeg->Wait();
  if (status != 0 || !fed)
    throw IoError("ffmpeg failed to write " + path + " (exit status " + std::to_string(status) +
                  "): " + LogHead(log.temp()));
  out.Commit();
}

}  // namespace bbq
