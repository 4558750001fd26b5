#pragma once
//! Text helpers shared by the scene parser, the study-spec parser and the progress lines, so that
//! every message says a type, a value or a duration the same way.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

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
