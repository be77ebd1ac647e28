#pragma once
/// @file
/// Plots through Debian's gnuplot (gnuplot-nox, installed by deploy/setup.sh): the caller
/// gives a script that reads its data from files it wrote; the script is written beside
/// the output and gnuplot runs it as a child process (no shell). The PNG appears under its
/// name only once gnuplot succeeded.

#include <string>

namespace evolve::cli {

/// Runs `script` (which must `set output` to `partial_png`) and renames `partial_png` to
/// `png`. Returns false and sets `*error` (gnuplot missing, its exit status, no output).
/// The first lines of a plot script: a `width` x `height` PNG (pngcairo, sans 11) written
/// to `partial_png`, titled `title` (taken literally: no enhanced-text markup).
std::string PngPreamble(const std::string& partial_png, const std::string& title, int width, int height);

bool RunGnuplot(const std::string& script, const std::string& partial_png, const std::string& png, std::string* error);

}  // namespace evolve::cli
