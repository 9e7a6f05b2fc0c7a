// Internal to amflat_report: the script of report.html's 3-D view (scene_3d.hpp), kept apart
// from the C++ that computes what it draws.
#pragma once

namespace amflat {

// Plain JavaScript (ES5, no libraries) that draws the global AMFLAT_3D on the canvas #amflat-3d.
// It contains neither "]]>" nor "</": it sits inside a CDATA section of a <script>.
const char* scene_3d_script();

}  // namespace amflat
