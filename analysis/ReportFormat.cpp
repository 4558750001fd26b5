#include "analysis/ReportFormat.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "core/util/Errors.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

std::string num(double v, int sig) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", sig, v);
  return b;
}
std::string ci(const std::optional<Interval>& i) {
  return i ? "[" + num(i->lo) + ", " + num(i->hi) + "]" : "n/a";
}
std::string ciUc(const CriticalVelocity& c) {
  if (!c.supported) return "n/a";
  if (c.bracket_lo && c.bracket_hi) return "bracket [" + num(*c.bracket_lo) + ", " + num(*c.bracket_hi) + "]";
  return "[" + (c.ci_lo ? num(*c.ci_lo) : std::string("below range")) + ", " +
         (c.ci_hi ? num(*c.ci_hi) : std::string("above range")) + "]";
}
std::string valuesLabel(const json& v) {
  auto shortOf = [](const std::string& k) {
    auto p = k.rfind('.');
    return p == std::string::npos ? k : k.substr(p + 1);
  };
  std::map<std::string, int> uses;  // a short name two keys share (particles.friction, walls.friction) stays whole
  for (auto it = v.begin(); it != v.end(); ++it) ++uses[shortOf(it.key())];
  std::string s;
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string& k = it.key();
    std::string shortKey = uses[shortOf(k)] > 1 ? k : shortOf(k);
    if (shortKey == "superficial_velocity") shortKey = "U";
    s += (s.empty() ? "" : ", ") + shortKey + "=" + (it->is_number() ? num(it->get<double>()) : it->dump());
  }
  return s.empty() ? "(single point)" : s;
}

std::string groupLabel(const json& v) { return v.empty() ? "all points" : valuesLabel(v); }

void writeText(const fs::path& p, const std::string& text) {
  fs::path tmp = p;
  tmp += ".tmp";
  {
    std::ofstream o(tmp);
    if (!o) throw IoError(p.string() + ": cannot write");
    o << text;
    if (!o) throw IoError(p.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) throw IoError(p.string() + ": cannot rename: " + ec.message());
}

}  // namespace riser::analysis
