#pragma once
//! The checks and conversions shared by the spec's parsers (SpecParse.cpp, SpecAdaptive.cpp) and
//! its expansion (Spec.cpp): not part of ensemble's interface. Every failure is a SceneError that
//! names the spec file and the JSON path, so each parser only says what it expected.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/Errors.hpp"
#include "ensemble/Spec.hpp"

namespace riser::ensemble::speccheck {

using nlohmann::json;
using nlohmann::ordered_json;

//! The spec file a message names; fail() throws "ORIGIN: PATH: MESSAGE" ("/" for the document).
struct Ctx {
  std::string origin;
  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw SceneError(origin + ": " + (path.empty() ? "/" : path) + ": " + msg);
  }
};

//! A value as spec messages show it (at most 60 characters; scene messages show 40).
std::string dumpForMessage(const json& v);
//! JSON pointer component escaping (RFC 6901), for messages.
std::string esc(const std::string& key);
json toJson(const ordered_json& o);

//! The default scene's value of a dotted key; throws, naming `path` and the closest key, unless
//! `key` names a leaf of the scene.
const json& requireSceneKey(const Ctx& c, const std::string& path, const std::string& key);
//! What a value for this scene leaf must look like, as a phrase for messages ("a number").
std::string expectedOf(const json& leaf, bool plural);
//! `v` has the type (and an array the length) of the scene leaf.
bool matchesLeaf(const json& leaf, const json& v);
//! What resolveScene would store for `v` (integers as integers, other numbers as doubles), so
//! that 5 and 5.0 are one grid point; `v` must match the leaf.
json canonical(const json& leaf, const json& v);

std::uint64_t readUnsigned(const Ctx& c, const std::string& path, const ordered_json& v, std::uint64_t lo,
                           std::uint64_t hi);
double readNumber(const Ctx& c, const std::string& path, const ordered_json& v, double lo, const std::string& desc);
void requireObject(const Ctx& c, const std::string& path, const ordered_json& v);
//! Fails on the first key of `obj` not in `allowed`, naming the closest and the allowed ones.
void checkKeys(const Ctx& c, const std::string& path, const ordered_json& obj, const std::vector<std::string>& allowed);

//! `design.adaptive` into s.design; `fixed` is the path of a /grid or /points the spec also has
//! ("" when it has neither), which an adaptive design does not allow (SpecAdaptive.cpp).
void parseDesign(const Ctx& c, const ordered_json& design, const std::string& fixed, StudySpec& s);

//! `uncertain` into s.uncertain, checked (SpecUncertain.cpp). After /grid, /set and /seeds, which
//! it is checked against. It draws nothing.
void parseUncertain(const Ctx& c, const ordered_json& block, StudySpec& s);
//! The input samples of s.uncertain's design into s.points / s.point_keys / s.point_samples: unit
//! points of the design through each input's transform (a pure function of the parsed block).
void drawUncertainSamples(StudySpec& s);

}  // namespace riser::ensemble::speccheck
