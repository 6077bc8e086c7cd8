// The thesis's Tables 4.2-4.13 regenerated with this machine's numbers.
//
// Selection tables (T4.2, T4.4, T4.6, T4.8, T4.9, T4.11, T4.13): each of the thesis's rows
// (its choice and its conditions, as CLAIMS.md states them) beside what the measurements of
// the reference scene show over the row's scene range: the thesis choice's FPS, and the
// variant this machine's numbers pick by the row's own criterion (the fastest; the fastest
// high-quality one; the best quality within the frame budget), and whether they agree. A
// row whose condition is a load state (GPU overburdened, others need resources) has no
// scene range: the replay of the X-* scenarios judges it.
//
// Group tables (T4.3, T4.5, T4.7, T4.10, T4.12): each quality group, the thesis's
// description, its measured FPS at every light count (or particle count) measured, the
// models' predicted FPS at the thesis's own light counts where a model exists, and the
// screenshot when the report rendered one.
//
// A variant without rows says "not measured on this machine"; nothing is filled in.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "frameplan/model/models_file.h"
#include "frameplan/validate/tables_data.h"

namespace frameplan::validate {

inline constexpr const char* kNotMeasured = "not measured on this machine";

struct ReportTable {
  std::string id;     // "T4.2"
  std::string title;  // the thesis's caption
  std::string note;   // how the numbers were made
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // cells are Markdown (may hold an image)
};

struct TableOptions {
  const model::ModelsFile* models = nullptr;  // predicted FPS; null: no model column values
  // Screenshot PNG per qualified variant, relative to the report folder.
  std::map<std::string, std::string> screenshots;
  // Screenshots were asked for (an empty cell then says why a variant has none).
  bool screenshots_requested = false;
};

std::vector<ReportTable> thesis_tables(const Measurements& m, const TableOptions& options = {});

}  // namespace frameplan::validate
