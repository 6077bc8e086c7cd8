// The EGL backend: a display without a window system, EGL_MESA_platform_surfaceless
// first, else the first device of EGL_EXT_platform_device; a configless (or pbuffer
// config) GL core context made current with no surface (EGL_KHR_surfaceless_context).
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <string>
#include <string_view>

#include "frameplan/render/platform.h"
#include "platform_backends.h"

namespace frameplan::render {
namespace {

bool has_extension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view all(list);
  std::size_t pos = 0;
  while ((pos = all.find(name, pos)) != std::string_view::npos) {
    const std::size_t end = pos + name.size();
    const bool starts = pos == 0 || all[pos - 1] == ' ';
    const bool ends = end == all.size() || all[end] == ' ';
    if (starts && ends) return true;
    pos = end;
  }
  return false;
}

std::string egl_error_name(EGLint error) {
  switch (error) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(error);
  }
}

// Displays are per process (eglGetPlatformDisplayEXT returns the same one each time) and
// eglTerminate would end every context on one, including other platforms'. So a display,
// once initialised, stays so until the process exits; each platform destroys only its
// context. (This also keeps Mesa's EGL driver loaded, so leak checkers can see its
// process-lifetime state as reachable.)

class EglPlatform final : public Platform {
 public:
  explicit EglPlatform(const PlatformOptions& options) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr || !has_extension(client, "EGL_EXT_platform_base")) {
      throw PlatformError(kind(), "EGL has no EGL_EXT_platform_base (eglGetPlatformDisplayEXT)");
    }
    std::string tried;
    if (has_extension(client, "EGL_MESA_platform_surfaceless")) {
      display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY,
                                      nullptr);
      if (!initialize()) {
        tried += "surfaceless display: " + egl_error_name(eglGetError()) + "; ";
        display_ = EGL_NO_DISPLAY;
      }
    } else {
      tried += "no EGL_MESA_platform_surfaceless; ";
    }
    if (display_ == EGL_NO_DISPLAY && has_extension(client, "EGL_EXT_platform_device")) {
      auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(
          eglGetProcAddress("eglQueryDevicesEXT"));
      EGLDeviceEXT device = nullptr;
      EGLint count = 0;
      if (query_devices != nullptr && query_devices(1, &device, &count) && count > 0) {
        display_ = get_platform_display(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
        if (!initialize()) {
          tried += "device display: " + egl_error_name(eglGetError()) + "; ";
          display_ = EGL_NO_DISPLAY;
        }
      } else {
        tried += "no EGL device; ";
      }
    }
    if (display_ == EGL_NO_DISPLAY) {
      throw PlatformError(kind(), "no headless EGL display (" + tried + ")");
    }
    try {
      create_context(options);
      make_current();
      load_functions(options);
    } catch (...) {
      release();
      throw;
    }
  }

  ~EglPlatform() override { release(); }

  PlatformKind kind() const override { return PlatformKind::kEgl; }

  void* get_proc_address(const char* name) const override {
    return reinterpret_cast<void*>(eglGetProcAddress(name));
  }

  void make_current() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      throw PlatformError(kind(), "eglMakeCurrent without a surface failed: " +
                                      egl_error_name(eglGetError()));
    }
  }

 private:
  bool initialize() {
    if (display_ == EGL_NO_DISPLAY) return false;
    EGLint major = 0;
    EGLint minor = 0;
    return eglInitialize(display_, &major, &minor) == EGL_TRUE;
  }

  void create_context(const PlatformOptions& options) {
    const char* extensions = eglQueryString(display_, EGL_EXTENSIONS);
    if (!has_extension(extensions, "EGL_KHR_surfaceless_context")) {
      throw PlatformError(kind(), "the EGL display lacks EGL_KHR_surfaceless_context");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      throw PlatformError(kind(), "eglBindAPI(EGL_OPENGL_API) failed: " +
                                      egl_error_name(eglGetError()));
    }
    EGLConfig config = nullptr;  // EGL_NO_CONFIG_KHR
    if (!has_extension(extensions, "EGL_KHR_no_config_context") &&
        !has_extension(extensions, "EGL_MESA_configless_context")) {
      const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                          EGL_OPENGL_BIT, EGL_NONE};
      EGLint count = 0;
      if (!eglChooseConfig(display_, config_attributes, &config, 1, &count) || count == 0) {
        throw PlatformError(kind(), "no EGL config renders OpenGL");
      }
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         options.gl_major,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         options.gl_minor,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attributes);
    if (context_ == EGL_NO_CONTEXT) {
      throw PlatformError(kind(), "eglCreateContext gave no context for OpenGL " +
                                      std::to_string(options.gl_major) + "." +
                                      std::to_string(options.gl_minor) +
                                      " core: " + egl_error_name(eglGetError()));
    }
  }

  void release() {
    if (display_ == EGL_NO_DISPLAY) return;
    if (context_ != EGL_NO_CONTEXT) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display_, context_);
      context_ = EGL_NO_CONTEXT;
    }
    display_ = EGL_NO_DISPLAY;
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<Platform> make_egl_platform(const PlatformOptions& options) {
  return std::make_unique<EglPlatform>(options);
}

}  // namespace frameplan::render
