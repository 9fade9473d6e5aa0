#include "src/plot/batch_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "src/batch/batch_index.h"
#include "src/io/atomic_file.h"

namespace ttc {
namespace {

using nlohmann::json;

// The number at a dotted path of a problem file, if there is one there.
std::optional<double> NumberAt(const json& document, const std::string& dotted) {
  const json* node = &document;
  std::stringstream parts(dotted);
  std::string part;
  while (std::getline(parts, part, '.')) {
    if (!node->is_object() || !node->contains(part)) return std::nullopt;
    node = &(*node)[part];
  }
  if (!node->is_number()) return std::nullopt;
  return node->get<double>();
}

std::optional<json> ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

// A field as part of a file name: letters, digits, '.', '-', '_' kept, others '_'.
std::string FileSafe(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
  return out;
}

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

// Counts of the ok V(tf) in ceil(sqrt(n)) equal bins, drawn as the outline of the bars.
Series HistogramOutline(const std::vector<double>& values) {
  const double low = *std::min_element(values.begin(), values.end());
  const double high = *std::max_element(values.begin(), values.end());
  const int bins = std::max(1, static_cast<int>(std::ceil(std::sqrt(values.size()))));
  // All equal: one bar a little wider than nothing, centred on the value.
  const double half = std::max(1e-3, 1e-4 * std::abs(low));
  const double start = high > low ? low : low - half;
  const double width = high > low ? (high - low) / bins : 2 * half / bins;
  std::vector<int> counts(bins, 0);
  for (double v : values)
    ++counts[std::min(bins - 1, static_cast<int>((v - start) / width))];
  Series s;
  s.style = Series::kLine;
  s.color = 0;
  s.x.push_back(start);
  s.y.push_back(0);
  for (int b = 0; b < bins; ++b) {
    s.x.insert(s.x.end(), {start + b * width, start + (b + 1) * width});
    s.y.insert(s.y.end(), {double(counts[b]), double(counts[b])});
    s.x.push_back(start + (b + 1) * width);
    s.y.push_back(0);
  }
  return s;
}

}  // namespace

bool IsBatchFolder(const std::string& path) {
  return std::filesystem::is_regular_file(path + "/index.json");
}

BatchPlot BuildBatchPlot(const std::string& batch_dir) {
  if (!IsBatchFolder(batch_dir))
    throw std::runtime_error(batch_dir + "/index.json: no batch index there");
  const std::vector<IndexRow> rows = ReadIndex(batch_dir);
  BatchPlot plot;
  for (const IndexRow& row : rows) {
    for (const auto& [path, value] : row.set) {
      if (value.is_number() &&
          std::find(plot.fields.begin(), plot.fields.end(), path) == plot.fields.end())
        plot.fields.push_back(path);
    }
  }
  std::sort(plot.fields.begin(), plot.fields.end());
  for (const IndexRow& row : rows) {
    BatchPoint p{row.id, row.status, row.feasible, row.v_tf, {}};
    std::optional<json> problem;  // read only when a field is not in the row
    for (const std::string& field : plot.fields) {
      auto it = row.set.find(field);
      if (it != row.set.end() && it->second.is_number()) {
        p.fields[field] = it->second.get<double>();
        continue;
      }
      if (!problem) problem = ReadJson(batch_dir + "/" + row.id + "/problem.json");
      if (!problem) continue;
      if (std::optional<double> v = NumberAt(*problem, field)) p.fields[field] = *v;
    }
    plot.points.push_back(std::move(p));
  }

  std::vector<double> ok_values;
  std::vector<std::string> failed_ids;
  for (const BatchPoint& p : plot.points) {
    if (p.failed() || !p.v_tf)
      failed_ids.push_back(p.id + " (" + p.status + (p.feasible ? "" : ", not feasible") +
                           ")");
    else
      ok_values.push_back(*p.v_tf);
  }
  if (ok_values.empty()) {
    throw PlotError(batch_dir + "/index.json: none of its " +
                    std::to_string(plot.points.size()) +
                    " scenarios is ok and feasible: no V(tf) to draw");
  }
  const std::string failed_count = std::to_string(failed_ids.size()) + " failed";
  const double low = *std::min_element(ok_values.begin(), ok_values.end());
  const double high = *std::max_element(ok_values.begin(), ok_values.end());
  // The failed ones have no V(tf) worth drawing: a row of marks below every ok point.
  const double bottom = low - std::max(0.1 * (high - low), 1e-3 * std::abs(low));

  Figure histogram{"v_tf_histogram",
                   "V(tf) of the " + std::to_string(ok_values.size()) +
                       " ok scenarios (" + failed_count + ", not counted)",
                   "touchdown velocity V(tf) [m/s]",
                   "scenarios",
                   {HistogramOutline(ok_values)}};
  histogram.series[0].title = "ok and feasible";
  plot.request.figures.push_back(std::move(histogram));

  for (const std::string& field : plot.fields) {
    Series ok{
        "ok (" + std::to_string(ok_values.size()) + ")", Series::kPoints, 0, {}, {}};
    Series failed{"failed: not ok or not feasible, drawn at the bottom",
                  Series::kCrosses,
                  1,
                  {},
                  {}};
    for (const BatchPoint& p : plot.points) {
      auto it = p.fields.find(field);
      if (it == p.fields.end()) continue;
      if (p.failed() || !p.v_tf) {
        failed.x.push_back(it->second);
        failed.y.push_back(bottom);
      } else {
        ok.x.push_back(it->second);
        ok.y.push_back(*p.v_tf);
      }
    }
    Figure f{"v_tf_vs_" + FileSafe(field),
             "V(tf) against " + field + " (" + failed_count + ")",
             field,
             "touchdown velocity V(tf) [m/s]",
             {ok}};
    if (!failed.x.empty()) f.series.push_back(std::move(failed));
    plot.request.figures.push_back(std::move(f));
  }

  plot.request.page_title = "ttc batch " + batch_dir;
  plot.request.summary_stem = "batch_summary";
  plot.request.page_notes = {
      std::to_string(plot.points.size()) + " scenarios in the index: " +
          std::to_string(ok_values.size()) + " ok and feasible, V(tf) " + Number(low) +
          " to " + Number(high) + " m/s; " + failed_count + ".",
  };
  if (!failed_ids.empty()) {
    std::string names = "Failed: ";
    for (size_t k = 0; k < failed_ids.size(); ++k)
      names += (k ? ", " : "") + failed_ids[k];
    plot.request.page_notes.push_back(names + ".");
  }
  return plot;
}

std::string BatchPointsCsv(const BatchPlot& plot) {
  std::ostringstream out;
  out << "id,status,feasible,failed,v_tf";
  for (const std::string& f : plot.fields) out << "," << CsvField(f);
  out << "\n";
  for (const BatchPoint& p : plot.points) {
    out << CsvField(p.id) << "," << p.status << "," << (p.feasible ? "true" : "false")
        << "," << (p.failed() || !p.v_tf ? "true" : "false") << ",";
    if (p.v_tf) out << json(*p.v_tf).dump();
    for (const std::string& f : plot.fields) {
      out << ",";
      auto it = p.fields.find(f);
      if (it != p.fields.end()) out << json(it->second).dump();
    }
    out << "\n";
  }
  return out.str();
}

std::vector<std::string> RenderBatchPlots(const BatchPlot& plot,
                                          const std::string& out_dir) {
  std::vector<std::string> written = RenderPlots(plot.request, out_dir);
  AtomicFile csv(out_dir + "/batch_points.csv");
  csv.stream() << BatchPointsCsv(plot);
  csv.Commit();
  written.push_back(out_dir + "/batch_points.csv");
  return written;
}

}  // namespace ttc
