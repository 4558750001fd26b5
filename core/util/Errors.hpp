#pragma once
//! The exception hierarchy of riser. Library code throws; only the CLI maps to exit codes:
//! SceneError (bad input) -> 2, everything else -> 1.
#include <cstdio>
#include <stdexcept>
#include <string>

namespace riser {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
//! Bad input: a scene or spec that is malformed, of the wrong type or out of range.
//! The message starts with the JSON path or the file name.
struct SceneError : Error {
  using Error::Error;
  //! "origin: pointer: detail", with the pointer and the detail kept apart, so that a layer above
  //! can say the same detail against its own path (a study names the spec key that set `pointer`).
  SceneError(const std::string& origin, const std::string& pointer, const std::string& detail)
      : Error(origin + ": " + pointer + ": " + detail), pointer_(pointer), detail_(detail) {}
  //! The JSON pointer the error is about ("" when the message names no single key).
  const std::string& pointer() const { return pointer_; }
  //! The message without its origin and pointer (the whole message when there is no pointer).
  std::string detail() const { return pointer_.empty() ? what() : detail_; }

 private:
  std::string pointer_, detail_;
};
//! A numerical failure during a run (non-converged solve past its limit, NaN, bound violated).
struct SolverError : Error {
  using Error::Error;
};
//! A file that cannot be read or written.
struct IoError : Error {
  using Error::Error;
};

//! The one form of a command's error on stderr, for every `riser` command: "riser COMMAND: MESSAGE"
//! (COMMAND as "riser run"; a message that already starts with it is not prefixed twice). Returns
//! the exit status: 2 for bad input (SceneError), 1 for everything else.
inline int reportCommandError(const std::string& command, const std::exception& e) {
  const std::string what = e.what();
  std::string prefix = command;  // appended, not `command + ": "` (GCC 12's -Wrestrict misfires on it)
  prefix += ": ";
  std::fprintf(stderr, "%s%s\n", what.rfind(prefix, 0) == 0 ? "" : prefix.c_str(), what.c_str());
  return dynamic_cast<const SceneError*>(&e) ? 2 : 1;
}

}  // namespace riser
