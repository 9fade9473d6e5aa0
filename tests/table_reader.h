// Reads the TM-4302 appendix tables transcribed in tests/data/tm4302/*.csv.
#ifndef TTC_TESTS_TABLE_READER_H_
#define TTC_TESTS_TABLE_READER_H_

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ttc::testing {

// One printed entry. The strings are kept so that the printed precision is known.
struct TableEntry {
  std::string table, coefficient, alpha_text, beta_text, value_text;
  double alpha = 0, beta = 0, value = 0;
  bool has_beta = false;
};

// Half a unit of the last printed digit of a number written like "-5.01e-2" or
// "38.07e-3".
inline double HalfUnitOfLastDigit(const std::string& text) {
  const size_t e = text.find_first_of("eE");
  const std::string mantissa = text.substr(0, e);
  const int exponent = e == std::string::npos ? 0 : std::stoi(text.substr(e + 1));
  const size_t dot = mantissa.find('.');
  const int decimals = dot == std::string::npos ? 0 : int(mantissa.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

// Decimals of a printed breakpoint ("0.38" -> 2, "-10" -> 0).
inline int Decimals(const std::string& text) {
  const size_t dot = text.find('.');
  return dot == std::string::npos ? 0 : int(text.size() - dot - 1);
}

inline std::vector<TableEntry> ReadTable(const std::string& name) {
  const std::string path = std::string(TTC_TEST_DATA_DIR) + "/tm4302/" + name + ".csv";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<TableEntry> entries;
  std::string line;
  bool header_seen = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      continue;
    }
    std::stringstream ss(line);
    TableEntry t;
    std::getline(ss, t.table, ',');
    std::getline(ss, t.coefficient, ',');
    std::getline(ss, t.alpha_text, ',');
    std::getline(ss, t.beta_text, ',');
    std::getline(ss, t.value_text, ',');
    t.alpha = std::stod(t.alpha_text);
    t.has_beta = !t.beta_text.empty();
    if (t.has_beta) t.beta = std::stod(t.beta_text);
    t.value = std::stod(t.value_text);
    entries.push_back(t);
  }
  return entries;
}

}  // namespace ttc::testing

#endif  // TTC_TESTS_TABLE_READER_H_
