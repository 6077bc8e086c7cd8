#include "gl_functions.h"

#include "frameplan/render/platform.h"

namespace frameplan::render::gl {

const char* load(const Platform& platform, Functions& out) {
#define FRAMEPLAN_GL_LOAD(type, name)                                   \
  out.name = reinterpret_cast<type>(platform.get_proc_address("gl" #name)); \
  if (out.name == nullptr) return "gl" #name;
  FRAMEPLAN_GL_FUNCTIONS(FRAMEPLAN_GL_LOAD)
#undef FRAMEPLAN_GL_LOAD
  return nullptr;
}

}  // namespace frameplan::render::gl
