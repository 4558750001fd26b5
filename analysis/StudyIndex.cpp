#include "analysis/StudyIndex.hpp"

#include <algorithm>

#include "core/util/Errors.hpp"
#include "core/util/TextFile.hpp"

namespace riser::analysis {

using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& origin, const std::string& path, const std::string& what) {
  throw SceneError(origin + ": " + path + ": " + what);
}

std::string str(const json& o, const std::string& key, const std::string& origin, const std::string& path,
                bool required = true) {
  if (!o.contains(key)) {
    if (required) bad(origin, path + "/" + key, "missing");
    return "";
  }
  if (!o[key].is_string()) bad(origin, path + "/" + key, "expected a string");
  return o[key].get<std::string>();
}

std::vector<IndexEntry> parseRealizations(const json& index, const std::string& origin) {
  if (!index.is_object()) bad(origin, "", "expected a JSON object");
  if (!index.contains("realizations") || !index["realizations"].is_array())
    bad(origin, "/realizations", "missing or not an array");
  std::vector<IndexEntry> out;
  const json& rs = index["realizations"];
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const std::string p = "/realizations/" + std::to_string(i);
    const json& r = rs[i];
    if (!r.is_object()) bad(origin, p, "expected an object");
    IndexEntry e;
    e.id = str(r, "id", origin, p);
    e.point_id = str(r, "point_id", origin, p);
    e.path = str(r, "path", origin, p);
    e.status = str(r, "status", origin, p);
    e.scene_hash = str(r, "scene_hash", origin, p);
    e.error = str(r, "error", origin, p, false);
    if (r.contains("seed_index")) {
      if (!r["seed_index"].is_number_integer()) bad(origin, p + "/seed_index", "expected an integer");
      e.seed_index = r["seed_index"].get<int>();
    }
    if (r.contains("seed")) {
      if (!r["seed"].is_number_integer()) bad(origin, p + "/seed", "expected an integer");
      e.seed = r["seed"].get<long long>();
    }
    e.values = r.value("values", json::object());
    if (!e.values.is_object()) bad(origin, p + "/values", "expected an object");
    if (r.contains("t_discard")) {
      if (!r["t_discard"].is_number() || !(r["t_discard"].get<double>() >= 0))
        bad(origin, p + "/t_discard", "expected a number >= 0 [s]");
      e.t_discard = r["t_discard"].get<double>();
    }
    e.result_hash = str(r, "result_hash", origin, p, false);
    static const std::vector<std::string> statuses = {"done", "failed", "missing", "running"};
    if (std::find(statuses.begin(), statuses.end(), e.status) == statuses.end())
      bad(origin, p + "/status", "unknown status '" + e.status + "' (valid: done, failed, missing, running)");
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace

json IndexEntry::toJson() const {
  json j = {{"id", id}, {"point_id", point_id}, {"seed_index", seed_index}, {"seed", seed},
            {"values", values}, {"scene_hash", scene_hash}, {"path", path}, {"status", status}};
  if (!error.empty()) j["error"] = error;
  if (t_discard) j["t_discard"] = *t_discard;
  if (!result_hash.empty()) j["result_hash"] = result_hash;
  return j;
}

StudyIndex parseStudyIndex(const json& index, const std::string& origin) {
  StudyIndex s;
  // json's own type_error for a non-object index or a non-string name, as the analysis always gave.
  const std::string name = index.value("name", std::string());
  if (index.contains("name")) s.name = name;
  s.program_version = index.contains("program_version") && index["program_version"].is_string()
                          ? index["program_version"].get<std::string>()
                          : "";
  if (index.contains("grid_keys")) {
    if (!index["grid_keys"].is_array()) bad(origin, "/grid_keys", "expected an array of strings");
    for (const auto& k : index["grid_keys"]) {
      if (!k.is_string()) bad(origin, "/grid_keys", "expected an array of strings");
      s.grid_keys.push_back(k.get<std::string>());
    }
  }
  s.realizations = parseRealizations(index, origin);
  if (index.contains("points") && index["points"].is_array()) {
    for (std::size_t i = 0; i < index["points"].size(); ++i) {
      const json& p = index["points"][i];
      const std::string path = "/points/" + std::to_string(i);
      if (!p.is_object()) bad(origin, path, "expected an object");
      IndexPoint pt;
      pt.point_id = str(p, "point_id", origin, path);
      pt.scene_hash = str(p, "scene_hash", origin, path, false);
      pt.values = p.value("values", json::object());
      pt.sample = p.value("sample", json(nullptr));
      s.points.push_back(std::move(pt));
    }
  }
  s.analysis = index.value("analysis", json(nullptr));
  s.developed = index.value("developed", json(nullptr));
  if (index.contains("warnings")) {
    if (!index["warnings"].is_array()) bad(origin, "/warnings", "expected an array of strings");
    for (std::size_t i = 0; i < index["warnings"].size(); ++i) {
      if (!index["warnings"][i].is_string()) bad(origin, "/warnings/" + std::to_string(i), "expected a string");
      s.warnings.push_back(index["warnings"][i].get<std::string>());
    }
  }
  return s;
}

StudyIndex readStudyIndex(const std::string& path) {
  // A regular file (core/util/TextFile.hpp): never a device or FIFO read forever. At most 1 GiB,
  // not the 16 MiB of a spec or scene: the ensemble plans up to 10^6 realizations, and the index
  // takes about 0.6 to 0.9 kB for each (16 MiB held only about 28000).
  const std::string text = readTextFile(path, "study index", std::size_t{1} << 30);
  json index;
  try {
    index = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw SceneError(path + ": not valid JSON: " + e.what());
  }
  if (!index.is_object()) throw SceneError(path + ": expected a JSON object");
  return parseStudyIndex(index, path);
}

}  // namespace riser::analysis
