#include "deploy/evolve/experiment_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/gnuplot.h"
#include "learner/nn/atomic_file.h"

namespace evolve::cli {
namespace fs = std::filesystem;

namespace {

struct Stats {
  double mean = 0, sd = 0;
  int n = 0;
};

Stats Of(const std::vector<double>& v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  if (v.size() > 1) {
    for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(s.sd / (v.size() - 1));
  }
  return s;
}

std::string Fmt(const char* f, double a, double b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

// Mean over seeds of `series` (iteration -> value) per group, as a gnuplot data file with
// one block per group, then the plot.
void PlotSeries(const std::map<std::string, std::map<int, std::vector<double>>>& groups, const std::string& title,
                const std::string& ylabel, const std::string& png) {
  const std::string data = png + ".dat";
  std::ofstream f(data, std::ios::trunc);
  std::string plot = "plot ";
  int block = 0;
  for (const auto& [name, by_it] : groups) {
    f << "# " << name << "\n";
    for (const auto& [it, v] : by_it) f << it << " " << Of(v).mean << "\n";
    f << "\n\n";
    plot += std::string(block ? ", \\\n     " : "") + "'" + data + "' index " + std::to_string(block) +
            " using 1:2 with linespoints lw 2 title \"" + name + "\" noenhanced";
    ++block;
  }
  f.close();
  const std::string partial = PartialPath(png);
  const std::string script = PngPreamble(partial, title, 900, 560) + "set xlabel 'TTT iteration'\nset ylabel \"" + ylabel +
                             "\" noenhanced\nset grid\nset key below\n" + plot + "\n";
  std::string error;
  if (!RunGnuplot(script, partial, png, &error)) throw std::runtime_error("evolve experiment report: " + error);
  fs::remove(data);
  fs::remove(png + ".gp");
}

}  // namespace

void WriteExperimentReport(const std::vector<ExperimentSpec>& specs, const std::string& out, const std::string& md_path,
                           const std::string& figures_dir, const std::string& figures_link) {
  std::ostringstream md;
  md << "# Results: the paper's experiments on this benchmark\n\n"
     << "Made by `evolve experiment report` from the cells' `result.json` files under `" << out
     << "/` (run again, it gives this file again). Success rates are on the 50 fixed evaluation init states per task "
        "(or the trials a cell names), in percent; \"after TTT\" is mean ± sample sd over TTT seeds with n, every run "
        "listed; the paper's figures are OpenVLA-OFT on LIBERO, ours a 1.9-3.8 M-parameter policy on this benchmark's "
        "MuJoCo tasks, so they are read side by side, not as equals. Cells not yet run are listed as such.\n";
  fs::create_directories(figures_dir);
  for (const ExperimentSpec& e : specs) {
    std::map<std::string, nlohmann::json> results;  // by cell id
    for (const auto& c : e.cells) {
      const std::string p = out + "/" + e.name + "/" + c.Id() + "/result.json";
      if (!fs::exists(p)) continue;
      std::ifstream in(p);
      results[c.Id()] = nlohmann::json::parse(in);
    }
    md << "\n## " << e.name << ": " << e.title << "\n\n";
    double cpu = 0;
    for (const auto& [id, r] : results) cpu += r.value("cpu_s", 0.0);
    md << "Cells done: " << results.size() << " of " << e.cells.size() << "; CPU time spent on them: "
       << Fmt("%.2f", cpu / 3600) << " h (stages shared between cells are counted in the cell that ran them).\n\n";
    // Rows in the spec's order.
    std::vector<std::pair<std::string, std::string>> keys;
    for (const auto& c : e.cells)
      if (std::find(keys.begin(), keys.end(), std::make_pair(c.row, c.suite)) == keys.end()) keys.push_back({c.row, c.suite});
    const bool with_critic = e.critic_eval;
    md << "| row | suite | SFT | after TTT | gain (points) | runs (seed: after) |" << (with_critic ? " critic calls / rollout, F1 |" : "")
       << " paper |\n|---|---|---|---|---|---|" << (with_critic ? "---|" : "") << "---|\n";
    std::map<std::string, std::map<int, std::vector<double>>> reward_series, hacking_series, success_series;
    bool any_async = false;
    for (const auto& [row, suite] : keys) {
      std::vector<double> sft, ttt, gain;
      std::string runs, critic;
      for (const auto& c : e.cells) {
        if (c.row != row || c.suite != suite) continue;
        auto it = results.find(c.Id());
        if (it == results.end()) {
          runs += (runs.empty() ? "" : ", ") + std::to_string(c.seed) + ": not run";
          continue;
        }
        const auto& r = it->second;
        sft.push_back(100 * r["sft_success"].get<double>());
        ttt.push_back(100 * r["ttt_success"].get<double>());
        gain.push_back(ttt.back() - sft.back());
        runs += (runs.empty() ? "" : ", ") + std::to_string(c.seed) + ": " + Fmt("%.1f", ttt.back()) +
                (r.value("synchronous", false) ? "" : " (async)");
        any_async |= !r.value("synchronous", false);
        if (r.contains("critic_eval"))
          critic = Fmt("%.1f", r["critic_eval"]["critic_calls_per_rollout"].get<double>()) + ", " +
                   Fmt("%.3f", r["critic_eval"]["f1"].get<double>());
        const std::string group = row + " (" + suite + ")";
        for (const auto& x : r["reward_by_iteration"])
          if (x["mean_reward"].is_number()) reward_series[group][x["iteration"].get<int>()].push_back(x["mean_reward"]);
        for (const auto& x : r["audit_by_iteration"]) {
          if (x["iteration"].get<int>() < 0) continue;
          if (x["hacking"].is_number()) hacking_series[group][x["iteration"].get<int>()].push_back(x["hacking"]);
          if (x.contains("oracle_success") && x["oracle_success"].is_number())
            success_series[group][x["iteration"].get<int>()].push_back(x["oracle_success"]);
        }
      }
      const Stats s = Of(sft), t = Of(ttt), g = Of(gain);
      const auto paper = e.paper.find(row + "|" + suite);
      md << "| " << row << " | " << suite << " | " << (s.n ? Fmt("%.1f", s.mean) : "-") << " | "
         << (t.n ? Fmt("%.1f ± %.1f", t.mean, t.sd) + " (n = " + std::to_string(t.n) + ")" : "not run") << " | "
         << (g.n ? Fmt("%+.1f ± %.1f", g.mean, g.sd) : "-") << " | " << runs << " |"
         << (with_critic ? " " + (critic.empty() ? std::string("-") : critic) + " |" : "") << " "
         << (paper != e.paper.end() ? paper->second : "-") << " |\n";
    }
    if (any_async)
      md << "\n(async): a run of the asynchronous pipeline (`\"synchronous\": false`, the default before "
            "synchronous GRPO), whose result depends on the machine's load; every other run is synchronous and "
            "reproduces bit for bit from its seeds.\n";
    if (!results.empty()) {
      const std::string reward_png = "results_" + e.name + "_reward.png", hacking_png = "results_" + e.name + "_hacking.png";
      PlotSeries(reward_series, e.name + ": the critic's mean reward per TTT iteration (mean over seeds)", "mean reward",
                 figures_dir + "/" + reward_png);
      md << "\n![" << e.name << " reward](" << figures_link << "/" << reward_png << ")\n";
      if (!hacking_series.empty()) {
        PlotSeries(hacking_series, e.name + ": reward hacking (critic done, oracle failed) per TTT iteration, offline audit",
                   "of the rollouts the critic ended as done, the share the oracle failed", figures_dir + "/" + hacking_png);
        md << "\n![" << e.name << " hacking](" << figures_link << "/" << hacking_png << ")\n";
      }
      if (!success_series.empty()) {
        const std::string success_png = "results_" + e.name + "_success.png";
        PlotSeries(success_series,
                   e.name + ": success of the TTT rollouts per iteration (sampled, as trained on; the oracle asked offline by the audit)",
                   "share of the rollouts of each iteration the oracle calls successes", figures_dir + "/" + success_png);
        md << "\n![" << e.name << " success](" << figures_link << "/" << success_png << ")\n";
      }
      md << "\nThe success plot is of the rollouts TTT sampled (temperature, horizon stage and init states of each "
            "iteration), judged offline by the audit; the greedy policy is evaluated on the 50 fixed init states per "
            "task before and after only.\n";
    }
    bool builtin = false;
    for (const auto& b : BuiltinExperiments()) builtin |= b.name == e.name;
    md << "\nTo run: `evolve experiment run " << (builtin ? e.name : "--spec <its JSON file>")
       << "` (resumes where it stopped; `--slurm` for one job per cell).\n";
  }
  std::string error;
  if (!nn::AtomicWriteFile(md_path, md.str(), &error)) throw std::runtime_error(error);
}

}  // namespace evolve::cli
