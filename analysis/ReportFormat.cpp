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
// Built by appending: GCC 12 warns (-Wrestrict, a false positive) on "[" + std::string&&.
std::string rangeText(double lo, double hi, int sig) {
  std::string s = "[";
  s += std::isfinite(lo) ? num(lo, sig) : "below range";
  s += ", ";
  s += std::isfinite(hi) ? num(hi, sig) : "above range";
  s += "]";
  return s;
}
std::string ci(const std::optional<Interval>& i) {
  if (!i) return "n/a";
  std::string s = "[";
  s += num(i->lo);
  s += ", ";
  s += num(i->hi);
  s += "]";
  return s;
}
std::string ciUc(const CriticalVelocity& c) {
  if (!c.supported) return "n/a";
  if (c.bracket_lo && c.bracket_hi) return "bracket " + rangeText(*c.bracket_lo, *c.bracket_hi);
  return rangeText(c.ci_lo ? *c.ci_lo : -HUGE_VAL, c.ci_hi ? *c.ci_hi : HUGE_VAL);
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

std::string pValueText(double p) { return p < 0.001 ? std::string("< 0.001") : num(p); }

std::string groupLabel(const json& v) { return v.empty() ? "all points" : valuesLabel(v); }

std::string keyLabel(const std::string& key) {
  // The keys studies vary (docs/MODEL.md, the parameter table, gives their meaning and unit).
  static const std::pair<const char*, const char*> kLabels[] = {
      {"gas.superficial_velocity", "superficial gas velocity U [m/s]"},
      {"inlet.solids_mass_flux", "solids mass flux Q_p [kg/(m^2 s)]"},
      {"inlet.particles_per_step", "simulated particles injected per step N_IN"},
      {"geometry.width", "channel width W [m]"},
      {"geometry.height", "channel height [m]"},
      {"particles.diameter", "particle diameter d_p [m]"},
      {"particles.restitution", "restitution e_p"},
      {"particles.friction", "friction coefficient mu_Fp"},
      {"walls.restitution", "wall restitution e_w"},
      {"walls.friction", "wall friction coefficient mu_Fw"},
      {"numerics.dt", "time step dt [s]"}};
  for (const auto& [k, label] : kLabels)
    if (key == k) return label;
  return key;
}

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

std::string meanCi(const Summary& s, int sig) { return s.n ? num(s.mean, sig) + " " + ci(s.t_ci) : "-"; }

}  // namespace riser::analysis
