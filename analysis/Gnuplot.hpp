#pragma once
//! gnuplot as a child process: a data file and a script are written, then `gnuplot script` runs.
//! The executable is $RISER_GNUPLOT if set (empty or missing: plots are off), else `gnuplot` on
//! PATH. The terminal is pngcairo when it works, else png.
#include <string>

namespace riser::analysis {

class Gnuplot {
 public:
  //! Locates gnuplot and probes its terminals. Never throws; `available()` tells.
  static Gnuplot locate();
  bool available() const { return !exe_.empty(); }
  const std::string& why() const { return why_; }          //!< when not available
  const std::string& terminal() const { return terminal_; }
  const std::string& executable() const { return exe_; }
  //! Runs one script; stderr goes to `logPath`. Returns false (with `err`) on failure.
  bool run(const std::string& scriptPath, const std::string& logPath, std::string* err) const;

 private:
  std::string exe_, terminal_, why_;
};

}  // namespace riser::analysis
