// Platform: a headless OpenGL 4.5 core context and the GL function table loaded from it.
//
// Two backends (docs/design.md decision 1): OSMesa (the default; Mesa 22.3's llvmpipe on
// Debian 12) and EGL without a window system (EGL_MESA_platform_surfaceless, falling back
// to the first EGL_EXT_platform_device device, so an NVIDIA GPU works where there is
// one). Each gives a GL 4.5 core context; rendering goes to framebuffer objects with
// depth 24 and stencil 8 (the renderer makes them), never to a window. Every GL function
// the renderer uses is loaded once, through the platform's own GetProcAddress, into one
// table (gl::Functions, private to render/src).
//
// A platform that cannot start throws PlatformError naming the platform and the reason;
// the CLI turns it into exit status 1. Use:
//
//   std::unique_ptr<Platform> p = create_platform(PlatformKind::kEgl);
//   std::cout << p->renderer();  // "llvmpipe (LLVM 15.0.6, 256 bits)"
//
// One platform per thread; its context is current on the creating thread.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace frameplan::render {

namespace gl {
struct Functions;  // render/src/gl_functions.h
}

enum class PlatformKind { kOsmesa, kEgl };

// "osmesa", "egl".
std::string_view platform_name(PlatformKind kind);
std::optional<PlatformKind> parse_platform(std::string_view name);

class PlatformError : public std::runtime_error {
 public:
  PlatformError(PlatformKind kind, const std::string& why);
  PlatformKind kind() const { return kind_; }

 private:
  PlatformKind kind_;
};

struct PlatformOptions {
  PlatformKind kind = PlatformKind::kOsmesa;
  // The context version asked for; the renderer needs 4.5 (the default).
  int gl_major = 4;
  int gl_minor = 5;
  // "" or "ok"; otherwise what is wrong.
  std::string validate() const;
};

class Platform {
 public:
  virtual ~Platform();
  Platform(const Platform&) = delete;
  Platform& operator=(const Platform&) = delete;

  virtual PlatformKind kind() const = 0;
  // The platform's GetProcAddress (OSMesaGetProcAddress or eglGetProcAddress).
  virtual void* get_proc_address(const char* name) const = 0;
  // Makes the context current on the calling thread again (it is current after creation).
  virtual void make_current() = 0;

  // The loaded function table (valid while the platform lives).
  const gl::Functions& gl() const { return *gl_; }
  const std::string& renderer() const { return renderer_; }  // GL_RENDERER
  const std::string& version() const { return version_; }    // GL_VERSION
  int gl_major() const { return gl_major_; }
  int gl_minor() const { return gl_minor_; }

 protected:
  Platform();
  // Backends call this once their context is current: loads the table, reads the
  // version and renderer strings, throws PlatformError if a function is missing or the
  // version is below the one asked for.
  void load_functions(const PlatformOptions& options);

 private:
  std::unique_ptr<gl::Functions> gl_;
  std::string renderer_;
  std::string version_;
  int gl_major_ = 0;
  int gl_minor_ = 0;
};

// Throws std::invalid_argument for invalid options and PlatformError when the platform
// cannot start.
std::unique_ptr<Platform> create_platform(const PlatformOptions& options);
inline std::unique_ptr<Platform> create_platform(PlatformKind kind) {
  PlatformOptions o;
  o.kind = kind;
  return create_platform(o);
}

}  // namespace frameplan::render
