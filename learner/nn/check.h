#pragma once
/// @file
/// Argument checks of the network library, in the spirit of Drake's DRAKE_THROW_UNLESS: a
/// caller's mistake (a matrix of the wrong shape, a mismatched batch) throws
/// std::invalid_argument with the actual values, never reads past a buffer. The checks
/// compare a few integers per layer call, so they stay on in release builds.

#include <stdexcept>
#include <string>

#include "learner/nn/tensor.h"

namespace evolve::nn {

/// Throws std::invalid_argument "`where`: `condition` failed" when `condition` is false.
#define EVOLVE_THROW_UNLESS(condition)                                                              \
  do {                                                                                              \
    if (!(condition)) throw std::invalid_argument(std::string(__func__) + ": " #condition " failed"); \
  } while (0)

/// Text of a matrix's shape, "(rows x cols)".
inline std::string ShapeText(const Mat& m) {
  // Appended piece by piece: GCC 12's -Wrestrict misreads `"(" + std::string&&` at -O3
  // (a false positive, GCC bug 105329).
  std::string text = "(";
  text += std::to_string(m.rows());
  text += " x ";
  text += std::to_string(m.cols());
  text += ")";
  return text;
}

/// Throws unless `m` has `cols` columns and, when `rows` >= 0, `rows` rows. `where` names
/// the layer and call ("Linear::Forward"), `what` the argument ("x").
inline void CheckShape(const char* where, const char* what, const Mat& m, long rows, long cols) {
  if (m.cols() == cols && (rows < 0 || m.rows() == rows)) return;
  throw std::invalid_argument(std::string(where) + ": " + what + " has shape " + ShapeText(m) + ", expected (" +
                              (rows < 0 ? std::string("n") : std::to_string(rows)) + " x " + std::to_string(cols) +
                              ")");
}

}  // namespace evolve::nn
