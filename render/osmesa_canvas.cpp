#include "render/osmesa_canvas.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace amm {

namespace {

// OSMesa keeps process-wide state (the gallium screen, the state-tracker manager) that
// is set up by the first context; creation and destruction are serialized.
std::mutex& osmesa_mutex() {
  static std::mutex m;
  return m;
}

// Which canvas (by a never-reused id) has its context current in this thread. Mesa keeps
// the current context per thread; ids instead of addresses so that a new canvas at a
// freed canvas's address is never mistaken for current.
thread_local std::uint64_t tl_current = 0;
std::atomic<std::uint64_t> g_next_id{1};

const char* gl_error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    default: return "unknown GL error";
  }
}

void check_gl(const char* what) {
  const GLenum e = glGetError();
  if (e == GL_NO_ERROR) return;
  while (glGetError() != GL_NO_ERROR) {
  }
  throw RenderError(std::string("OSMesa canvas: ") + what + " failed: " + gl_error_name(e) + " (0x" + [&] {
    char b[16];
    std::snprintf(b, sizeof b, "%04x", static_cast<unsigned>(e));
    return std::string(b);
  }() + ")");
}

class OsmesaCanvas final : public Canvas {
 public:
  explicit OsmesaCanvas(const CanvasDef& def) : id_(g_next_id.fetch_add(1)) {
    check_size(def.width, def.height);
    if (def.antialias == AntiAlias::supersample && def.samples >= 4)
      factor_ = std::clamp(static_cast<int>(std::floor(std::sqrt(static_cast<double>(def.samples)) + 1e-9)), 1, 4);
    {
      std::lock_guard<std::mutex> lock(osmesa_mutex());
      ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
    }
    if (!ctx_)
      throw RenderError(
          "OSMesaCreateContextExt failed: cannot create a software OpenGL context "
          "(is libosmesa6 with Mesa's llvmpipe/softpipe driver installed?)");
    try {
      w_ = def.width;
      h_ = def.height;
      buffer_.assign(internal_bytes(w_, h_), 0);
      make_current(true);
      GLint max_w = 0, max_h = 0;
      OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_w);
      OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_h);
      max_w_ = max_w;
      max_h_ = max_h;
      check_driver_size(w_, h_);
      const GLubyte* r = glGetString(GL_RENDERER);
      renderer_ = r ? reinterpret_cast<const char*>(r) : "unknown renderer";
      init_state();
      if (def.antialias == AntiAlias::multisample) setup_fbo(def.samples);
    } catch (...) {
      release();
      throw;
    }
  }

  ~OsmesaCanvas() override { release(); }

  std::string backend_name() const override {
    std::string aa = "no anti-aliasing";
    if (factor_ > 1) aa = std::to_string(factor_) + "x" + std::to_string(factor_) + " supersampling";
    if (fbo_) aa = std::to_string(samples_) + "x multisampling";
    return "osmesa (" + renderer_ + "), " + aa;
  }
  int width() const override { return w_; }
  int height() const override { return h_; }
  int samples() const override { return fbo_ ? samples_ : factor_ * factor_; }

  void resize(int width, int height) override {
    if (width == w_ && height == h_) return;
    check_size(width, height);
    check_driver_size(width, height);
    // Bind the new buffer before the old one is freed: Mesa may still write to the bound
    // buffer when the binding changes.
    std::vector<std::uint8_t> fresh(internal_bytes(width, height), 0);
    w_ = width;
    h_ = height;
    fresh.swap(buffer_);
    make_current(true);
    fresh = {};
    if (fbo_) {
      glBindRenderbuffer(GL_RENDERBUFFER, rbo_);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, w_, h_);
      check_gl("glRenderbufferStorageMultisample (resize)");
    }
    set_projection();
    apply_clip();
  }

  void clear(Color c) override {
    make_current();
    glDisable(GL_SCISSOR_TEST);
    glClearColor(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, c.a / 255.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    apply_clip();
    check_gl("glClear");
  }

  void set_clip(const std::optional<PixelRect>& rect) override {
    clip_ = rect;
    make_current();
    apply_clip();
  }

  void draw_triangles(std::span<const Vertex> v) override {
    const std::size_t n = v.size() - v.size() % 3;
    if (n == 0) return;
    make_current();
    // Opaque batches skip blending (llvmpipe then never reads the destination).
    bool opaque = true;
    for (std::size_t i = 0; i < n && opaque; ++i) opaque = v[i].c.a == 255;
    if (opaque != !blending_) {
      if (opaque)
        glDisable(GL_BLEND);
      else
        glEnable(GL_BLEND);
      blending_ = !opaque;
    }
    glVertexPointer(2, GL_FLOAT, sizeof(Vertex), &v[0].p.x);
    glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(Vertex), &v[0].c.r);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(n));
    check_gl("glDrawArrays");
  }

  Image read_pixels() override {
    make_current();
    if (fbo_) {
      // Resolve the multisampled buffer into the OSMesa buffer (framebuffer 0).
      glDisable(GL_SCISSOR_TEST);
      glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
      glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
      check_gl("glBlitFramebuffer (multisample resolve)");
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    Image img;
    img.width = w_;
    img.height = h_;
    img.bgr.resize(static_cast<std::size_t>(w_) * h_ * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (factor_ == 1) {
      glReadPixels(0, 0, w_, h_, GL_BGR, GL_UNSIGNED_BYTE, img.bgr.data());
      check_gl("glReadPixels");
    } else {
      // Supersampled: read the large picture, average k x k blocks (INTER_AREA), drop alpha.
      const int iw = w_ * factor_, ih = h_ * factor_;
      scratch_.resize(static_cast<std::size_t>(iw) * ih * 4);
      glReadPixels(0, 0, iw, ih, GL_RGBA, GL_UNSIGNED_BYTE, scratch_.data());
      check_gl("glReadPixels");
      const cv::Mat big(ih, iw, CV_8UC4, scratch_.data());
      cv::resize(big, small_, cv::Size(w_, h_), 0, 0, cv::INTER_AREA);
      cv::Mat out(h_, w_, CV_8UC3, img.bgr.data());
      cv::cvtColor(small_, out, cv::COLOR_RGBA2BGR);
    }
    if (fbo_) glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    apply_clip();
    // GL's first row is the bottom one; images start at the top.
    const std::size_t row = static_cast<std::size_t>(w_) * 3;
    for (int top = 0, bottom = h_ - 1; top < bottom; ++top, --bottom)
      std::swap_ranges(img.bgr.begin() + static_cast<std::ptrdiff_t>(top * row),
                       img.bgr.begin() + static_cast<std::ptrdiff_t>((top + 1) * row),
                       img.bgr.begin() + static_cast<std::ptrdiff_t>(bottom * row));
    return img;
  }

 private:
  static void check_size(int w, int h) {
    if (w <= 0 || h <= 0 || w > 32768 || h > 32768)
      throw RenderError("OSMesa canvas: bad size " + std::to_string(w) + "x" + std::to_string(h) +
                        " (each side must be 1..32768 px)");
  }

  std::size_t internal_bytes(int w, int h) const {
    return static_cast<std::size_t>(w) * factor_ * static_cast<std::size_t>(h) * factor_ * 4;
  }

  void check_driver_size(int w, int h) const {
    const int iw = w * factor_, ih = h * factor_;
    if ((max_w_ > 0 && iw > max_w_) || (max_h_ > 0 && ih > max_h_))
      throw RenderError("OSMesa canvas: " + std::to_string(w) + "x" + std::to_string(h) +
                        (factor_ > 1 ? " (drawn at " + std::to_string(iw) + "x" + std::to_string(ih) + ")" : "") +
                        " exceeds the driver's maximum of " + std::to_string(max_w_) + "x" + std::to_string(max_h_));
  }

  void make_current(bool force = false) {
    if (!force && tl_current == id_) return;
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, w_ * factor_, h_ * factor_))
      throw RenderError("OSMesaMakeCurrent failed for a " + std::to_string(w_ * factor_) + "x" +
                        std::to_string(h_ * factor_) + " RGBA buffer");
    tl_current = id_;
  }

  void set_projection() {
    glViewport(0, 0, w_ * factor_, h_ * factor_);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    // Pixel coordinates, origin top-left, y down (the framebuffer's row 0 is the bottom).
    glOrtho(0, w_, h_, 0, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    check_gl("projection set-up");
  }

  void init_state() {
    set_projection();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_LIGHTING);
    glDisable(GL_TEXTURE_2D);
    glEnable(GL_BLEND);
    blending_ = true;
    // Source-over for colour; alpha accumulates coverage (unused by read-back).
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    check_gl("state set-up");
  }

  void setup_fbo(int requested) {
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    while (glGetError() != GL_NO_ERROR) {
    }
    const int samples = std::min(std::max(requested, 0), static_cast<int>(max_samples));
    if (samples < 2) return;
    glGenFramebuffers(1, &fbo_);
    glGenRenderbuffers(1, &rbo_);
    glBindRenderbuffer(GL_RENDERBUFFER, rbo_);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w_, h_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo_);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    const bool ok = glGetError() == GL_NO_ERROR && status == GL_FRAMEBUFFER_COMPLETE;
    if (!ok) {  // draw without multisampling
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glDeleteFramebuffers(1, &fbo_);
      glDeleteRenderbuffers(1, &rbo_);
      fbo_ = rbo_ = 0;
      while (glGetError() != GL_NO_ERROR) {
      }
      return;
    }
    GLint got = 0;
    glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_SAMPLES, &got);
    samples_ = got > 0 ? got : samples;
    glEnable(GL_MULTISAMPLE);
    check_gl("multisample framebuffer set-up");
  }

  void apply_clip() {
    if (!clip_) {
      glDisable(GL_SCISSOR_TEST);
      return;
    }
    const int x0 = std::clamp(clip_->x, 0, w_), y0 = std::clamp(clip_->y, 0, h_);
    const int x1 = std::clamp(clip_->right(), 0, w_), y1 = std::clamp(clip_->bottom(), 0, h_);
    const int f = factor_;
    glEnable(GL_SCISSOR_TEST);
    glScissor(x0 * f, (h_ - y1) * f, std::max(0, x1 - x0) * f, std::max(0, y1 - y0) * f);
  }

  void release() noexcept {
    if (!ctx_) return;
    try {
      make_current();
      if (fbo_) {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glDeleteFramebuffers(1, &fbo_);
        glDeleteRenderbuffers(1, &rbo_);
      }
    } catch (...) {
    }
    std::lock_guard<std::mutex> lock(osmesa_mutex());
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);  // unbind before destroying
    tl_current = 0;
    OSMesaDestroyContext(ctx_);
    ctx_ = nullptr;
  }

  const std::uint64_t id_;
  OSMesaContext ctx_ = nullptr;
  int factor_ = 1;                     // supersampling: the buffer is factor_ times larger each way
  std::vector<std::uint8_t> buffer_;   // RGBA, OSMesa's framebuffer 0
  std::vector<std::uint8_t> scratch_;  // supersampled read-back
  cv::Mat small_;
  int w_ = 0, h_ = 0;
  int max_w_ = 0, max_h_ = 0;
  int samples_ = 0;
  bool blending_ = true;
  GLuint fbo_ = 0, rbo_ = 0;
  std::optional<PixelRect> clip_;
  std::string renderer_;
};

}  // namespace

std::unique_ptr<Canvas> make_osmesa_canvas(const CanvasDef& def) { return std::make_unique<OsmesaCanvas>(def); }

}  // namespace amm
