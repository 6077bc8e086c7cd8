// The report's figures: line plots drawn by gnuplot as SVG.
//
// Each figure is a FigureSpec (series of (x, y) points); draw_figures() writes, per figure,
// a data file and a gnuplot script into a scratch folder and runs `gnuplot SCRIPT` as a
// subprocess (`set terminal svg`), which writes DIR/<file>.svg. gnuplot is found on PATH
// (or FRAMEPLAN_GNUPLOT); without it draw_figures() throws ToolMissing naming the tool and
// the package (gnuplot-nox), which the CLI turns into exit status 2 before any page is
// written.
//
// Which figures the report draws:
// - thesis_figures(): the thesis's Figures 4.3-4.15 analogue from the measurements: FPS
//   against the light count per variant (4.3/4.4: octree_sse static and dynamic beside
//   depth_fail; 4.5: every shadow algorithm 1-8 lights; 4.6: 8-16 lights; 4.7-4.12, 4.15:
//   the groups of shading, illumination, reflection and post; 4.13/4.14: physics against
//   objects and particles against particles), plus frame time against polygons per shadow
//   algorithm. A figure whose variants have no rows is not drawn; it is listed as "not
//   measured on this machine".
// - replay_figures(): Figures 5.4-5.16 analogue: per X-* scenario, FPS over the
//   scenario's timeline (each step forward, then reverse) of the variant the closed loop
//   selected, from the model's predictions and from the measured frames, with the frame
//   budget as a line.
// - live_figures(): Figures 5.4-5.16 as the thesis drew them, from the live engine: per
//   X-* scenario, the FPS of every frame drawn over the scenario's timeline (each step
//   forward, then reverse; switch stalls included), the variant in place written where it
//   changes, and the budget as a line.
// - accuracy_figures(): per subsystem, the error of each variant against its frame time
//   (or time per step), from figures_accuracy.h.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "frameplan/validate/replay.h"
#include "frameplan/validate/tables_data.h"

namespace frameplan::validate {

// A required program is not installed. what(): which, and how to get it.
class ToolMissing : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct FigureSeries {
  std::string title;
  std::vector<std::pair<double, double>> points;  // x ascending
  bool labels = false;  // scatter with the title written beside the point (accuracy charts)
  // With labels: a label per point written beside it in place of the title (the live
  // figures' selection marks).
  std::vector<std::string> point_labels = {};
};

struct FigureSpec {
  std::string file;     // stem: "fig4_5_shadows_1_8" -> figures/fig4_5_shadows_1_8.svg
  std::string thesis;   // "Fig 4.5"
  std::string title;
  std::string caption;  // what it shows and where the numbers come from
  std::string xlabel, ylabel;
  std::vector<FigureSeries> series;
  double hline = 0;  // a horizontal reference line (budget FPS), 0: none
  std::string hline_title;
  bool log_x = false, log_y = false;
  bool scatter = false;  // points only, no lines
};

// A figure the report wanted but could not draw for lack of rows.
struct MissingFigure {
  std::string thesis;
  std::string title;
  std::string why;
};

struct FigureSet {
  std::vector<FigureSpec> figures;
  std::vector<MissingFigure> missing;
};

FigureSet thesis_figures(const Measurements& m);
FigureSet replay_figures(const ReplayReport& report);
struct LiveScenarioRun;  // live.h
FigureSet live_figures(const std::vector<LiveScenarioRun>& runs);

// The gnuplot script that draws `f` from `data_path` (one block per series, separated by
// two blank lines, as data_file_text() writes them) into `svg_path`.
std::string gnuplot_script(const FigureSpec& f, const std::string& data_path,
                           const std::string& svg_path);
std::string data_file_text(const FigureSpec& f);

// The gnuplot executable: $FRAMEPLAN_GNUPLOT, else `gnuplot` on PATH. Throws ToolMissing.
std::string find_gnuplot();

// Draws every figure into `dir` (which must exist) as <file>.svg, beside the <file>.dat and
// <file>.gp it was drawn from (so a figure can be redrawn or restyled by hand). Throws
// std::runtime_error when gnuplot fails (with its stderr).
void draw_figures(const std::vector<FigureSpec>& figures, const std::string& dir,
                  const std::string& gnuplot);

}  // namespace frameplan::validate
