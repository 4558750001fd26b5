#pragma once
//! The exception hierarchy of riser. Library code throws; only the CLI maps to exit codes:
//! SceneError (bad input) -> 2, everything else -> 1.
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
};
//! A numerical failure during a run (non-converged solve past its limit, NaN, bound violated).
struct SolverError : Error {
  using Error::Error;
};
//! A file that cannot be read or written.
struct IoError : Error {
  using Error::Error;
};

}  // namespace riser
