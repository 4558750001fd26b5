#pragma once
//! gnuplot as a child process: a data file and a script are written, then `gnuplot script` runs.
//! The executable is $RISER_GNUPLOT if set (empty or missing: plots are off), else `gnuplot` on
//! PATH. The terminal is pngcairo when it works, else png.
#include <string>

namespace riser::analysis {

//! `set <axis>tics (...)` for a log axis over [lo, hi]: labelled ticks at 1, 2, 3, 5 x 10^k (1 and
//! 3 over more than two decades, 1 over more than four), so that the values between the decades
//! can be read; gnuplot's own log ticks label only the powers of ten, which a range inside one
//! decade may not hold. `base2`: powers of two instead (cluster sizes).
std::string logTics(char axis, double lo, double hi, bool base2 = false);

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
