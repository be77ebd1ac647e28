#include "deploy/evolve/gnuplot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace evolve::cli {

std::string PngPreamble(const std::string& partial_png, const std::string& title, int width, int height) {
  return "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
         " font 'sans,11'\nset output '" + partial_png + "'\nset title \"" + title + "\" noenhanced\n";
}

bool RunGnuplot(const std::string& script, const std::string& partial_png, const std::string& png, std::string* error,
                const std::vector<std::string>& data_files) {
  const std::string script_path = png + ".gp";
  {
    std::ofstream f(script_path, std::ios::trunc);
    f << script;
    if (!f) {
      *error = "cannot write " + script_path;
      return false;
    }
  }
  const pid_t pid = fork();
  if (pid < 0) {
    *error = "cannot start gnuplot (fork failed)";
    return false;
  }
  if (pid == 0) {
    execlp("gnuplot", "gnuplot", script_path.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    *error = WIFEXITED(status) && WEXITSTATUS(status) == 127
                 ? "gnuplot is not installed (deploy/setup.sh installs gnuplot-nox)"
                 : "gnuplot failed on " + script_path + " (status " + std::to_string(status) + ")";
    return false;
  }
  std::error_code ec;
  if (!std::filesystem::exists(partial_png, ec)) {
    *error = "gnuplot wrote no " + partial_png;
    return false;
  }
  std::filesystem::rename(partial_png, png, ec);
  if (ec) {
    *error = "cannot move " + partial_png + " to " + png + ": " + ec.message();
    return false;
  }
  std::filesystem::remove(script_path, ec);
  for (const auto& f : data_files) std::filesystem::remove(f, ec);
  return true;
}

}  // namespace evolve::cli
