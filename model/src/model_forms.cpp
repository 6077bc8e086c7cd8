#include "frameplan/model/model_forms.h"

#include <algorithm>
#include <string_view>

namespace frameplan::model {
namespace {

// Whose forms a row is: a variant's own (kOwn: the forms of an exact id, else of the longest
// prefix ending in '.' that the id starts with, else the default row's, ""), or forms added
// to a variant's own (kAlso: exact ids, separated by spaces).
enum Applies { kOwn, kAlso };

struct FormRow {
  Applies applies;
  const char* variants;
  const char* name;
  const char* terms;  // basis terms separated by spaces (basis.h: parse_basis_term)
  const char* rationale;
};

// Every candidate form, in the order the fit tries them within a variant.
constexpr FormRow kForms[] = {
    {kOwn, "frame.base", "passes", "1 polygons pixels lights*polygons lights*pixels",
     "ambient pass plus one additive pass per light over geometry and screen"},
    {kOwn, "frame.base", "fill-bound", "1 pixels lights*pixels",
     "fragment work dominates"},
    {kOwn, "frame.base", "passes+overhead", "1 polygons pixels lights lights*polygons lights*pixels",
     "with a fixed cost per light pass"},
    {kOwn, "frame.base", "drawn passes", "1 raster_triangles pixels lights*raster_triangles lights*pixels",
     "as passes, the geometry counted past culling: back faces of a closed mesh are "
     "culled (half its faces), an open mesh is drawn two-sided (every face)"},
    {kOwn, "frame.base", "drawn passes, in view",
     "1 raster_triangles visible_triangles pixels lights*raster_triangles lights*visible_triangles "
     "lights*pixels",
     "as drawn passes, each pass's triangles split: every object's vertices are shaded, "
     "only the objects in the camera's view reach the rasterizer (the rest are clipped)"},
    {kOwn, "frame.base", "drawn passes, in view, covered",
     "1 raster_triangles visible_triangles pixels object_pixels lights*raster_triangles "
     "lights*visible_triangles lights*pixels lights*object_pixels",
     "as drawn passes, in view, with the objects' own fragments rasterized and "
     "depth-tested in every pass on top of the screen's"},
    {kOwn, "frame.base", "drawn passes, in view, filled",
     "1 raster_triangles visible_triangles pixels object_fill lights*raster_triangles "
     "lights*visible_triangles lights*pixels lights*object_fill",
     "as drawn passes, in view, covered, with the objects' fragments those their "
     "silhouettes fill (a share of the bounding disc that depends on the mesh: "
     "scene::MeshProperties::projected_share)"},
    {kOwn, "frame.base", "clipped passes, in view, filled",
     "1 polygons visible_triangles pixels object_fill lights*polygons lights*visible_triangles lights*pixels "
     "lights*object_fill",
     "as drawn passes, in view, filled, every object's faces counted in every pass, "
     "culled or not: llvmpipe shades an object's vertices and clips its triangles "
     "before it culls back faces, and an object out of view costs per face whatever "
     "its mesh (measured: 8.2 ns per face and pass for all four meshes, "
     "data/sweeps/objects_offscreen.json)"},
    {kOwn, "frame.base", "clipped passes, in view, edges",
     "1 polygons visible_triangles pixels edge_pixels lights*polygons lights*visible_triangles lights*pixels "
     "lights*edge_pixels",
     "as clipped passes, in view, filled, the objects' fragments counted in the "
     "blocks along their triangles' edges (sqrt(triangles x fill)) instead of their "
     "area: each pixel is shaded once in a lit pass, an object's or the wall's behind "
     "it, and what objects add is the partly covered blocks the rasterizer walks "
     "along the edges of their small triangles"},
    {kOwn, "shadows.shadow_map", "cube maps", "1 lights lights*polygons lights*pixels",
     "six faces of casters and fixed texels per light, lookups per lit pixel"},
    {kOwn, "shadows.shadow_map", "cube maps, shaded vertices", "1 lights lights*vertices lights*pixels",
     "as cube maps, the casters' work counted in the vertices shaded: each light "
     "draws every caster into six faces, and a face's frustum clips most of them "
     "after their vertices are shaded"},
    {kOwn, "shadows.shadow_map", "cube maps, reached faces",
     "1 lights lights*vertices cube_triangles cube_texels lights*pixels",
     "as cube maps, shaded vertices, with a caster's triangles (both sides: casters "
     "are drawn unculled) set up only in the faces its bounding sphere reaches from "
     "where the light sits, and the texels its silhouette fills there "
     "(scene/layout.h)"},
    {kOwn, "shadows.shadow_map", "cube maps, reached faces, texel edges",
     "1 lights lights*vertices cube_triangles cube_texels cube_edge_texels lights*pixels",
     "as cube maps, reached faces, with the casters' fragments also counted in the "
     "blocks along their triangles' edges (cube_edge_texels = sqrt(triangles set up x "
     "texels filled), as the base frame's edge_pixels): a caster 20 units from the "
     "light is a few dozen texels across in a 512-texel face, and the battleship's "
     "9664 triangles are far smaller than a texel"},
    {kOwn, "shadows.shadow_map", "cube maps, texel edges",
     "1 lights lights*vertices cube_texels cube_edge_texels lights*pixels",
     "as cube maps, reached faces, texel edges, the triangles set up in the faces "
     "reached counted by their edges' blocks alone: a triangle smaller than a texel "
     "costs its setup and the one block it lands in"},
    {kOwn, "shadows.shadow_map", "cube maps, texel edges, lit edges",
     "1 lights lights*vertices cube_texels cube_edge_texels lights*pixels lights*edge_pixels",
     "as cube maps, texel edges, with the lookup's cost following the lit passes' "
     "fragment work as the base frame counts it: every pixel (lights*pixels) and the "
     "partly covered blocks along the objects' triangles' edges (lights*edge_pixels), "
     "whose fragments run the lookup too"},
    {kOwn, "shadows.shadow_map", "casters only", "1 lights lights*polygons",
     "map rendering dominates, lookups negligible"},
    {kOwn, "shadows.shadow_map", "texels only", "1 lights lights*pixels",
     "map clears and lookups"},
    {kOwn, "shadows.octree_sse", "volumes+overhead", "1 lights lights*polygons lights*pixels",
     "per light: a fixed pass cost, silhouettes over the mesh's edges, stencil fill"},
    {kOwn, "shadows.octree_sse", "kept static volumes", "1 lights dynamic_lights*polygons lights*pixels",
     "volumes of static lights are kept: silhouettes only for dynamic lights, fill "
     "and a fixed pass cost for every light"},
    {kOwn, "shadows.octree_sse", "kept static volumes, static fill",
     "1 lights dynamic_lights*polygons static_lights*polygons lights*pixels",
     "as kept static volumes, with the kept volumes' redraw per static light"},
    {kOwn, "shadows.octree_sse", "kept static volumes, extruded silhouettes",
     "1 lights dynamic_lights*polygons lights*silhouette lights*pixels",
     "as kept static volumes, with the volumes' quads per silhouette edge drawn for "
     "every light"},
    {kOwn, "shadows.octree_sse", "volumes", "1 lights*polygons lights*pixels",
     "per light: silhouettes over the mesh's edges and stencil fill of the volumes"},
    {kOwn, "shadows.octree_sse", "kept static volumes, built triangles",
     "1 lights dynamic_lights*polygons lights*volume_triangles lights*pixels",
     "as kept static volumes, with every light's volume triangles drawn (side quads "
     "per expected silhouette edge and the caps, scene/mesh_properties.h)"},
    {kOwn, "shadows.octree_sse", "kept static volumes, built triangles, filled",
     "1 lights dynamic_lights*polygons lights*volume_triangles lights*pixels volume_pixels",
     "as kept static volumes, built triangles, with the stencil fill of the pixels "
     "each light's volumes cover, from where the light sits (scene/layout.h)"},
    {kOwn, "shadows.octree_sse", "kept static volumes, built triangles, spanned",
     "1 lights dynamic_lights*polygons lights*volume_triangles lights*pixels volume_span",
     "as kept static volumes, built triangles, with the rasterizer's walk along each "
     "silhouette edge's sliver, as long on the screen as the extrusion from where "
     "the light sits (scene/layout.h)"},
    {kOwn, "shadows.octree_sse", "kept static volumes, built triangles, spanned and filled",
     "1 lights dynamic_lights*polygons lights*volume_triangles lights*pixels volume_span volume_pixels",
     "as spanned, with the stencil fill of the pixels the volumes cover"},
    {kOwn, "shadows.octree_sse", "kept static volumes, built triangles, spanned and filled, side quads",
     "1 lights dynamic_lights*polygons lights*volume_triangles lights*pixels volume_span volume_side_span "
     "volume_pixels",
     "as spanned and filled, with the side quads' screen area: each silhouette "
     "edge's length times its extrusion's span (volume_side_span). A closed mesh's "
     "caps and its silhouette grow together, so without the quads' own terms a fit "
     "to closed meshes puts their cost on the caps and misses an open mesh's: the "
     "open tiger's volumes cost what the closed car's do, with the same silhouette "
     "(94.9 and 94.8 edges) and fewer cap triangles"},
    {kOwn, "shadows.octree_sse", "kept static volumes, silhouettes, spanned and filled, side quads",
     "1 lights dynamic_lights*volume_triangles lights*silhouette_edges lights*pixels volume_span "
     "volume_side_span volume_pixels",
     "as spanned and filled, side quads, with the triangles built (and sorted into "
     "the octree) for dynamic lights only, and per light a cost per expected "
     "silhouette edge (the quads' setup) in place of every volume triangle's"},
    {kOwn, "shadows.", "volumes", "1 lights*polygons lights*pixels",
     "per light: silhouettes over the mesh's edges and stencil fill of the volumes"},
    {kOwn, "shadows.", "volumes+overhead", "1 lights lights*polygons lights*pixels",
     "with a fixed cost per light"},
    {kOwn, "shadows.", "volumes+extrusion", "1 lights lights*polygons lights*silhouette lights*pixels",
     "with the extruded quads, one per silhouette edge (O(sqrt(faces)) of a smooth "
     "mesh), per light"},
    {kOwn, "shadows.", "fill only", "1 lights*pixels",
     "precomputed volumes: only the fill remains"},
    // The CPU builder's volumes (render/src/shadows/shadow_volume.cpp); mccool rebuilds
    // its volume from a depth map, thakur rasterises an angular table.
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles",
     "1 lights lights*volume_triangles lights*pixels",
     "per light: a fixed pass cost, the volume's expected triangles built on the CPU and "
     "drawn (two per unit of each silhouette edge's multiplicity plus the caps: the lit "
     "faces twice for a closed mesh, every face twice for an open one, whose boundary "
     "edges always extrude; scene/mesh_properties.h; the face test is proportional to "
     "the caps), and stencil fill"},
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles in view, covered",
     "1 lights lights*volume_triangles lights*visible_volume_triangles lights*pixels lights*object_pixels",
     "as volumes, built triangles, covered, with the volume triangles of "
     "the casters in view rasterized at a cost of their own on top of "
     "every caster's built on the CPU: a volume starts at its caster, so "
     "those of casters out of view are mostly clipped"},
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles, covered",
     "1 lights lights*volume_triangles lights*pixels lights*object_pixels",
     "as volumes, built triangles, with the fill growing with the "
     "screen the casters in view cover (their volumes start there)"},
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles, filled",
     "1 lights lights*volume_triangles lights*pixels volume_pixels",
     "as volumes, built triangles, with the stencil fill of the pixels "
     "each light's volumes cover, from where the light sits "
     "(scene/layout.h), in place of a fill per light"},
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles, spanned",
     "1 lights lights*volume_triangles lights*pixels volume_span",
     "as volumes, built triangles, with the rasterizer's walk along each "
     "silhouette edge's sliver, as long on the screen as the extrusion "
     "from where the light sits (scene/layout.h)"},
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles, spanned and filled",
     "1 lights lights*volume_triangles lights*pixels volume_span volume_pixels",
     "as spanned, with the stencil fill of the pixels the volumes cover"},
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles, spanned, side quads",
     "1 lights lights*volume_triangles lights*pixels volume_span volume_side_span",
     "as spanned, with the side quads' screen area: each silhouette "
     "edge's length times its extrusion's span (volume_side_span; see "
     "octree_sse's side quads)"},
    {kAlso, "shadows.depth_fail shadows.chan_durand", "volumes, built triangles, spanned and filled, side quads",
     "1 lights lights*volume_triangles lights*pixels volume_span volume_side_span volume_pixels",
     "as spanned, side quads, with the stencil fill of the pixels the "
     "volumes cover"},
    {kAlso, "shadows.chan_durand", "volumes, built triangles in view, casters' fill",
     "1 lights lights*volume_triangles lights*visible_volume_triangles lights*pixels lights*object_fill",
     "as volumes, built triangles in view, covered, with the pixels the "
     "casters in view fill (object_fill: their discs times the share "
     "their mesh's silhouette covers) in place of their discs'"},
    {kAlso, "shadows.chan_durand", "volumes, built triangles in view, casters' fill and edges",
     "1 lights lights*volume_triangles lights*visible_volume_triangles lights*pixels lights*object_fill "
     "lights*edge_pixels",
     "as volumes, built triangles in view, casters' fill, with per light "
     "the pixels along the casters' triangles' edges (edge_pixels): the "
     "map's test is ambiguous at depth discontinuities, so the "
     "stencil-masked volumes and the taps' extra work sit along the "
     "casters' outlines and creases on the screen"},
    {kAlso, "shadows.chan_durand", "volumes, built triangles in view, casters' fill and edges, filled",
     "1 lights lights*volume_triangles lights*visible_volume_triangles lights*pixels lights*object_fill "
     "lights*edge_pixels volume_pixels",
     "as volumes, built triangles in view, casters' fill and edges, with "
     "the volumes' fill from where each light sits (scene/layout.h): the "
     "stencil mask keeps their counts to the ambiguous pixels, but every "
     "pixel a volume covers is still rasterized and tested, so a light "
     "whose volumes cross little of the screen costs less (the first "
     "seeded light's, at 125 tigers, 37 ms against 50 on average)"},
    {kAlso, "shadows.thakur", "tables, silhouettes",
     "1 lights lights*polygons lights*silhouette_edges lights*pixels",
     "per light on the CPU: the ridge-edge test over the mesh's faces "
     "and the ridge loops, one per expected silhouette edge of the mesh "
     "(scene/mesh_properties.h), rasterised into the angular table; a "
     "fixed cost per light for the table's upload; lookups per lit "
     "pixel"},
    {kAlso, "shadows.thakur", "tables, silhouettes and their length",
     "1 lights lights*polygons lights*silhouette_edges lights*side_length lights*pixels",
     "as tables, silhouettes, with the ridge loops' angular spans "
     "growing with the silhouette's length (side_length)"},
    {kAlso, "shadows.thakur", "tables, shaded vertices, silhouettes and their length",
     "1 lights lights*vertices lights*silhouette_edges lights*side_length lights*pixels",
     "as tables, silhouettes and their length, with the per-light pass "
     "over the mesh counted per vertex (the table builder transforms "
     "each vertex once per light and tests faces from them)"},
    {kAlso, "shadows.mccool", "volumes+overhead, filled",
     "1 lights lights*polygons lights*pixels volume_pixels",
     "as volumes+overhead, with the depth-fail fill of the pixels each "
     "light's rebuilt volumes cover, from where the light sits "
     "(scene/layout.h)"},
    {kAlso, "shadows.mccool", "cube depth maps, reached faces, extrusion, filled",
     "1 lights lights*vertices cube_triangles lights*silhouette lights*pixels volume_pixels",
     "per light a cube depth map of every caster (six faces, each "
     "caster's vertices shaded in all of them, its triangles set up in "
     "the faces its bounding sphere reaches: scene/layout.h, as "
     "shadow_map's cube maps), read back and searched for depth edges, "
     "the rebuilt volume's side quads growing with the casters' "
     "silhouettes, and its depth-fail fill of the pixels the volumes "
     "cover from where the light sits"},
    {kAlso, "shadows.mccool", "volumes+extrusion, spanned",
     "1 lights lights*polygons lights*silhouette lights*pixels volume_span",
     "as volumes+extrusion, with the rasterizer's walk along each "
     "rebuilt side quad, as long on the screen as the extrusion from "
     "where the light sits (scene/layout.h)"},
    {kAlso, "shadows.mccool", "cube depth maps, texel edges, silhouettes, filled",
     "1 lights lights*vertices cube_triangles cube_edge_texels lights*silhouette_edges lights*pixels "
     "volume_pixels",
     "as cube depth maps, reached faces, extrusion, filled, with the "
     "maps' fragments counted in the blocks along the casters' "
     "triangles' edges (cube_edge_texels: a caster is a few texels "
     "across in a 64-texel face, its triangles far smaller than a "
     "texel) and the rebuilt side quads per expected silhouette edge "
     "of the mesh (the depth edges the search finds lie along it)"},
    {kAlso, "shadows.mccool", "cube depth maps, texel edges, extrusion, filled",
     "1 lights lights*vertices cube_edge_texels lights*silhouette lights*pixels volume_pixels",
     "as cube depth maps, texel edges, silhouettes, filled, with the "
     "triangles set up in the faces reached left to the texel edges and "
     "the side quads per sqrt(faces)"},
    {kOwn, "physics.cpu.", "bodies, threaded", "1 serial*objects parallel parallel*objects",
     "integration, broad phase (a uniform grid: linear) and narrow phase per body; "
     "from 512 bodies the world runs on threads: a fixed wake-up cost per step and "
     "a per-body cost of its own"},
    {kOwn, "physics.cpu.", "bodies, threaded, contacts", "1 serial*objects parallel parallel*objects objects^2",
     "as bodies, threaded, with contact pairs growing with the square of the count "
     "in the fixed room"},
    {kOwn, "physics.cpu.", "bodies+contacts", "1 objects objects^2",
     "integration per body, contact pairs growing with density"},
    {kOwn, "physics.cpu.", "bodies", "1 objects",
     "integration dominates"},
    {kOwn, "physics.", "dispatches+bodies", "1 objects",
     "a fixed number of compute dispatches per step, then work per body (the grid "
     "broad phase is linear)"},
    {kOwn, "physics.", "dispatches+bodies+contacts", "1 objects objects^2",
     "with contact pairs growing with the square of the count in the fixed room"},
    {kOwn, "physics.", "dispatches+bodies, hashed grid", "1 objects grid_buckets bucket_load",
     "as dispatches+bodies, with the hashed grid's table cleared, scanned and sorted "
     "every step (at least 1024 buckets, then two per body) and each body's lookup "
     "of its 27 neighbouring cells scanning the bodies that share their buckets: "
     "objects^2 / buckets, growing with the count until the table grows with it "
     "(work_features.h gpu_grid_buckets)"},
    {kOwn, "particles.cpu.", "per particle, threaded", "1 serial*particles parallel parallel*particles",
     "update per live particle; from 16384 live particles the update runs on threads: "
     "a fixed wake-up cost per step and a per-particle cost of its own"},
    {kOwn, "particles.cpu.", "per particle", "1 particles",
     "update per live particle"},
    {kOwn, "particles.", "dispatch+per particle", "1 particles",
     "a fixed compute dispatch per step, then the update per live particle"},
    {kOwn, "illumination.low", "shaded lights", "1 pixels lights lights*pixels",
     "the grouping's passes over the lights actually shaded (at most 8, "
     "work_features.h): a fixed and a per-pixel cost each"},
    {kOwn, "illumination.low", "shaded lights+ranking", "1 pixels lights lights*pixels scene_lights",
     "as shaded lights, with the importance ranking and upload of every light"},
    {kOwn, "illumination.low", "screen+shaded lights only", "1 pixels lights*pixels",
     "screen passes and per-pixel shading of the shaded lights"},
    {kOwn, "", "screen+lights", "1 pixels lights*pixels polygons",
     "screen passes, per-light shading, geometry passes"},
    {kOwn, "", "screen", "1 pixels",
     "screen-space passes only"},
    {kOwn, "", "screen+lights only", "1 pixels lights*pixels",
     "no geometry-bound pass"},
    {kOwn, "", "screen+light passes", "1 pixels lights lights*pixels",
     "screen passes, per-light shading and a fixed cost per light pass"},
};

ModelForm form(const FormRow& row) {
  ModelForm f;
  f.name = row.name;
  f.rationale = row.rationale;
  std::string term;
  for (const char* c = row.terms;; ++c) {
    if (*c == ' ' || *c == '\0') {
      if (!term.empty()) f.terms.push_back(parse_basis_term(term));
      term.clear();
      if (*c == '\0') break;
    } else {
      term += *c;
    }
  }
  return f;
}

bool lists(const char* ids, const std::string& id) {
  const std::string_view all(ids);
  for (std::size_t at = 0; at <= all.size();) {
    const std::size_t end = std::min(all.find(' ', at), all.size());
    if (all.substr(at, end - at) == id) return true;
    at = end + 1;
  }
  return false;
}

}  // namespace

std::vector<ModelForm> candidate_forms(const std::string& variant) {
  // Whose own forms the variant takes: its id's, else the longest prefix's, else the default.
  std::string own;
  bool exact = false;
  for (const FormRow& row : kForms) {
    if (row.applies != kOwn) continue;
    const std::string v = row.variants;
    if (v == variant) {
      own = v;
      exact = true;
    } else if (!exact && !v.empty() && v.back() == '.' && variant.rfind(v, 0) == 0 && v.size() > own.size()) {
      own = v;
    }
  }
  std::vector<ModelForm> out;
  for (const FormRow& row : kForms) {
    if (row.applies == kOwn ? row.variants == own : lists(row.variants, variant)) out.push_back(form(row));
  }
  return out;
}

}  // namespace frameplan::model
