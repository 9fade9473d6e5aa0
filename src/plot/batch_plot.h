// Pictures of a `ttc batch` folder (DIR/index.json): a histogram of V(tf) over the
// scenarios that are ok and feasible, and V(tf) against each dispersed field, the failed
// scenarios (status not ok, or not feasible) marked along the bottom of the frame with
// their own point type and counted in the titles. Knows no vehicle: the fields are the
// dotted problem-file paths the scenarios set, their values from the index or, for a
// scenario that leaves a field at the base value, from its materialized
// DIR/ID/problem.json.
#ifndef TTC_SRC_PLOT_BATCH_PLOT_H_
#define TTC_SRC_PLOT_BATCH_PLOT_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "src/plot/plot.h"

namespace ttc {

// One scenario as the pictures see it.
struct BatchPoint {
  std::string id, status;
  bool feasible = false;
  std::optional<double> v_tf;
  std::map<std::string, double> fields;  // dispersed path -> value, where known
  bool failed() const { return status != "ok" || !feasible; }
};

struct BatchPlot {
  std::vector<std::string> fields;  // numeric paths any scenario sets, sorted
  std::vector<BatchPoint> points;   // in the index's order
  PlotRequest request;
};

// Whether `path` is a folder holding a batch index (DIR/index.json).
bool IsBatchFolder(const std::string& path);

// Reads DIR/index.json (and DIR/ID/problem.json for values a scenario does not set) and
// lays out the figures. Throws std::runtime_error when the index cannot be read, and
// PlotError when no scenario is ok and feasible (there is no V(tf) to draw).
BatchPlot BuildBatchPlot(const std::string& batch_dir);

// The points as CSV: id, status, feasible, failed, v_tf, then one column per field.
std::string BatchPointsCsv(const BatchPlot& plot);

// RenderPlots of the request into `out_dir` (which must exist), then
// out_dir/batch_points.csv, the data the pictures show. Returns the files written.
std::vector<std::string> RenderBatchPlots(const BatchPlot& plot,
                                          const std::string& out_dir);

}  // namespace ttc

#endif  // TTC_SRC_PLOT_BATCH_PLOT_H_
