// Reflection/refraction groupings (CLAIMS.md RR, Table 4.7; C9, T4.8), built by the
// renderer when a spec names `reflection` (renderer.h). The reflective object is a
// sphere, by default of 0.75 x the objects' bounding radius, 40% of the way from object 0
// to the camera of frame 0 and 1.6 radii to the camera's right (clear of the objects'
// plane), drawn after the lighting passes:
//   low     environment mapping from a static cube map rendered on the GPU once at
//           setup (the scene with the lights of frame 0).
//   medium  a dynamic cube map rendered each frame on the CPU by the multithreaded
//           software renderer (reflection/cpu_cube_renderer.h) and uploaded with
//           glTexSubImage2D, so the GPU renders no cube faces.
//   high    a dynamic cube map rendered on the GPU each frame (six faces, every light)
//           + refraction + Schlick Fresnel + chromatic dispersion (one refraction index
//           per colour channel).
// The cube faces show the room and the objects lit by every light (ambient + Lambert
// with the renderer's attenuation), not the sphere itself.
#pragma once

#include <optional>

#include <glm/vec3.hpp>

namespace frameplan::render {

struct ReflectionSettings {
  int cube_face_size = 128;              // texels per face edge, in [8, 2048]
  int cpu_threads = 2;                   // medium: CPU renderer threads, in [1, 64]
  std::optional<glm::vec3> centre;       // of the sphere; default beside object 0
  float radius = 0;                      // 0: 0.75 x the objects' radius; else > 0
  float refraction_index = 1.5f;         // high (green; red and blue +- dispersion), [1, 3]
  float dispersion = 0.03f;              // high, in [0, 0.5]
  // Throws std::invalid_argument naming the field and its range.
  void validate() const;
};

}  // namespace frameplan::render
