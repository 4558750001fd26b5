//! The spec's shared checks (SpecCheck.hpp): each names the spec file and the JSON path.
#include "ensemble/SpecCheck.hpp"

#include <algorithm>
#include <cmath>

#include "core/scene/Scene.hpp"
#include "core/util/JsonText.hpp"

namespace riser::ensemble::speccheck {

// Spec messages show values up to 60 characters (scene messages: 40).
std::string dumpForMessage(const json& v) { return shortDump(v, 60); }

std::string esc(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

namespace {

const json* defaultLeaf(const std::string& dotted) {
  const json& d = defaultSceneJson();
  json::json_pointer p(pointerOf(dotted));
  if (!d.contains(p)) return nullptr;
  const json& v = d.at(p);
  return v.is_object() ? nullptr : &v;
}

// An integral number within long long's range (jsonInteger, the scene parser's own test), so
// canonical() can convert it.
bool integral(const json& v) {
  long long n = 0;
  return jsonInteger(v, n);
}

}  // namespace

std::string expectedOf(const json& leaf, bool plural) {
  if (leaf.is_boolean()) return plural ? "booleans" : "true or false";
  if (leaf.is_number_integer()) return plural ? "integers" : "an integer";
  if (leaf.is_number()) return plural ? "numbers" : "a number";
  if (leaf.is_string()) return plural ? "strings" : "a string";
  std::string elem = !leaf.empty() && leaf[0].is_number_integer() ? "integers" : "numbers";
  return plural ? "arrays of " + std::to_string(leaf.size()) + " " + elem
                : "an array of " + std::to_string(leaf.size()) + " " + elem;
}

bool matchesLeaf(const json& leaf, const json& v) {
  if (leaf.is_boolean()) return v.is_boolean();
  if (leaf.is_number_integer()) return integral(v);
  if (leaf.is_number()) return v.is_number();
  if (leaf.is_string()) return v.is_string();
  if (leaf.is_array()) {
    if (!v.is_array() || v.size() != leaf.size()) return false;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!matchesLeaf(leaf[i], v[i])) return false;
    return true;
  }
  return false;
}

const json& requireSceneKey(const Ctx& c, const std::string& path, const std::string& key) {
  if (const json* leaf = defaultLeaf(key)) return *leaf;
  const json& d = defaultSceneJson();
  json::json_pointer p(pointerOf(key));
  if (!key.empty() && d.contains(p))
    c.fail(path, "'" + key + "' is a group of scene keys, not a value; name one of its members (e.g. '" + key + "." +
                     d.at(p).begin().key() + "')");
  std::string hint = closestKey(key, sceneLeafKeys());
  c.fail(path, "'" + key + "' is not a scene key" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
}

json toJson(const ordered_json& o) { return json::parse(o.dump()); }

std::uint64_t readUnsigned(const Ctx& c, const std::string& path, const ordered_json& v, std::uint64_t lo,
                           std::uint64_t hi) {
  bool ok = v.is_number_unsigned() || (v.is_number_integer() && v.get<long long>() >= 0) ||
            (v.is_number_float() && v.get<double>() >= 0 && integral(toJson(v)) && v.get<double>() < 9.2e18);
  std::uint64_t x = 0;
  if (ok) x = v.is_number_float() ? static_cast<std::uint64_t>(v.get<double>()) : v.get<std::uint64_t>();
  if (!ok || x < lo || x > hi)
    c.fail(path, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                     dumpForMessage(toJson(v)));
  return x;
}

double readNumber(const Ctx& c, const std::string& path, const ordered_json& v, double lo, const std::string& desc) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo)
    c.fail(path, "expected " + desc + ", got " + dumpForMessage(toJson(v)));
  return v.get<double>();
}

void requireObject(const Ctx& c, const std::string& path, const ordered_json& v) {
  if (!v.is_object()) c.fail(path, "expected an object, got " + jsonTypeName(v));
}

void checkKeys(const Ctx& c, const std::string& path, const ordered_json& obj, const std::vector<std::string>& allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
    std::string hint = closestKey(it.key(), allowed), all;
    for (auto& k : allowed)
      if (k[0] != '$') all += (all.empty() ? "" : ", ") + k;
    c.fail(path + "/" + esc(it.key()), "unknown key" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
                                           "; allowed here: " + all);
  }
}

json canonical(const json& leaf, const json& v) {
  if (leaf.is_number_integer()) {
    long long n = 0;
    jsonInteger(v, n);  // matchesLeaf has accepted v
    return json(n);
  }
  if (leaf.is_number_float()) return json(v.get<double>());
  if (leaf.is_array()) {
    json out = json::array();
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(canonical(leaf[i], v[i]));
    return out;
  }
  return v;
}

}  // namespace riser::ensemble::speccheck
