// evolve experiment: the paper's experiments from one command (issue 17). `list` shows each
// experiment's cells and which are done, `run` runs what is not done (here one cell after
// another, or one Slurm job per cell), `report` writes docs/RESULTS.md from the results.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "coordinator/experiment_spec.h"
#include "deploy/cli/flag_parser.h"
#include "deploy/cli/process_group.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/evolve/commands.h"
#include "deploy/evolve/experiment_report.h"
#include "deploy/evolve/experiment_runner.h"

namespace evolve::cli {
namespace fs = std::filesystem;
namespace {

const char* kUsage =
    "usage: evolve experiment list [--out DIR] [--spec F.json]\n"
    "       evolve experiment run NAME [--seeds 3|0,1,2|0-2] [--cell ID] [--slurm] [--out DIR]\n"
    "       evolve experiment run --spec F.json [...]\n"
    "       evolve experiment report [--out DIR] [--md docs/RESULTS.md] [--figures docs/figures]\n"
    "Experiments: sft50, oneshot, crosstask, sampling, horizon, oracle (the paper's tables), or a JSON spec.\n";

void AddCommon(FlagParser* f) {
  f->Add("out", "results", "results folder: OUT/<experiment>/<cell>/result.json, shared artefacts in OUT/shared/");
  f->Add("spec", "", "an experiment described in a JSON file instead of a built-in one");
  f->Add("seeds", "", "seeds of every cell: a count (3: seeds 0-2), a list (0,1,2) or a range (0-2) (default: the experiment's)");
}

// The experiment NAME or --spec, with --seeds applied.
ExperimentSpec Resolve(const std::string& name, const FlagParser& flags, const std::string& prog) {
  ExperimentSpec spec;
  if (!flags.Get("spec").empty()) {
    std::ifstream in(flags.Get("spec"));
    if (!in) throw UsageError(prog + ": --spec: cannot read '" + flags.Get("spec") + "'");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string error;
    if (!ParseExperimentSpec(text, flags.Get("spec"), &spec, &error)) throw UsageError(prog + ": --spec: " + error);
    if (!name.empty() && name != spec.name)
      throw UsageError(prog + ": the spec file describes '" + spec.name + "', not '" + name + "'");
  } else {
    std::string names;
    for (const auto& e : BuiltinExperiments()) {
      names += (names.empty() ? "" : ", ") + e.name;
      if (e.name == name) spec = e;
    }
    if (name.empty()) throw UsageError(prog + ": name an experiment (" + names + ") or give --spec F.json");
    if (spec.name.empty()) throw UsageError(prog + ": unknown experiment '" + name + "'; accepted: " + names);
  }
  if (flags.Has("seeds") && !flags.Get("seeds").empty()) {
    const std::string text = flags.Get("seeds");
    std::vector<int> seeds;
    std::string error;
    if (text.find_first_not_of("0123456789") == std::string::npos && !text.empty() && text.size() < 4) {
      const int n = std::stoi(text);
      if (n < 1) throw UsageError(prog + ": --seeds: a count must be >= 1, got " + text);
      for (int i = 0; i < n; ++i) seeds.push_back(i);
    } else if (!ParseSeedList(text, &seeds, &error)) {
      throw UsageError(prog + ": --seeds: " + error);
    }
    std::vector<ExperimentCell> cells;
    std::set<std::string> seen;
    for (ExperimentCell c : spec.cells) {
      c.seed = 0;
      if (!seen.insert(c.Id()).second) continue;
      for (int s : seeds) {
        c.seed = s;
        cells.push_back(c);
      }
    }
    spec.cells = cells;
  }
  return spec;
}

std::string SelfPath() { return fs::read_symlink("/proc/self/exe").string(); }

int List(int argc, char** argv) {
  FlagParser flags("evolve experiment list", "Every experiment, its cells, which are done and the CPU time each took.");
  AddCommon(&flags);
  if (!flags.Parse(argc, argv)) return 0;
  std::vector<ExperimentSpec> specs = BuiltinExperiments();
  if (!flags.Get("spec").empty()) specs = {Resolve("", flags, "evolve experiment list")};
  for (const auto& e : specs) {
    ExperimentRunner runner(e, flags.Get("out"), SelfPath());
    int done = 0;
    for (const auto& c : e.cells) done += runner.CellDone(c);
    std::printf("%s: %s (%d of %zu cells done)\n", e.name.c_str(), e.title.c_str(), done, e.cells.size());
    for (const auto& c : e.cells) {
      if (runner.CellDone(c)) {
        std::ifstream in(runner.ResultPath(c));
        const auto r = nlohmann::json::parse(in);
        const std::string reused = r.value("reused_from", std::string());
        const std::string continued = r.value("continued_from", std::string());
        const std::string from = !reused.empty()    ? "  (the run of " + reused + ")"
                                 : !continued.empty() ? "  (continued from " + continued + ")"
                                                      : "";
        std::printf("  done     %-44s SFT %5.1f%% -> %5.1f%%  cpu %6.1f min%s\n", c.Id().c_str(),
                    100 * r["sft_success"].get<double>(), 100 * r["ttt_success"].get<double>(), r.value("cpu_s", 0.0) / 60,
                    from.c_str());
      } else {
        const bool started = fs::exists(runner.CellDir(c));
        const std::string from = started && fs::exists(runner.CellDir(c) + "/continued_from.json")
                                     ? "  (continuing " + e.continues + "/" + c.Id() + ")"
                                 : !started && !e.continues.empty() ? "  (to continue " + e.continues + "'s run if finished)"
                                                                    : "";
        std::printf("  %-8s %s%s\n", started ? "started" : "to run", c.Id().c_str(), from.c_str());
      }
    }
  }
  return 0;
}

// The last lines of each slurm-*.out in `dir` on stderr: why a cell's job ended without a result.
void PrintSlurmLogTails(const std::string& dir, size_t lines = 15) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("slurm-", 0) != 0) continue;
    std::ifstream in(e.path());
    std::deque<std::string> tail;
    for (std::string l; std::getline(in, l);) {
      tail.push_back(l);
      if (tail.size() > lines) tail.pop_front();
    }
    std::fprintf(stderr, "  last %zu lines of %s:\n", tail.size(), e.path().c_str());
    for (const auto& l : tail) std::fprintf(stderr, "    %s\n", l.c_str());
  }
}

// One Slurm job per cell that is not done; waits until they have all left the queue.
int RunSlurm(const ExperimentSpec& spec, ExperimentRunner& runner, const FlagParser& flags) {
  std::vector<std::pair<std::string, std::string>> jobs;  // (job id, cell id)
  for (const auto& c : spec.cells) {
    if (runner.CellDone(c)) continue;
    fs::create_directories(runner.CellDir(c));
    std::string wrap = SelfPath() + " experiment run " + (flags.Get("spec").empty() ? spec.name : "--spec " + fs::absolute(flags.Get("spec")).string()) +
                       " --cell " + c.Id() + " --out " + fs::absolute(flags.Get("out")).string();
    if (flags.Has("seeds") && !flags.Get("seeds").empty()) wrap += " --seeds " + flags.Get("seeds");
    const std::string cmd = "sbatch --parsable --job-name=evolve_" + spec.name + " --output=" + runner.CellDir(c) +
                            "/slurm-%j.out --wrap '" + wrap + "'";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[128] = "";
    const bool got = p && std::fgets(buf, sizeof(buf), p);
    const int status = p ? pclose(p) : -1;
    if (!got || status != 0) throw std::runtime_error("sbatch refused cell " + c.Id() + " (" + cmd + ")");
    std::string id(buf);
    id = id.substr(0, id.find_first_of(";\n"));
    jobs.push_back({id, c.Id()});
    std::printf("submitted %s as Slurm job %s\n", c.Id().c_str(), id.c_str());
  }
  if (jobs.empty()) {
    std::printf("%s: every cell is done\n", spec.name.c_str());
    return 0;
  }
  std::string ids;
  for (const auto& [j, c] : jobs) ids += (ids.empty() ? "" : ",") + j;
  ProgressBar bar("slurm " + spec.name, static_cast<long>(jobs.size()));
  size_t left = jobs.size();
  int squeue_failures = 0;
  while (left > 0) {
    if (StopRequested()) {
      std::system(("scancel " + ids).c_str());
      throw std::runtime_error("stopped: the jobs were cancelled; run again to go on");
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));
    FILE* p = popen(("squeue -h -o %i -j " + ids + " 2>/dev/null").c_str(), "r");
    size_t queued = 0;
    char line[128];
    while (p && std::fgets(line, sizeof(line), p)) ++queued;
    // A squeue that failed (a busy or restarting slurmctld) prints nothing: that says
    // nothing about the jobs, so it is asked again rather than read as "all finished".
    if (!p || pclose(p) != 0) {
      if (++squeue_failures * 2 > 120)
        throw std::runtime_error("squeue has failed for 2 minutes (jobs " + ids + "); the jobs go on; run again to wait for them");
      continue;
    }
    squeue_failures = 0;
    if (queued < left) bar.Add(static_cast<long>(left - queued));
    left = queued;
  }
  bar.Finish();
  int failed = 0;
  for (const auto& c : spec.cells)
    if (!runner.CellDone(c)) {
      std::fprintf(stderr, "cell %s has no result; see %s/slurm-*.out\n", c.Id().c_str(), runner.CellDir(c).c_str());
      PrintSlurmLogTails(runner.CellDir(c));
      ++failed;
    }
  return failed ? 1 : 0;
}

int Run(int argc, char** argv) {
  std::string name;
  int first = 1;
  if (argc >= 2 && std::string(argv[1]).rfind("--", 0) != 0) {
    name = argv[1];
    first = 2;
  }
  const std::string prog = "evolve experiment run";
  FlagParser flags(prog, "Runs the cells of an experiment that are not done (a cut-off run goes on where it stopped).");
  AddCommon(&flags);
  flags.Add("cell", "", "run this cell only (its id, as `list` shows it)");
  flags.AddSwitch("slurm", "submit one Slurm job per cell (sbatch) and wait for them");
  if (!flags.Parse(argc, argv, first)) return 0;
  const ExperimentSpec spec = Resolve(name, flags, prog);
  ExperimentRunner runner(spec, flags.Get("out"), SelfPath());
  try {
    runner.CheckAndWriteManifest();
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": " + e.what());
  }
  InstallStopSignals();
  if (flags.Switch("slurm")) return RunSlurm(spec, runner, flags);
  std::vector<ExperimentCell> todo;
  for (const auto& c : spec.cells)
    if (flags.Get("cell").empty() || c.Id() == flags.Get("cell")) todo.push_back(c);
  if (todo.empty()) throw UsageError(prog + ": no cell '" + flags.Get("cell") + "' in " + spec.name + " (see evolve experiment list)");
  long done_before = 0;
  for (const auto& c : todo) done_before += runner.CellDone(c);
  ProgressBar bar(spec.name, static_cast<long>(todo.size()), done_before);
  int ran = 0;
  for (const auto& c : todo) {
    if (runner.CellDone(c)) continue;
    runner.RunCell(c, [&](const std::string& stage) { bar.Add(0, c.Id() + ": " + stage); });
    ++ran;
    bar.Add(1, c.Id() + ": done");
  }
  bar.Finish();
  std::printf("%s: %d cell(s) run, %zu done before\n", spec.name.c_str(), ran, todo.size() - ran);
  return 0;
}

int Report(int argc, char** argv) {
  FlagParser flags("evolve experiment report", "Writes docs/RESULTS.md (and its plots) from the cells' results.");
  AddCommon(&flags);
  flags.Add("md", "docs/RESULTS.md", "the report");
  flags.Add("figures", "docs/figures", "folder of its plots");
  flags.Add("specs", "docs/experiments", "folder of experiment JSON files reported after the built-in ones (without --spec)");
  if (!flags.Parse(argc, argv)) return 0;
  std::vector<ExperimentSpec> specs = BuiltinExperiments();
  if (!flags.Get("spec").empty()) {
    specs = {Resolve("", flags, "evolve experiment report")};
  } else if (fs::is_directory(flags.Get("specs"))) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(flags.Get("specs")))
      if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      std::ifstream in(f);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      ExperimentSpec s;
      std::string error;
      if (!ParseExperimentSpec(text, f.string(), &s, &error)) throw UsageError("evolve experiment report: " + error);
      specs.push_back(s);
    }
  }
  const fs::path md = flags.Get("md"), figures = flags.Get("figures");
  const std::string link = fs::relative(fs::absolute(figures), fs::absolute(md).parent_path()).string();
  WriteExperimentReport(specs, flags.Get("out"), md.string(), figures.string(), link);
  std::printf("wrote %s\n", md.string().c_str());
  return 0;
}

}  // namespace

int Experiment(int argc, char** argv) {
  const std::string sub = argc >= 2 ? argv[1] : "";
  if (sub == "list") return List(argc - 1, argv + 1);
  if (sub == "run") return Run(argc - 1, argv + 1);
  if (sub == "report") return Report(argc - 1, argv + 1);
  if (sub == "--help" || sub == "-h") {
    std::printf("%s", kUsage);
    return 0;
  }
  throw UsageError(std::string("evolve experiment: expected list, run or report\n") + kUsage);
}

}  // namespace evolve::cli
