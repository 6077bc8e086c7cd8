// Features: the numbers a spec implies, as every later stage needs them.
//
// The cost models take features as their inputs and the selector takes them as facts
// (the scene half of the fact database, thesis F1; the other half is load from
// measurements or the models). `facts()` gives them under the names the knowledge
// bases in data/knowledge/ use.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "frameplan/scene/mesh_properties.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::scene {

struct ActiveSubsystem {
  Subsystem subsystem;
  EffectChoice choice;
  bool operator==(const ActiveSubsystem&) const = default;
};

struct Features {
  int static_lights = 0;
  int dynamic_lights = 0;
  int lights = 0;
  std::int64_t polygons_per_object = 0;  // triangles of the chosen mesh
  MeshProperties mesh;                   // of one object (mesh_properties.h)
  int objects = 0;
  // What the objects put on the camera's screen (view_coverage_of, scene/layout.h):
  double visible_objects = 0;  // of them, in view (visible_objects())
  double object_pixels = 0;    // the pixels their bounding spheres cover (object_pixels())
  // The shadow volumes on the screen, summed over lights and casters
  // (volume_coverage_per_light, scene/layout.h): the pixels their faces cover (pixels x
  // fill) and the pixels the casters' extrusions run over (span_px). 0 when the spec
  // calls for no shadows: no volumes are built.
  double volume_pixels = 0;
  double volume_span_px = 0;
  // The casters in the lights' cube maps, summed over lights and casters (the same
  // function): the faces their bounding spheres reach and the texels their discs cover. 0
  // when the spec calls for no shadows.
  double cube_faces = 0;
  double cube_texels = 0;
  std::int64_t polygons = 0;  // polygons_per_object x objects
  int particles = 0;
  std::int64_t pixels = 0;
  double caster_distance = 0;
  double budget_fps = 0;
  double budget_ms = 0;
  std::vector<ActiveSubsystem> active;  // in catalog order; subsystems not called for are absent

  // Scene facts by name: lights, static_lights, dynamic_lights, light_nature (1 when any
  // light is dynamic), caster_distance, objects, particle_count (not `particles`: a knowledge
  // base's output for the particle subsystem already has that name), polygons, pixels.
  std::map<std::string, double> facts() const;
};

// The scene's object layout, one definition for the renderer (render/scene_script.h
// places the objects by it) and the cost models (which count the objects in view):
// every mesh is fitted to a bounding radius of kObjectRadiusShare of the room edge, and
// the `objects` copies sit on a side x side grid (side = ceil(sqrt(objects))) in the plane
// facing the camera around object 0, nearest the grid's centre first.
inline constexpr double kObjectRadiusShare = 0.04;
// Object 0 sits on this diagonal of the room and the scripted camera looks back at it along
// the diagonal (from object 0 towards the camera, not normalised), swinging in yaw only:
// every object is seen from the diagonal's elevation.
inline constexpr std::array<double, 3> kCameraDiagonal = {1.0, 0.35, 0.8};
// That elevation's sine: kCameraDiagonal's y over its length (the height of
// MeshProperties::projected_share's view).
double camera_elevation_sine();
// The grid's spacing in world units: min(2.6 r, 0.8 room / side).
double object_grid_spacing(int objects, double room_size);
// Each copy's offset from object 0 in spacings (right, up), object 0's (0, 0) first.
std::vector<std::pair<double, double>> object_grid_offsets(int objects);

// Objects in the camera's view, averaged over its swing (ViewCoverage::in_view): each by
// the share of its bounding sphere's surface between the view's side planes. A test
// renders the layout with the renderer's camera and pins the two together
// (tests/render/visible_objects_test.cpp).
double visible_objects(const SceneSpec& spec);

// The pixels the objects' bounding spheres cover, averaged over the swing, overlaps counted
// each time (ViewCoverage::sphere_screens x pixels): every object's fragments are
// rasterized and depth-tested in every geometry pass, the walls' behind them too.
double object_pixels(const SceneSpec& spec);

// Throws SpecError when the mesh is an OBJ file that cannot be read.
// `mesh` comes from the built-in table or is computed from the OBJ file.
Features features(const SceneSpec& spec);

// Triangles in an OBJ file: each `f` line with n vertices counts n - 2. Throws SpecError
// naming the file and line for a face with fewer than three vertices.
std::int64_t count_obj_triangles(const std::string& path);

}  // namespace frameplan::scene
