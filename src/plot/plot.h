// PNG figures by gnuplot (Debian's gnuplot-nox): the data and a script go to a
// temporary folder inside the output folder, gnuplot runs as a subprocess, and only when
// every picture came out are they renamed into place; on failure nothing new is left.
#ifndef TTC_SRC_PLOT_PLOT_H_
#define TTC_SRC_PLOT_PLOT_H_

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ttc {

class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Series {
  // kCrosses: large crosses, for points that stand apart (a batch's failed scenarios).
  enum Style { kLine, kPoints, kDashed, kCrosses };
  std::string title;  // legend entry ("" for none)
  Style style = kLine;
  int color = 0;  // index into a fixed palette, so a component keeps its colour
  std::vector<double> x, y;
  // Whether the axes' ranges cover this series. An overlay that leaves the picture
  // (a diverging propagation) is then cut at the frame and its legend entry says so,
  // instead of squashing the curves it is compared with.
  bool sets_range = true;
};

struct Figure {
  std::string stem;  // file name without .png
  std::string title, x_label, y_label;
  std::vector<Series> series;
};

// A Jacobian's sparsity: (row, column) of every structural nonzero.
struct SpyPanel {
  std::string title;
  int rows = 0, cols = 0;
  std::vector<std::pair<int, int>> nonzeros;
};

struct PlotRequest {
  std::vector<Figure> figures;
  std::vector<SpyPanel> spy;  // drawn side by side in one picture, `spy_stem`.png
  std::string spy_stem = "jacobian_sparsity";
  std::string page_title;
  std::vector<std::string> page_notes;   // lines shown on the summary page
  std::string summary_stem = "summary";  // montage of every figure and the spy panels
};

// The gnuplot executable: $TTC_GNUPLOT if set, else `gnuplot` on PATH.
std::string GnuplotExecutable();

// Writes DIR/<stem>.png for every figure, DIR/<spy_stem>.png, DIR/<summary_stem>.png and
// DIR/index.html (all of them on one page). DIR must exist. Returns the files written.
// Throws PlotError (gnuplot missing or failing, a picture not written).
std::vector<std::string> RenderPlots(const PlotRequest& request,
                                     const std::string& directory);

// Width and height from a PNG's IHDR chunk; throws PlotError when `file` is not a PNG.
std::pair<uint32_t, uint32_t> PngSize(const std::string& file);

}  // namespace ttc

#endif  // TTC_SRC_PLOT_PLOT_H_
