#include "layout/StudyIndex.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "core/util/Errors.hpp"
#include "core/util/TextFile.hpp"

namespace riser::layout {

using nlohmann::json;

namespace {

constexpr std::array<const char*, 4> kStatusNames = {"missing", "running", "done", "failed"};

[[noreturn]] void bad(const std::string& origin, const std::string& path, const std::string& what) {
  throw SceneError(origin + ": " + path + ": " + what);
}

// One reader's view of one JSON object: each accessor names the path when the value is wrong.
struct Obj {
  const json& o;
  const std::string& origin;
  std::string path;

  bool has(const char* key) const { return o.contains(key); }
  std::string str(const char* key, bool required) const {
    if (!o.contains(key)) {
      if (required) bad(origin, path + "/" + key, "missing");
      return "";
    }
    if (!o[key].is_string()) bad(origin, path + "/" + key, "expected a string");
    return o[key].get<std::string>();
  }
  std::uint64_t count(const char* key, std::uint64_t max) const {
    const json& v = o[key];
    if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<long long>() < 0) || v.get<std::uint64_t>() > max)
      bad(origin, path + "/" + key, "expected an integer in [0, " + std::to_string(max) + "]");
    return v.get<std::uint64_t>();
  }
  std::optional<double> seconds(const char* key) const {
    if (!o.contains(key)) return std::nullopt;
    if (!o[key].is_number() || !(o[key].get<double>() >= 0)) bad(origin, path + "/" + key, "expected a number >= 0 [s]");
    return o[key].get<double>();
  }
  json object(const char* key) const {
    if (!o.contains(key)) return json::object();
    if (!o[key].is_object()) bad(origin, path + "/" + key, "expected an object");
    return o[key];
  }
  std::vector<std::string> strings(const char* key) const {
    std::vector<std::string> out;
    if (!o.contains(key)) return out;
    if (!o[key].is_array()) bad(origin, path + "/" + key, "expected an array of strings");
    for (std::size_t i = 0; i < o[key].size(); ++i) {
      if (!o[key][i].is_string()) bad(origin, path + "/" + key + "/" + std::to_string(i), "expected a string");
      out.push_back(o[key][i].get<std::string>());
    }
    return out;
  }
};

json sampleJson(const DesignSample& s, const std::vector<std::string>& inputs) {
  json j = {{"run", s.run}};
  if (s.saltelli) {
    const auto& role = *s.saltelli;
    j["row"] = role.row;
    j["block"] = role.isA() ? "A" : role.isB() ? "B" : "AB";
    if (!role.isA() && !role.isB()) j["input"] = role.input() < inputs.size() ? inputs[role.input()] : "?";
  }
  return j;
}

// The sample's JSON before its block can be numbered (the inputs' order may come from the samples).
struct RawSample {
  std::size_t point = 0, run = 0, row = 0;
  std::string block, input, path;
};

RawSample parseSample(const Obj& p, std::size_t point) {
  const json& s = p.o["sample"];
  const Obj o{s, p.origin, p.path + "/sample"};
  if (!s.is_object()) bad(p.origin, o.path, "expected an object");
  RawSample r;
  r.point = point;
  r.path = o.path;
  if (!o.has("run")) bad(p.origin, o.path + "/run", "missing");
  r.run = o.count("run", std::uint64_t{1} << 40);
  if (o.has("block") || o.has("row")) {
    r.block = o.str("block", true);
    if (r.block != "A" && r.block != "B" && r.block != "AB")
      bad(p.origin, o.path + "/block", "expected \"A\", \"B\" or \"AB\", got \"" + r.block + "\"");
    if (!o.has("row")) bad(p.origin, o.path + "/row", "missing");
    r.row = o.count("row", std::uint64_t{1} << 40);
    r.input = o.str("input", r.block == "AB");
  }
  return r;
}

// The design's inputs for an index that does not list them (written before `uncertain_inputs`):
// the Saltelli blocks name them by their place in the row; another design's inputs are the point
// keys constant within each input sample that take more than one value across them.
std::vector<std::string> inputsFromSamples(const StudyIndex& s, const std::vector<RawSample>& raw) {
  std::set<std::string> named;
  for (const auto& r : raw)
    if (r.block == "AB") named.insert(r.input);
  if (!named.empty()) {
    const std::size_t perRow = named.size() + 2;
    std::map<std::size_t, std::string> byPosition;
    for (const auto& r : raw)
      if (r.block == "AB" && r.run >= r.row * perRow + 2) byPosition[r.run - r.row * perRow - 2] = r.input;
    std::vector<std::string> out;
    for (std::size_t i = 0; i < named.size(); ++i) out.push_back(byPosition.count(i) ? byPosition[i] : "?");
    return out;
  }
  std::map<std::string, std::map<std::size_t, json>> byRun;  // key -> run -> value
  std::set<std::string> varies;                              // within a run
  for (const auto& r : raw) {
    const json& values = s.points[r.point].values;
    for (auto v = values.begin(); v != values.end(); ++v) {
      auto [it, fresh] = byRun[v.key()].emplace(r.run, v.value());
      if (!fresh && it->second != v.value()) varies.insert(v.key());
    }
  }
  std::vector<std::string> keys;
  for (const auto& [key, runs] : byRun) {
    if (varies.count(key)) continue;
    std::set<std::string> distinct;
    for (const auto& [run, v] : runs) distinct.insert(v.dump());
    if (distinct.size() > 1) keys.push_back(key);
  }
  return keys;
}

void placeSamples(StudyIndex& s, const std::vector<RawSample>& raw, const std::string& origin) {
  if (raw.empty()) return;
  if (s.uncertain_inputs.empty()) s.uncertain_inputs = inputsFromSamples(s, raw);
  const std::size_t d = s.uncertain_inputs.size();
  for (const auto& r : raw) {
    DesignSample ds;
    ds.run = r.run;
    if (!r.block.empty()) {
      sampling::SaltelliRole role;
      role.row = r.row;
      role.block = r.block == "A" ? sampling::kBlockA : sampling::kBlockB;
      if (r.block == "AB") {
        auto it = std::find(s.uncertain_inputs.begin(), s.uncertain_inputs.end(), r.input);
        if (it == s.uncertain_inputs.end())
          bad(origin, r.path + "/input", "'" + r.input + "' is not one of /uncertain_inputs");
        role.block = sampling::blockAB(static_cast<std::size_t>(it - s.uncertain_inputs.begin()));
      }
      if (d == 0 || sampling::saltelliRun(d, role) != r.run)
        bad(origin, r.path, "run " + std::to_string(r.run) + " is not row " + std::to_string(r.row) + ", block " +
                                r.block + " of a Saltelli design of " + std::to_string(d) + " inputs");
      ds.saltelli = role;
    }
    s.points[r.point].sample = ds;
  }
}

}  // namespace

const char* statusName(RunStatus s) { return kStatusNames[static_cast<std::size_t>(s)]; }

std::optional<RunStatus> statusFromName(std::string_view name) {
  for (std::size_t i = 0; i < kStatusNames.size(); ++i)
    if (name == kStatusNames[i]) return static_cast<RunStatus>(i);
  return std::nullopt;
}

json toJson(const StudyIndex& s) {
  json idx;
  if (s.name) idx["name"] = *s.name;
  idx["program_version"] = s.program_version;
  idx["developed"] = s.developed;
  idx["analysis"] = s.analysis;
  if (!s.warnings.empty()) idx["warnings"] = s.warnings;
  idx["grid_keys"] = s.grid_keys;
  if (!s.uncertain_inputs.empty()) idx["uncertain_inputs"] = s.uncertain_inputs;
  if (s.seed_count || s.seed_root) idx["seeds"] = {{"count", s.seed_count.value_or(1)}, {"root", s.seed_root.value_or(0)}};
  idx["updated"] = s.updated;
  json points = json::array();
  for (const auto& p : s.points) {
    json j = {{"point_id", p.point_id}, {"values", p.values}, {"scene_hash", p.scene_hash}};
    if (!p.derived.empty()) j["derived"] = p.derived;
    if (p.sample) j["sample"] = sampleJson(*p.sample, s.uncertain_inputs);
    points.push_back(j);
  }
  idx["points"] = points;
  json reals = json::array();
  json counts = {{"done", 0}, {"running", 0}, {"failed", 0}, {"missing", 0}};
  for (const auto& r : s.realizations) {
    const char* st = statusName(r.status);
    counts[st] = counts[st].get<int>() + 1;
    json j = {{"id", r.id},     {"point_id", r.point_id},     {"seed_index", r.seed_index},
              {"seed", r.seed}, {"values", r.values},         {"scene_hash", r.scene_hash},
              {"path", r.path}, {"status", st}};
    if (r.status == RunStatus::Failed) j["error"] = r.error;
    if (!r.rejected.empty()) j["rejected"] = r.rejected;
    if (r.wall_time) j["wall_time"] = *r.wall_time;
    if (r.t_end) j["t_end"] = *r.t_end;
    if (r.t_discard) j["t_discard"] = *r.t_discard;
    if (!r.result_hash.empty()) j["result_hash"] = r.result_hash;
    reals.push_back(j);
  }
  idx["counts"] = counts;
  idx["realizations"] = reals;
  return idx;
}

std::optional<double> StudyIndex::developedStart() const {
  if (developed.is_object() && developed.contains("t_discard") && developed["t_discard"].is_number())
    return developed["t_discard"].get<double>();
  return std::nullopt;
}

json planJson(const StudyIndex& index) {
  json j = toJson(index);
  j.erase("counts");
  j.erase("updated");
  for (auto& r : j["realizations"]) r.erase("status");
  return j;
}

StudyIndex parseStudyIndex(const json& index, const std::string& origin) {
  if (!index.is_object()) bad(origin, "", "expected a JSON object");
  const Obj top{index, origin, ""};
  StudyIndex s;
  if (top.has("name")) s.name = top.str("name", true);
  s.program_version = index.contains("program_version") && index["program_version"].is_string()
                          ? index["program_version"].get<std::string>()
                          : "";
  s.updated = index.contains("updated") && index["updated"].is_string() ? index["updated"].get<std::string>() : "";
  s.analysis = index.value("analysis", json(nullptr));
  s.developed = index.value("developed", json(nullptr));
  s.warnings = top.strings("warnings");
  s.grid_keys = top.strings("grid_keys");
  s.uncertain_inputs = top.strings("uncertain_inputs");
  if (top.has("seeds")) {
    const Obj seeds{index["seeds"], origin, "/seeds"};
    if (!index["seeds"].is_object()) bad(origin, "/seeds", "expected an object");
    if (seeds.has("count")) s.seed_count = static_cast<int>(seeds.count("count", 1u << 30));
    if (seeds.has("root")) s.seed_root = seeds.count("root", ~std::uint64_t{0});
  }

  std::vector<RawSample> raw;
  if (top.has("points")) {
    if (!index["points"].is_array()) bad(origin, "/points", "expected an array");
    for (std::size_t i = 0; i < index["points"].size(); ++i) {
      const Obj p{index["points"][i], origin, "/points/" + std::to_string(i)};
      if (!p.o.is_object()) bad(origin, p.path, "expected an object");
      IndexPoint pt;
      pt.point_id = p.str("point_id", true);
      pt.scene_hash = p.str("scene_hash", false);
      pt.values = p.object("values");
      pt.derived = p.object("derived");
      if (p.has("sample") && !p.o["sample"].is_null()) raw.push_back(parseSample(p, i));
      s.points.push_back(std::move(pt));
    }
  }
  placeSamples(s, raw, origin);

  if (!top.has("realizations") || !index["realizations"].is_array())
    bad(origin, "/realizations", "missing or not an array");
  const json& rs = index["realizations"];
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const Obj r{rs[i], origin, "/realizations/" + std::to_string(i)};
    if (!r.o.is_object()) bad(origin, r.path, "expected an object");
    IndexRealization e;
    e.id = r.str("id", true);
    e.point_id = r.str("point_id", true);
    e.path = r.str("path", true);
    const std::string status = r.str("status", true);
    e.scene_hash = r.str("scene_hash", true);
    e.error = r.str("error", false);
    e.rejected = r.str("rejected", false);
    if (r.has("seed_index")) e.seed_index = static_cast<int>(r.count("seed_index", 1u << 30));
    if (r.has("seed")) e.seed = r.count("seed", (std::uint64_t{1} << 63) - 1);
    e.values = r.object("values");
    e.wall_time = r.seconds("wall_time");
    e.t_end = r.seconds("t_end");
    e.t_discard = r.seconds("t_discard");
    e.result_hash = r.str("result_hash", false);
    const auto st = statusFromName(status);
    if (!st) bad(origin, r.path + "/status", "unknown status '" + status + "' (valid: done, failed, missing, running)");
    e.status = *st;
    s.realizations.push_back(std::move(e));
  }
  return s;
}

StudyIndex readStudyIndex(const std::string& path) {
  // A regular file (core/util/TextFile.hpp): never a device or FIFO read forever.
  const std::string text = readTextFile(path, "study index", kMaxIndexBytes);
  json index;
  try {
    index = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw SceneError(path + ": not valid JSON: " + e.what());
  }
  if (!index.is_object()) throw SceneError(path + ": expected a JSON object");
  return parseStudyIndex(index, path);
}

}  // namespace riser::layout
