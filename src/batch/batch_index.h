// A batch's index: one row per scenario that ran, written (DIR/index.json and
// DIR/index.csv, each atomically) after every row so that it is true to what finished
// even if the batch is stopped; read back by --resume.
#ifndef TTC_SRC_BATCH_BATCH_INDEX_H_
#define TTC_SRC_BATCH_BATCH_INDEX_H_

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ttc {

struct IndexRow {
  std::string id;
  std::string status;  // ok, infeasible, error, interrupted
  int exit_code = 0;
  std::optional<double> v_tf;  // the solution file's objective, if one was written
  bool feasible = false;
  double wall_time_s = 0;
  int iterations = 0;
  std::string warm_started_from;  // a scenario id, "" for the guess
  std::string message;
  std::map<std::string, nlohmann::json> set;  // the scenario's values (the draws)
};

// A finished row is not run again by --resume: a solution (ok, infeasible), or bad input
// (exit 2), which would fail the same way again.
bool IsFinished(const IndexRow& row);

nlohmann::json IndexJson(const std::string& scenario_file, int total,
                         const std::vector<IndexRow>& rows);

// Writes DIR/index.json and DIR/index.csv (the set values one column per path in
// `fields`); throws std::runtime_error on a write error.
void WriteIndex(const std::string& dir, const std::string& scenario_file, int total,
                const std::vector<std::string>& fields,
                const std::vector<IndexRow>& rows);

// The result fields of one row (status, exit code, V(tf), feasible, wall time,
// iterations, warm start, message: not its id or set values) from the JSON the index
// and a task's row.json hold; throws nlohmann::json::exception on a missing or
// mistyped field.
void ReadRowResult(const nlohmann::json& r, IndexRow* row);

// The rows of DIR/index.json, none if it does not exist; throws std::runtime_error if
// it exists and cannot be read as an index.
std::vector<IndexRow> ReadIndex(const std::string& dir);

// RFC 4180: quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& text);

}  // namespace ttc

#endif  // TTC_SRC_BATCH_BATCH_INDEX_H_
