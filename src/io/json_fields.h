// JSON parsing for the strict readers (problem file, solution file): errors the parsed
// tree cannot show (duplicate keys, which nlohmann::json resolves silently to the last
// value) and errors raised while lexing (a number beyond a double, a syntax error) name
// the field where the parser was.
#ifndef TTC_SRC_IO_JSON_FIELDS_H_
#define TTC_SRC_IO_JSON_FIELDS_H_

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace ttc {

class JsonFieldError : public std::runtime_error {
 public:
  JsonFieldError(const std::string& path, const std::string& what)
      : std::runtime_error(path + ": " + what), path_(path), what_here_(what) {}
  const std::string& path() const { return path_; }            // "(document)" at the top
  const std::string& what_here() const { return what_here_; }  // without the path

 private:
  std::string path_, what_here_;
};

// Throws JsonFieldError.
nlohmann::json ParseJsonNamingFields(const std::string& text);

}  // namespace ttc

#endif  // TTC_SRC_IO_JSON_FIELDS_H_
