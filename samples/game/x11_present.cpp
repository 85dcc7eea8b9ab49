#include "x11_present.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/extensions/XShm.h>
#include <sys/ipc.h>
#include <sys/shm.h>

#include <cstring>

// GLFW's X11 native access (glfw3native.h declares these, but with GLFW_EXPOSE_NATIVE_X11 it
// also includes Xrandr's headers, a package this sample does not otherwise need).
extern "C" {
Display* glfwGetX11Display(void);
::Window glfwGetX11Window(GLFWwindow* window);
}

namespace game {

struct ShmPresenter::State {
  Display* display = nullptr;
  ::Window window = 0;
  Visual* visual = nullptr;
  int depth = 0;
  GC gc = nullptr;
  XImage* image = nullptr;
  XShmSegmentInfo shm{};
  bool attached = false;
  uint32_t width = 0, height = 0;

  void release() {
    if (attached) {
      XShmDetach(display, &shm);
      XSync(display, False);
      attached = false;
    }
    if (image) {
      image->data = nullptr;  // the segment is not XImage's to free
      XDestroyImage(image);
      image = nullptr;
    }
    if (shm.shmaddr) {
      shmdt(shm.shmaddr);
      shm.shmaddr = nullptr;
    }
    width = height = 0;
  }
};

namespace {

// XShmAttach fails asynchronously (BadAccess on a remote display): caught by a temporary
// handler instead of Xlib's default, which exits the process.
bool g_x_error = false;
int record_x_error(Display*, XErrorEvent*) {
  g_x_error = true;
  return 0;
}

}  // namespace

ShmPresenter::ShmPresenter(std::unique_ptr<State> s) : s_(std::move(s)) {}

ShmPresenter::~ShmPresenter() {
  if (!s_) return;
  s_->release();
  if (s_->gc) XFreeGC(s_->display, s_->gc);
}

anima::Result<std::unique_ptr<ShmPresenter>> ShmPresenter::create(GLFWwindow* window) {
  auto s = std::make_unique<State>();
  s->display = glfwGetX11Display();
  if (!s->display) return anima::make_error("not an X11 display");
  s->window = glfwGetX11Window(window);
  if (!XShmQueryExtension(s->display)) return anima::make_error("the X server has no MIT-SHM");
  XWindowAttributes wa;
  if (!XGetWindowAttributes(s->display, s->window, &wa)) {
    return anima::make_error("cannot read the window's visual");
  }
  s->visual = wa.visual;
  s->depth = wa.depth;
  if (s->depth != 24 && s->depth != 32) return anima::make_error("the window is not 24-bit");
  if (s->visual->red_mask != 0xff0000 || s->visual->green_mask != 0xff00 ||
      s->visual->blue_mask != 0xff) {
    return anima::make_error("the window's pixels are not BGRX");
  }
  s->gc = XCreateGC(s->display, s->window, 0, nullptr);
  std::unique_ptr<ShmPresenter> p(new ShmPresenter(std::move(s)));
  // A first segment at a small size proves that attaching works on this display.
  if (auto r = p->resize(16, 16); !r) return r.error();
  return p;
}

anima::Result<void> ShmPresenter::resize(uint32_t width, uint32_t height) {
  State& s = *s_;
  s.release();
  s.image = XShmCreateImage(s.display, s.visual, unsigned(s.depth), ZPixmap, nullptr, &s.shm, width,
                            height);
  if (!s.image) return anima::make_error("XShmCreateImage failed");
  if (s.image->bits_per_pixel != 32 || s.image->bytes_per_line != int(width * 4)) {
    s.release();
    return anima::make_error("the X server's images are not 32-bit packed rows");
  }
  s.shm.shmid = shmget(IPC_PRIVATE, size_t(s.image->bytes_per_line) * height, IPC_CREAT | 0600);
  if (s.shm.shmid < 0) {
    s.release();
    return anima::make_error("shmget failed");
  }
  void* addr = shmat(s.shm.shmid, nullptr, 0);
  shmctl(s.shm.shmid, IPC_RMID, nullptr);  // freed once both sides detach
  if (addr == reinterpret_cast<void*>(-1)) {
    s.release();
    return anima::make_error("shmat failed");
  }
  s.shm.shmaddr = s.image->data = static_cast<char*>(addr);
  s.shm.readOnly = False;
  g_x_error = false;
  XErrorHandler previous = XSetErrorHandler(record_x_error);
  const Bool ok = XShmAttach(s.display, &s.shm);
  XSync(s.display, False);
  XSetErrorHandler(previous);
  if (!ok || g_x_error) {
    s.release();
    return anima::make_error("the X server cannot attach shared memory (remote display?)");
  }
  s.attached = true;
  s.width = width, s.height = height;
  return {};
}

anima::Result<void> ShmPresenter::present(std::span<const uint8_t> bgra, uint32_t width,
                                          uint32_t height) {
  if (bgra.size() < size_t(width) * height * 4) return anima::make_error("present: short image");
  if (width != s_->width || height != s_->height) {
    if (auto r = resize(width, height); !r) return r;
  }
  std::memcpy(s_->image->data, bgra.data(), size_t(width) * height * 4);
  XShmPutImage(s_->display, s_->window, s_->gc, s_->image, 0, 0, 0, 0, width, height, False);
  XSync(s_->display, False);
  return {};
}

}  // namespace game
