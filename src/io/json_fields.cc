#include "src/io/json_fields.h"

#include <set>
#include <vector>

namespace ttc {
namespace {

using nlohmann::json;

// The files read here nest four deep; anything far deeper is not one, and is refused
// before it costs memory.
constexpr int kMaxDepth = 32;

// Follows the parser through the document so that errors it cannot see in the parsed
// tree (duplicate keys, which nlohmann::json resolves silently to the last value) and
// errors raised while lexing (a number that overflows a double, a syntax error) name
// the field where they happened.
class PathTracker {
 public:
  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= kMaxDepth) throw JsonFieldError(Path(), "nested too deeply");
        frames_.push_back({event == json::parse_event_t::object_start, NextName()});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.pending_key = parsed.get<std::string>();
        if (!f.keys.insert(f.pending_key).second)
          throw JsonFieldError(Path(), "duplicate key");
        break;
      }
      case json::parse_event_t::value:
        if (!frames_.empty() && !frames_.back().object) ++frames_.back().next_index;
        break;
    }
    return true;
  }

  // Where the parser is: the enclosing keys and the key (or index) being read.
  std::string Path() const {
    std::string path;
    for (const Frame& f : frames_) path += Join(f.name);
    if (!frames_.empty()) {
      const Frame& f = frames_.back();
      path += Join(f.object ? f.pending_key : "[" + std::to_string(f.next_index) + "]");
    }
    std::string trimmed = path.empty() || path[0] != '.' ? path : path.substr(1);
    return trimmed.empty() ? "(document)" : trimmed;
  }

 private:
  struct Frame {
    bool object;
    std::string name;  // as a child of its parent: a key, "[i]", or "" for the root
    std::set<std::string> keys{};
    std::string pending_key{};
    int next_index = 0;
  };
  static std::string Join(const std::string& name) {
    if (name.empty() || name[0] == '[') return name;
    return "." + name;
  }
  std::string NextName() {
    if (frames_.empty()) return "";
    Frame& parent = frames_.back();
    if (parent.object) return parent.pending_key;
    return "[" + std::to_string(parent.next_index++) + "]";
  }
  std::vector<Frame> frames_;
};

}  // namespace

json ParseJsonNamingFields(const std::string& text) {
  PathTracker tracker;
  try {
    return json::parse(text, std::ref(tracker));
  } catch (const json::out_of_range& e) {
    // nlohmann::json refuses numbers beyond a double's range (406) rather than
    // reading them as infinity.
    throw JsonFieldError(tracker.Path(),
                         std::string("is not a finite number (") + e.what() + ")");
  } catch (const json::exception& e) {
    throw JsonFieldError(tracker.Path(), std::string("not valid JSON here: ") + e.what());
  }
}

}  // namespace ttc
