#include "frameplan/render/platform.h"

#include <cstdio>
#include <string>

#include "gl_functions.h"
#include "platform_backends.h"

namespace frameplan::render {

std::string_view platform_name(PlatformKind kind) {
  switch (kind) {
    case PlatformKind::kOsmesa:
      return "osmesa";
    case PlatformKind::kEgl:
      return "egl";
  }
  return "unknown";
}

std::optional<PlatformKind> parse_platform(std::string_view name) {
  if (name == "osmesa") return PlatformKind::kOsmesa;
  if (name == "egl") return PlatformKind::kEgl;
  return std::nullopt;
}

PlatformError::PlatformError(PlatformKind kind, const std::string& why)
    : std::runtime_error("platform " + std::string(platform_name(kind)) +
                         " cannot start: " + why),
      kind_(kind) {}

std::string PlatformOptions::validate() const {
  if (gl_major < 1 || gl_minor < 0) return "the GL version must be at least 1.0";
  return "ok";
}

Platform::Platform() : gl_(std::make_unique<gl::Functions>()) {}
Platform::~Platform() = default;

void Platform::load_functions(const PlatformOptions& options) {
  const char* missing = gl::load(*this, *gl_);
  if (missing != nullptr) {
    throw PlatformError(kind(), std::string("GL function ") + missing +
                                    " is not available through GetProcAddress");
  }
  const auto* renderer = reinterpret_cast<const char*>(gl_->GetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(gl_->GetString(GL_VERSION));
  renderer_ = renderer != nullptr ? renderer : "";
  version_ = version != nullptr ? version : "";
  GLint major = 0;
  GLint minor = 0;
  gl_->GetIntegerv(GL_MAJOR_VERSION, &major);
  gl_->GetIntegerv(GL_MINOR_VERSION, &minor);
  gl_major_ = major;
  gl_minor_ = minor;
  if (major * 100 + minor < options.gl_major * 100 + options.gl_minor) {
    throw PlatformError(kind(), "got OpenGL " + std::to_string(major) + "." +
                                    std::to_string(minor) + " (" + version_ + ", " + renderer_ +
                                    "), need " + std::to_string(options.gl_major) + "." +
                                    std::to_string(options.gl_minor) + " core");
  }
}

std::unique_ptr<Platform> create_platform(const PlatformOptions& options) {
  const std::string why = options.validate();
  if (why != "ok") throw std::invalid_argument("platform options: " + why);
  switch (options.kind) {
    case PlatformKind::kOsmesa:
      return make_osmesa_platform(options);
    case PlatformKind::kEgl:
      return make_egl_platform(options);
  }
  throw PlatformError(options.kind, "unknown platform kind");
}

}  // namespace frameplan::render
