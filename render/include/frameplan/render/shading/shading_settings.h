// ShadingSettings: the knobs of the shading quality groupings (CLAIMS.md SQ, Table 4.3;
// C7, T4.4), built by the renderer when a spec names `shading` (renderer.h):
//   low        the room lit by a light map baked at setup from the static lights (each
//              texel: Lambert x the renderer's attenuation x a soft occlusion by the
//              objects' bounding spheres), plus one directional light; dynamic lights
//              (and static ones on the objects) add diffuse-only per-pixel passes.
//   medium     low + normal mapping (procedural normal/height texture, tangent frame from
//              the dominant axis of the normal), Blinn-Phong specular, volumetric fog
//              (exponential extinction plus each point light's in-scattering along the
//              view ray, integrated in closed form).
//   high       medium with the light map replaced by the per-pixel model for every light
//              (Blinn-Phong with a per-texel gloss and a Schlick-weighted specular), plus
//              screen-space ambient occlusion darkening the base (ambient) pass.
//   very_high  high + HDR (the scene target is RGBA16F, light intensities are not clamped;
//              exposure and the tone map 1 - exp(-exposure c) map it to the output) +
//              parallax occlusion mapping of the height texture.
// All textures are generated procedurally at setup (no binary assets).
#pragma once

namespace frameplan::render {

struct ShadingSettings {
  int light_map_texels = 64;        // per wall edge (low, medium), in [4, 1024]
  float fog_density = 0.006f;       // per world unit (medium and up), in [0, 1]
  float exposure = 1.0f;            // very_high tone mapping, in (0, 1e6]
  float parallax_scale = 0.05f;     // height map depth in texture units, in [0, 0.5]
  int parallax_max_steps = 24;      // at grazing angles (8 head on), in [8, 64]
  // Multiplies every light's colour (very_high: the thesis's "100 000 times brighter"
  // HDR range; tests use up to 1e5), in (0, 1e6].
  float light_intensity = 1.0f;
  // very_high only: the tone-mapped output is RGBA32F instead of RGBA8, so a test can
  // read it back (Renderer::read_float_output) and check it for NaN and inf.
  bool float_output = false;
  // Throws std::invalid_argument naming the field and its range.
  void validate() const;
};

}  // namespace frameplan::render
