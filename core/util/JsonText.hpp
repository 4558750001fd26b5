#pragma once
//! Text helpers shared by the scene parser, the study-spec parser and the progress lines, so that
//! every message says a type, a value or a duration the same way.
#include <cmath>
#include <cstdint>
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
