#include "src/check/jacobian_structure.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <random>
#include <set>
#include <stdexcept>

#include "src/io/atomic_file.h"

namespace ttc {

int64_t JacobianStructure::nonzeros() const {
  int64_t n = 0;
  for (const auto& row : columns) n += static_cast<int64_t>(row.size());
  return n;
}

std::vector<double*> VariableBlocks(const Transcription& t) {
  std::vector<double*> blocks;
  for (double* b : t.parameter_blocks) {
    if (!t.problem->IsParameterBlockConstant(b)) blocks.push_back(b);
  }
  return blocks;
}

JacobianStructure ProbeJacobianStructure(Transcription* probe, VariableLayout* layout,
                                         const std::vector<double>& parameter_scales,
                                         int perturbations, unsigned seed) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = VariableBlocks(*probe);
  for (const ResidualLabel& l : probe->residuals) options.residual_blocks.push_back(l.id);

  double* values = layout->state(0, 0);
  const std::vector<double> saved(values, values + layout->num_parameters());
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);

  JacobianStructure s;
  std::vector<std::set<int>> pattern;
  for (int pass = 0; pass <= perturbations; ++pass) {
    if (pass > 0) {
      for (int k = 0; k < layout->num_parameters(); ++k) {
        values[k] = saved[k] + 1e-3 * parameter_scales[k] * normal(rng);
      }
    }
    ceres::CRSMatrix crs;
    probe->problem->Evaluate(options, nullptr, nullptr, nullptr, &crs);
    if (pass == 0) {
      s.rows = crs.num_rows;
      s.cols = crs.num_cols;
      pattern.resize(s.rows);
    }
    for (int r = 0; r < crs.num_rows; ++r) {
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
        if (crs.values[k] != 0.0) pattern[r].insert(crs.cols[k]);
      }
    }
  }
  std::copy(saved.begin(), saved.end(), values);

  // Values at the unperturbed point, on the union pattern.
  ceres::CRSMatrix crs;
  probe->problem->Evaluate(options, nullptr, nullptr, nullptr, &crs);
  s.columns.resize(s.rows);
  s.values.resize(s.rows);
  for (int r = 0; r < s.rows; ++r) {
    s.columns[r].assign(pattern[r].begin(), pattern[r].end());
    for (int c : s.columns[r]) {
      const auto begin = crs.cols.begin() + crs.rows[r],
                 end = crs.cols.begin() + crs.rows[r + 1];
      const auto it = std::find(begin, end, c);
      s.values[r].push_back(it == end ? 0.0 : crs.values[it - crs.cols.begin()]);
    }
  }
  for (const ResidualLabel& l : probe->residuals) {
    for (const std::string& row : l.rows) s.row_labels.push_back(l.Name() + ":" + row);
  }
  s.col_labels = probe->parameter_names;
  if (static_cast<int>(s.row_labels.size()) != s.rows ||
      static_cast<int>(s.col_labels.size()) != s.cols) {
    throw std::logic_error("Jacobian labels do not match its shape");
  }
  return s;
}

SparsitySummary Summarize(const Transcription& t, const JacobianStructure& s) {
  SparsitySummary m;
  m.parameter_blocks = t.problem->NumParameterBlocks();
  m.parameters = t.problem->NumParameters();
  m.free_parameters = s.cols;
  m.residual_blocks = t.problem->NumResidualBlocks();
  m.residuals = t.problem->NumResiduals();
  m.structural_nonzeros = s.nonzeros();
  m.density = double(m.structural_nonzeros) / (double(s.rows) * double(s.cols));
  std::vector<int> per_row;
  for (const auto& row : s.columns) per_row.push_back(static_cast<int>(row.size()));
  std::sort(per_row.begin(), per_row.end());
  if (!per_row.empty()) {
    m.row_nonzeros_min = per_row.front();
    m.row_nonzeros_max = per_row.back();
    const size_t n = per_row.size();
    m.row_nonzeros_median =
        n % 2 ? per_row[n / 2] : 0.5 * (per_row[n / 2 - 1] + per_row[n / 2]);
  }
  return m;
}

namespace {

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

void WriteMatrixMarket(const JacobianStructure& s,
                       const std::vector<std::string>& header_comments,
                       const std::string& mtx_path, const std::string& labels_path) {
  AtomicFile mtx(mtx_path);
  mtx.stream() << "%%MatrixMarket matrix coordinate real general\n";
  for (const std::string& c : header_comments) mtx.stream() << "% " << c << "\n";
  mtx.stream() << s.rows << " " << s.cols << " " << s.nonzeros() << "\n";
  mtx.stream() << std::setprecision(17);
  for (int r = 0; r < s.rows; ++r) {
    for (size_t k = 0; k < s.columns[r].size(); ++k) {
      mtx.stream() << r + 1 << " " << s.columns[r][k] + 1 << " " << s.values[r][k]
                   << "\n";
    }
  }
  AtomicFile labels(labels_path);
  labels.stream() << "axis,index,label\n";
  for (int r = 0; r < s.rows; ++r)
    labels.stream() << "row," << r + 1 << "," << CsvField(s.row_labels[r]) << "\n";
  for (int c = 0; c < s.cols; ++c)
    labels.stream() << "column," << c + 1 << "," << CsvField(s.col_labels[c]) << "\n";
  // The labels first: whoever sees the new matrix sees its labels too.
  labels.Commit();
  mtx.Commit();
}

}  // namespace ttc
