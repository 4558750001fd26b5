#pragma once
//! Text helpers shared by the scene parser, the study-spec parser and the progress lines, so that
//! every message says a type, a value or a duration the same way.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/Errors.hpp"

namespace riser {

//! "a boolean", "a number", "a string", "an array", "an object" or "null", for "expected X, got Y".
template <class Json>
std::string jsonTypeName(const Json& v) {
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

//! A value as JSON text cut to `width` characters (ending in "..."). Invalid UTF-8 is replaced: a
//! --set value is raw command-line text (fuzz finding).
template <class Json>
std::string shortDump(const Json& v, std::size_t width = 40) {
  std::string s = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  return s.size() > width ? s.substr(0, width - 3) + "..." : s;
}

//! An integral JSON number as long long: an integer, or a float with an integral value, within
//! long long's range; false otherwise (a float such as 1e300 or an unsigned above 2^63 - 1 would
//! make the cast undefined; fuzz finding). The scene parser and the study-spec parser both judge
//! "an integer" by it.
template <class Json>
bool jsonInteger(const Json& v, long long& out) {
  if (v.is_number_unsigned()) {
    if (v.template get<std::uint64_t>() > 0x7fffffffffffffffULL) return false;
    out = static_cast<long long>(v.template get<std::uint64_t>());
    return true;
  }
  if (v.is_number_integer()) return out = v.template get<long long>(), true;
  if (!v.is_number_float()) return false;
  const double x = v.template get<double>();
  if (!std::isfinite(x) || std::floor(x) != x || std::fabs(x) >= 9.2e18) return false;
  out = static_cast<long long>(x);
  return true;
}

//! User JSON (a scene, a study spec) parsed into `Json` (json or ordered_json). Refused with a
//! SceneError naming `origin`: malformed text, a number beyond double range, and a key given twice in
//! one object (RFC 8259 leaves that to the reader; taking the last value silently ran 504 realizations
//! of a spec that said `"count": 2, "count": 3`). The duplicate is named by its JSON pointer.
template <class Json>
Json parseUserJson(const std::string& text, const std::string& origin) {
  struct Frame {
    bool object;
    std::string name;        // this container's key or index in its parent ("" for the root)
    std::set<std::string> keys;
    std::size_t count = 0;   // elements so far, when an array
  };
  std::vector<Frame> stack;
  std::string lastKey;
  std::optional<std::string> duplicate;
  auto pointer = [&](const std::string& leaf) {
    std::string p;
    for (const auto& f : stack)
      if (!f.name.empty()) p += "/" + f.name;
    return p + "/" + leaf;
  };
  auto child = [&]() {
    if (stack.empty()) return std::string();
    return stack.back().object ? lastKey : std::to_string(stack.back().count++);
  };
  using E = typename Json::parse_event_t;
  typename Json::parser_callback_t cb = [&](int, E ev, Json& parsed) {
    switch (ev) {
      case E::object_start: stack.push_back({true, child(), {}, 0}); break;
      case E::array_start: stack.push_back({false, child(), {}, 0}); break;
      case E::object_end:
      case E::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case E::key:
        lastKey = parsed.template get<std::string>();
        if (!stack.empty() && !stack.back().keys.insert(lastKey).second && !duplicate) duplicate = pointer(lastKey);
        break;
      case E::value:
        if (!stack.empty() && !stack.back().object) ++stack.back().count;
        break;
    }
    return true;
  };
  Json doc;
  try {
    doc = Json::parse(text, cb);
  } catch (const typename Json::parse_error& e) {
    std::string what = e.what();
    auto p = what.find("parse error");
    throw SceneError(origin + ": malformed JSON: " + (p == std::string::npos ? what : what.substr(p)));
  } catch (const typename Json::out_of_range& e) {  // a number literal beyond double range, e.g. 1e999 (fuzz finding)
    std::string what = e.what();
    auto p = what.find("number overflow");
    throw SceneError(origin + ": malformed JSON: " + (p == std::string::npos ? what : what.substr(p)) +
                     "; expected a finite number");
  }
  if (duplicate)
    throw SceneError(origin, *duplicate, "the key is given twice in its object (expected each key once)");
  return doc;
}

//! Seconds as M:SS, or H:MM:SS from an hour; "?" when negative or not finite.
inline std::string formatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  long t = std::lround(s);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

}  // namespace riser
