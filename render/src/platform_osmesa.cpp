// The OSMesa backend: a GL core context from OSMesaCreateContextAttribs, made current on
// a 1x1 client buffer (the renderer draws into its own FBO, never into that buffer).
#include <GL/osmesa.h>

#include <array>
#include <string>

#include "frameplan/render/platform.h"
#include "platform_backends.h"

namespace frameplan::render {
namespace {

class OsmesaPlatform final : public Platform {
 public:
  explicit OsmesaPlatform(const PlatformOptions& options) {
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              8,
                              OSMESA_ACCUM_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              options.gl_major,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              options.gl_minor,
                              0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context_ == nullptr) {
      throw PlatformError(kind(), "OSMesaCreateContextAttribs gave no context for OpenGL " +
                                      std::to_string(options.gl_major) + "." +
                                      std::to_string(options.gl_minor) +
                                      " core with depth 24 and stencil 8");
    }
    make_current();
    try {
      load_functions(options);
    } catch (...) {
      OSMesaDestroyContext(context_);
      throw;
    }
  }

  ~OsmesaPlatform() override {
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
  }

  PlatformKind kind() const override { return PlatformKind::kOsmesa; }

  void* get_proc_address(const char* name) const override {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
  }

  void make_current() override {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      throw PlatformError(kind(), "OSMesaMakeCurrent failed");
    }
  }

 private:
  OSMesaContext context_ = nullptr;
  std::array<unsigned char, 4> buffer_{};
};

}  // namespace

std::unique_ptr<Platform> make_osmesa_platform(const PlatformOptions& options) {
  return std::make_unique<OsmesaPlatform>(options);
}

}  // namespace frameplan::render
