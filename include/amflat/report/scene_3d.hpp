// The 3-D view of report.html: the scene and the robot, drawn by a small script in the page on
// a <canvas> that the reader orbits (drag) and zooms (wheel), with the robot animated along the
// trajectory (a time slider and a play/pause button). Self-contained: no network, no files.
//
// The geometry is computed here, with the functions the SVG views use (link_capsules,
// tool_point, the scene's shapes); the script only applies each frame's base pose to the base's
// outline, projects and draws. Numbers carry 7 significant digits (well below a pixel), never
// NaN or Inf.
#pragma once

#include "amflat/io/trajectory_file.hpp"
#include "amflat/scene/scene.hpp"

#include <string>
#include <vector>

namespace amflat {

struct Scene3dOptions {
  double frame_step = 0.02;        // s between frames (whole multiples of the samples' spacing)
  int max_frames = 1000;           // at least 2; a longer trajectory gets a coarser step
  int max_mesh_triangles = 20000;  // drawn over all mesh obstacles; beyond, an even selection
  int max_map_voxels = 3000;       // per occupancy map, drawn as top squares; beyond, an even selection
};

// The data as JSON text (safe inside a <script>: '<', '>' and '&' are escaped):
//   name; bounds {min, max}; obstacles [{type, lines}] (each line a flat [x, y, z, x, y, z, ...]
//   polyline in W: box edges, sphere great circles, cylinder and capsule rims, sides and caps,
//   mesh triangles); mesh_triangles {total, drawn}; base_lines (the base's collision shape in B,
//   as lines); link_radius [k]; task_points [{label, p, tool}]; and per frame t, base_p, base_R
//   (row-major R_WB), links [[a, b] per link, flat 6 numbers] and tool (empty lists for k = 0).
// Frames are samples: every frame_step (or coarser, for max_frames), and always the last one.
// Throws std::invalid_argument for no samples, bad options or a non-finite value.
std::string scene_3d_json(const Scene& scene, const std::vector<TrajectorySample>& samples,
                          const Scene3dOptions& options = {});

// The page fragment: the canvas (id "amflat-3d"), the controls, a note (how to use it, how many
// frames, and how many mesh triangles are drawn when capped) and the script in CDATA, so that
// the page stays well-formed XML. The script reads "#t=2.5" from the URL to start at that time,
// and writes its state on the canvas: data-t and data-frame (the frame shown), data-base-position
// ("x y z"), and data-error when anything threw.
std::string scene_3d_html(const Scene& scene, const std::vector<TrajectorySample>& samples,
                          const Scene3dOptions& options = {});

}  // namespace amflat
