// Internal to src/bbq/sim: one headless GL context (OSMesa software GL, loaded at run time with
// dlopen so that nothing links GL unless an image is asked for) with MuJoCo's rendering context
// for a model, drawing into MuJoCo's offscreen framebuffer (<visual><global offwidth
// offheight>). Used by the video Renderer and the ball camera (camera_render.h). A thread has
// one current GL context: every user calls MakeCurrent() before it draws, so several can live
// in one thread (a video and a camera in one episode). Including this header includes mujoco.h.
#pragma once

#include <mujoco/mujoco.h>

#include <vector>

namespace bbq {

class OffscreenGl {
 public:
  // Throws std::runtime_error if OSMesa cannot be loaded or gives no context or no offscreen
  // buffer. Leaves the new context current.
  explicit OffscreenGl(const mjModel* m);
  ~OffscreenGl();
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;

  // Makes this context current in the calling thread (throws std::runtime_error if OSMesa
  // refuses).
  void MakeCurrent();
  mjrContext* context() { return &con_; }

 private:
  using MakeCurrentFn = unsigned char (*)(void*, void*, unsigned, int, int);
  using DestroyContextFn = void (*)(void*);
  void* lib_ = nullptr;
  void* ctx_ = nullptr;
  MakeCurrentFn make_current_ = nullptr;
  DestroyContextFn destroy_ = nullptr;
  std::vector<unsigned char> buffer_;  // OSMesa's window buffer (RGBA); MuJoCo draws offscreen
  int buffer_w_ = 0, buffer_h_ = 0;
  mjrContext con_;
  bool made_ = false;
};

}  // namespace bbq
