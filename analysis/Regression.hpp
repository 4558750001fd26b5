#pragma once
//! Linear effects of inputs on an output: least squares of y on the inputs, each input in units of
//! its sample sd, so a coefficient is the change of y per sd of that input (with t intervals on the
//! residual degrees of freedom), and the standardized regression coefficient SRC = that change over
//! the sd of y (Saltelli et al. 2008, "Global Sensitivity Analysis: The Primer", §1.2.5: for a
//! linear model of independent inputs SRC_i^2 is input i's first-order index and the SRC_i^2 add to
//! R^2). Used for U_L per input sample (UlUnderInputs.hpp) and beside the Sobol' indices of a
//! Saltelli study, where it uses every input sample, not only the design's rows.
#include <cstddef>
#include <string>
#include <vector>

#include "analysis/Stats.hpp"

namespace riser::analysis {

struct LinearEffect {
  double sd = 0;      //!< the input's sample sd
  double per_sd = 0;  //!< change of y per sd of the input
  double se = 0;
  Interval ci{0, 0};
  double src = 0;     //!< per_sd / sd(y)
  Interval src_ci{0, 0};
};

struct LinearEffects {
  std::size_t n = 0, df = 0;  //!< observations, residual degrees of freedom
  double r2 = 0, sd_y = 0;
  std::vector<LinearEffect> effects;  //!< empty: why_not
  std::string why_not;
};

//! x[i] the inputs of observation i (all of the same size d), y[i] its output. Needs n >= d + 3
//! and every input and y varying; else why_not says what is missing.
LinearEffects standardizedEffects(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                                  double confidence);

}  // namespace riser::analysis
