#include "src/plot/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;

namespace ttc {
namespace {

namespace fs = std::filesystem;

constexpr const char* kPalette[] = {"#1f5fa8", "#c0392b", "#2e8b57", "#8e44ad",
                                    "#d4880f", "#17a2b8", "#555555", "#b5651d"};

// A folder inside the output folder (same file system, so rename works), removed with
// everything in it when the object goes away.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(const std::string& parent) {
    std::string pattern = parent + "/.ttc-plot-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr)
      throw PlotError("cannot create a temporary folder in " + parent);
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A gnuplot single-quoted string: only the quote itself needs escaping.
std::string Quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string HtmlEscaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

void WriteFile(const std::string& path, const std::string& content) {
  std::ofstream out(path);
  out << content;
  out.close();
  if (!out) throw PlotError("cannot write " + path);
}

std::string SeriesData(const Series& s) {
  std::ostringstream out;
  out.precision(12);
  for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    // gnuplot skips "NaN" points, so a quantity undefined somewhere leaves a gap.
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
      out << s.x[i] << " " << s.y[i] << "\n";
    } else {
      out << "\n";
    }
  }
  return out.str();
}

std::string SeriesStyle(const Series& s) {
  const std::string colour = std::string("lc rgb '") + kPalette[s.color % 8] + "'";
  switch (s.style) {
    case Series::kPoints:
      return "with points pt 7 ps 0.55 " + colour;
    case Series::kCrosses:
      return "with points pt 2 ps 1.6 lw 1.5 " + colour;
    case Series::kDashed:
      return "with lines lw 1.6 dt (6,4) " + colour;
    case Series::kLine:
    default:
      return "with lines lw 1.4 " + colour;
  }
}

struct Range {
  double low = INFINITY, high = -INFINITY;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    low = std::min(low, v);
    high = std::max(high, v);
  }
  bool Contains(double v) const { return !std::isfinite(v) || (v >= low && v <= high); }
  // Widened by 8% of the span (or of the value for a flat line) on each side.
  Range Padded() const {
    const double span = high - low;
    const double pad = span > 0 ? 0.08 * span : std::max(1e-9, 0.08 * std::abs(high));
    return {low - pad, high + pad};
  }
  std::string Gnuplot() const {
    std::ostringstream out;
    out.precision(12);
    out << "[" << low << ":" << high << "]";
    return out.str();
  }
};

// Settings and the plot command of one figure, reading its series from `data_files`.
std::string FigureCommands(const Figure& f, const std::vector<std::string>& data_files) {
  Range x, y;
  for (const Series& series : f.series) {
    if (!series.sets_range) continue;
    for (double v : series.x) x.Add(v);
    for (double v : series.y) y.Add(v);
  }
  const bool has_range = x.low <= x.high && y.low <= y.high;
  if (has_range) {
    // A time axis spans exactly [0, T], like the paper's; other axes get a margin.
    const bool time_axis = f.x_label.rfind("time", 0) == 0 && x.high > x.low;
    if (!time_axis) x = x.Padded();
    y = y.Padded();
  }
  std::string s = "set title " + Quoted(f.title) + "\n" + "set xlabel " +
                  Quoted(f.x_label) + "\n" + "set ylabel " + Quoted(f.y_label) + "\n" +
                  "set grid\nset key top left Left reverse samplen 2 spacing 0.9 "
                  "box opaque\n";
  if (has_range) s += "set xrange " + x.Gnuplot() + "\nset yrange " + y.Gnuplot() + "\n";
  s += "plot ";
  for (size_t k = 0; k < f.series.size(); ++k) {
    if (k > 0) s += ", \\\n     ";
    const Series& series = f.series[k];
    bool clipped = false;
    for (size_t i = 0; has_range && i < series.x.size() && i < series.y.size(); ++i) {
      clipped = clipped || !x.Contains(series.x[i]) || !y.Contains(series.y[i]);
    }
    const std::string title =
        series.title + (clipped && !series.title.empty() ? " (leaves the frame)" : "");
    s += Quoted(data_files[k]) + " using 1:2 " + SeriesStyle(series) + " " +
         (title.empty() ? "notitle" : "title " + Quoted(title));
  }
  return s + "\n";
}

std::string SpyCommands(const SpyPanel& p, const std::string& data_file) {
  return "set title " + Quoted(p.title) + "\n" + "set xlabel 'column (parameter)'\n" +
         "set ylabel 'row (residual)'\n" + "set xrange [0:" + std::to_string(p.cols) +
         "]\nset yrange [" + std::to_string(p.rows) + ":0]\n" + "set size ratio " +
         std::to_string(double(p.rows) / p.cols) + "\n" + "unset key\nplot " +
         Quoted(data_file) + " using 2:1 with dots lc rgb '#1a2a6c'\nunset size\n";
}

std::string SpyData(const SpyPanel& p) {
  std::ostringstream out;
  for (const auto& [row, col] : p.nonzeros) out << row << " " << col << "\n";
  return out.str();
}

// Runs `gnuplot script` in `folder`, its output to a log there; throws with the log.
void RunGnuplot(const std::string& folder, const std::string& script) {
  const std::string gnuplot = GnuplotExecutable();
  const std::string log = folder + "/gnuplot.log";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // Data and picture names in the scripts are relative to the folder, and so is the
  // script's own name: gnuplot loads it after the -e command has changed folder (a
  // relative `folder` prefixed again would not be found: `ttc plot --out DIR`).
  std::string change_folder = "cd " + Quoted(folder), option = "-e";
  std::string script_path = script;
  char* argv[] = {const_cast<char*>(gnuplot.c_str()), option.data(), change_folder.data(),
                  script_path.data(), nullptr};
  pid_t pid = 0;
  const int spawned =
      posix_spawnp(&pid, gnuplot.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw PlotError(
        "cannot run " + gnuplot +
        " (install gnuplot-nox: scripts/install-deps.sh, or set TTC_GNUPLOT)");
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
      throw PlotError("cannot run " + gnuplot + " (install gnuplot-nox)");
    }
    throw PlotError("gnuplot failed on " + script + ":\n" + text.str());
  }
}

// pngcairo draws antialiased lines; the plain libgd `png` terminal is the fallback.
std::string PngTerminal(const std::string& folder) {
  WriteFile(folder + "/probe.gp", "set terminal pngcairo\n");
  try {
    RunGnuplot(folder, "probe.gp");
    return "pngcairo noenhanced";
  } catch (const PlotError&) {
    return "png noenhanced";
  }
}

std::string SummaryScript(const PlotRequest& r,
                          const std::vector<std::vector<std::string>>& data,
                          const std::vector<std::string>& spy_data,
                          const std::string& terminal) {
  constexpr int kColumns = 4;
  const int figure_rows = (static_cast<int>(r.figures.size()) + kColumns - 1) / kColumns;
  const bool spy = !r.spy.empty();
  const double spy_row = spy ? 1.7 : 0.0;  // in figure-row heights
  const double total = figure_rows + spy_row;
  const int width = 1600, height = static_cast<int>(std::lround(total * 300));
  std::string s = "set terminal " + terminal + " size " + std::to_string(width) + "," +
                  std::to_string(height) + " font 'DejaVuSans,7'\n" + "set output " +
                  Quoted(r.summary_stem + ".png") + "\nset multiplot\n";
  for (size_t k = 0; k < r.figures.size(); ++k) {
    const int row = static_cast<int>(k) / kColumns, col = static_cast<int>(k) % kColumns;
    s += "reset\nset origin " + std::to_string(double(col) / kColumns) + "," +
         std::to_string((total - row - 1) / total) + "\nset size " +
         std::to_string(1.0 / kColumns) + "," + std::to_string(1.0 / total) + "\n" +
         FigureCommands(r.figures[k], data[k]);
  }
  for (size_t k = 0; k < r.spy.size(); ++k) {
    const double w = 1.0 / r.spy.size();
    s += "reset\nset origin " + std::to_string(k * w) + ",0\nset size " +
         std::to_string(w) + "," + std::to_string(spy_row / total) + "\n" +
         SpyCommands(r.spy[k], spy_data[k]);
  }
  return s + "unset multiplot\n";
}

std::string SpyScript(const PlotRequest& r, const std::vector<std::string>& spy_data,
                      const std::string& terminal) {
  const double w = 1.0 / r.spy.size();
  std::string s = "set terminal " + terminal + " size " +
                  std::to_string(700 * r.spy.size()) + ",760 font 'Sans,10'\n" +
                  "set output " + Quoted(r.spy_stem + ".png") + "\nset multiplot\n";
  for (size_t k = 0; k < r.spy.size(); ++k) {
    s += "reset\nset origin " + std::to_string(k * w) + ",0\nset size " +
         std::to_string(w) + ",1\n" + SpyCommands(r.spy[k], spy_data[k]);
  }
  return s + "unset multiplot\n";
}

std::string IndexHtml(const PlotRequest& r) {
  std::string s = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" +
                  HtmlEscaped(r.page_title) +
                  "</title>\n<style>body{font-family:sans-serif;"
                  "margin:1em}img{max-width:100%}.grid{display:flex;flex-wrap:wrap}"
                  ".grid figure{width:32%;margin:0.5%}</style></head><body>\n<h1>" +
                  HtmlEscaped(r.page_title) + "</h1>\n";
  for (const std::string& note : r.page_notes) s += "<p>" + HtmlEscaped(note) + "</p>\n";
  s += "<h2>Summary</h2>\n<img src=\"" + r.summary_stem + ".png\" alt=\"summary\">\n";
  s += "<h2>Figures</h2>\n<div class=\"grid\">\n";
  for (const Figure& f : r.figures) {
    s += "<figure><img src=\"" + f.stem + ".png\" alt=\"" + HtmlEscaped(f.title) +
         "\"><figcaption>" + HtmlEscaped(f.title) + "</figcaption></figure>\n";
  }
  s += "</div>\n";
  if (!r.spy.empty()) {
    s += "<h2>Jacobian sparsity</h2>\n<img src=\"" + r.spy_stem +
         ".png\" alt=\"Jacobian sparsity\">\n";
  }
  return s + "</body></html>\n";
}

}  // namespace

std::string GnuplotExecutable() {
  const char* from_environment = std::getenv("TTC_GNUPLOT");
  return from_environment != nullptr && *from_environment ? from_environment : "gnuplot";
}

std::vector<std::string> RenderPlots(const PlotRequest& request,
                                     const std::string& directory) {
  TemporaryFolder tmp(directory);
  const std::string terminal = PngTerminal(tmp.path());
  std::vector<std::vector<std::string>> data(request.figures.size());
  std::vector<std::string> outputs, spy_data;
  std::string script;
  for (size_t f = 0; f < request.figures.size(); ++f) {
    const Figure& figure = request.figures[f];
    for (size_t k = 0; k < figure.series.size(); ++k) {
      data[f].push_back(figure.stem + "_" + std::to_string(k) + ".dat");
      WriteFile(tmp.path() + "/" + data[f].back(), SeriesData(figure.series[k]));
    }
    script += "reset\nset terminal " + terminal + " size 800,560 font 'Sans,11'\n" +
              "set output " + Quoted(figure.stem + ".png") + "\n" +
              FigureCommands(figure, data[f]) + "unset output\n";
    outputs.push_back(figure.stem + ".png");
  }
  for (size_t k = 0; k < request.spy.size(); ++k) {
    spy_data.push_back("spy_" + std::to_string(k) + ".dat");
    WriteFile(tmp.path() + "/" + spy_data.back(), SpyData(request.spy[k]));
  }
  WriteFile(tmp.path() + "/figures.gp", script);
  RunGnuplot(tmp.path(), "figures.gp");
  if (!request.spy.empty()) {
    WriteFile(tmp.path() + "/spy.gp", SpyScript(request, spy_data, terminal));
    RunGnuplot(tmp.path(), "spy.gp");
    outputs.push_back(request.spy_stem + ".png");
  }
  // The montage has ~20 panels of dense curves: libgd's palette PNG keeps it a few
  // hundred KB where cairo's antialiased truecolour one is ~1 MB.
  WriteFile(tmp.path() + "/summary.gp",
            SummaryScript(request, data, spy_data, "png noenhanced"));
  RunGnuplot(tmp.path(), "summary.gp");
  outputs.push_back(request.summary_stem + ".png");
  for (const std::string& png : outputs) PngSize(tmp.path() + "/" + png);
  WriteFile(tmp.path() + "/index.html", IndexHtml(request));
  outputs.push_back("index.html");

  // Every picture is there and valid; only now do they replace anything in DIR.
  std::vector<std::string> written;
  for (const std::string& name : outputs) {
    std::error_code error;
    fs::rename(tmp.path() + "/" + name, directory + "/" + name, error);
    if (error) throw PlotError("cannot move " + name + " into " + directory);
    written.push_back(directory + "/" + name);
  }
  return written;
}

std::pair<uint32_t, uint32_t> PngSize(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char header[24] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  static const unsigned char kSignature[8] = {0x89, 'P',  'N',  'G',
                                              '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != sizeof header || !std::equal(kSignature, kSignature + 8, header) ||
      std::string(reinterpret_cast<char*>(header + 12), 4) != "IHDR") {
    throw PlotError(file + " is not a PNG file");
  }
  auto big_endian = [&](int at) {
    return (uint32_t(header[at]) << 24) | (uint32_t(header[at + 1]) << 16) |
           (uint32_t(header[at + 2]) << 8) | uint32_t(header[at + 3]);
  };
  return {big_endian(16), big_endian(20)};
}

}  // namespace ttc
