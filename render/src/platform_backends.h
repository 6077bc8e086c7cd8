// The two Platform backends (private): platform_osmesa.cpp and platform_egl.cpp.
#pragma once

#include <memory>

#include "frameplan/render/platform.h"

namespace frameplan::render {

std::unique_ptr<Platform> make_osmesa_platform(const PlatformOptions& options);
std::unique_ptr<Platform> make_egl_platform(const PlatformOptions& options);

}  // namespace frameplan::render
