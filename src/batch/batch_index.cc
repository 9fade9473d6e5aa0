#include "src/batch/batch_index.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "src/io/atomic_file.h"

namespace ttc {

using nlohmann::json;

bool IsFinished(const IndexRow& row) {
  return row.status == "ok" || row.status == "infeasible" ||
         (row.status == "error" && row.exit_code == 2);
}

json IndexJson(const std::string& scenario_file, int total,
               const std::vector<IndexRow>& rows) {
  json list = json::array();
  for (const IndexRow& r : rows) {
    list.push_back({{"id", r.id},
                    {"status", r.status},
                    {"exit_code", r.exit_code},
                    {"v_tf", r.v_tf ? json(*r.v_tf) : json(nullptr)},
                    {"feasible", r.feasible},
                    {"wall_time_s", r.wall_time_s},
                    {"iterations", r.iterations},
                    {"warm_started_from", r.warm_started_from},
                    {"message", r.message},
                    {"set", json(r.set)}});
  }
  return {{"format", "ttc-batch-index/1"},
          {"scenario_file", scenario_file},
          {"scenarios_total", total},
          {"rows", list}};
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

void WriteIndex(const std::string& dir, const std::string& scenario_file, int total,
                const std::vector<std::string>& fields,
                const std::vector<IndexRow>& rows) {
  {
    AtomicFile file(dir + "/index.json");
    file.stream() << IndexJson(scenario_file, total, rows).dump(1) << "\n";
    file.Commit();
  }
  AtomicFile file(dir + "/index.csv");
  std::ostream& out = file.stream();
  out << "id,status,exit_code,v_tf,feasible,wall_time_s,iterations,warm_started_from";
  for (const std::string& f : fields) out << "," << CsvField(f);
  out << ",message\n";
  for (const IndexRow& r : rows) {
    out << CsvField(r.id) << "," << r.status << "," << r.exit_code << ",";
    if (r.v_tf) out << json(*r.v_tf).dump();
    out << "," << (r.feasible ? "true" : "false") << "," << json(r.wall_time_s).dump()
        << "," << r.iterations << "," << CsvField(r.warm_started_from);
    for (const std::string& f : fields) {
      out << ",";
      auto it = r.set.find(f);
      if (it != r.set.end())
        out << CsvField(it->second.is_string() ? it->second.get<std::string>()
                                               : it->second.dump());
    }
    out << "," << CsvField(r.message) << "\n";
  }
  file.Commit();
}

void ReadRowResult(const json& r, IndexRow* row) {
  row->status = r.at("status").get<std::string>();
  row->exit_code = r.at("exit_code").get<int>();
  if (!r.at("v_tf").is_null()) row->v_tf = r.at("v_tf").get<double>();
  row->feasible = r.at("feasible").get<bool>();
  row->wall_time_s = r.at("wall_time_s").get<double>();
  row->iterations = r.at("iterations").get<int>();
  row->warm_started_from = r.at("warm_started_from").get<std::string>();
  row->message = r.at("message").get<std::string>();
}

std::vector<IndexRow> ReadIndex(const std::string& dir) {
  const std::string path = dir + "/index.json";
  std::ifstream in(path);
  if (!in) return {};
  std::vector<IndexRow> rows;
  try {
    const json j = json::parse(in);
    for (const json& r : j.at("rows")) {
      IndexRow row;
      row.id = r.at("id").get<std::string>();
      ReadRowResult(r, &row);
      for (const auto& item : r.at("set").items()) row.set[item.key()] = item.value();
      rows.push_back(std::move(row));
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not a batch index (" + e.what() + ")");
  }
  return rows;
}

}  // namespace ttc
