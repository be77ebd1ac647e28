#pragma once
/// @file
/// Plots through Debian's gnuplot (gnuplot-nox, installed by deploy/setup.sh): the caller
/// gives a script that reads its data from files it wrote; the script is written beside
/// the output and gnuplot runs it as a child process (no shell). The PNG appears under its
/// name only once gnuplot succeeded.

#include <string>
#include <vector>

namespace evolve::cli {

/// The first lines of a plot script: a `width` x `height` PNG (pngcairo, sans 11) written
/// to `partial_png`, titled `title` (taken literally: no enhanced-text markup).
std::string PngPreamble(const std::string& partial_png, const std::string& title, int width, int height);

/// Runs `script` (written to `png`.gp, which must `set output` to `partial_png`), renames
/// `partial_png` to `png` and removes the script and `data_files` (the plot's inputs), so
/// nothing but the PNG is left beside it. Returns false and sets `*error` (gnuplot missing,
/// its exit status, no output), leaving the script and the data for a look.
bool RunGnuplot(const std::string& script, const std::string& partial_png, const std::string& png, std::string* error,
                const std::vector<std::string>& data_files = {});

}  // namespace evolve::cli
