#include "deploy/evolve/experiment_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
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

// The smallest and largest of the values added so far.
struct Extent {
  bool any = false;
  double lo = 0, hi = 0;
  void Add(double v) {
    lo = any ? std::min(lo, v) : v;
    hi = any ? std::max(hi, v) : v;
    any = true;
  }
  void Add(double a, double b) {
    Add(a);
    Add(b);
  }
  // gnuplot's "set Xrange [lo-pad:hi+pad]" when every value is the same (gnuplot would warn
  // "empty X range" and pick one itself); otherwise nothing, and gnuplot's own range.
  std::string RangeIfFlat(const char* axis, double pad) const {
    if (!any || lo != hi) return "";
    return std::string("set ") + axis + "range [" + Fmt("%g", lo - pad) + ":" + Fmt("%g", hi + pad) + "]\n";
  }
};

// Mean over seeds of `series` (iteration -> value) per group, as a gnuplot data file with
// one block per group, then the plot.
void PlotSeries(const std::map<std::string, std::map<int, std::vector<double>>>& groups, const std::string& title,
                const std::string& ylabel, const std::string& png) {
  const std::string data = png + ".dat";
  std::ofstream f(data, std::ios::trunc);
  std::string plot = "plot ";
  int block = 0;
  Extent y, x;
  for (const auto& [name, by_it] : groups) {
    f << "# " << name << "\n";
    for (const auto& [it, v] : by_it) {
      const double m = Of(v).mean;
      f << it << " " << m << "\n";
      y.Add(m);
      x.Add(it);
    }
    f << "\n\n";
    plot += std::string(block ? ", \\\n     " : "") + "'" + data + "' index " + std::to_string(block) +
            " using 1:2 with linespoints lw 2 title \"" + name + "\" noenhanced";
    ++block;
  }
  f.close();
  const std::string partial = PartialPath(png);
  // A flat series (every hacking share 0, say) or one iteration gets a range around its
  // value: gnuplot would warn "empty y range" (or x) and pick one itself.
  const std::string yrange = y.RangeIfFlat("y", std::max(0.05, 0.1 * std::abs(y.hi))) + x.RangeIfFlat("x", 1);
  const std::string script = PngPreamble(partial, title, 900, 560) + "set xlabel 'TTT iteration'\nset ylabel \"" + ylabel +
                             "\" noenhanced\nset grid\nset key below\n" + yrange + plot + "\n";
  std::string error;
  if (!RunGnuplot(script, partial, png, &error, {data})) throw std::runtime_error("evolve experiment report: " + error);
}

// One row per experiment whose suites have one row each: the gains of its runs per suite.
struct GlanceRow {
  std::string name;
  std::map<std::string, std::vector<double>> gains;  // suite -> gain of each run, points
  /// The gains of `suite`'s runs; nullptr when none ran.
  const std::vector<double>* GainsOf(const std::string& suite) const {
    auto it = gains.find(suite);
    return it == gains.end() || it->second.empty() ? nullptr : &it->second;
  }
};

const char* const kSuites[] = {"spatial", "object", "goal", "long"};
const char* const kColours[] = {"#9400d3", "#009e73", "#56b4e9", "#e69f00"};  // one per suite, whichever are drawn

// Mean gain per experiment and suite as clustered bars with the sd as error bars.
void PlotGlance(const std::vector<GlanceRow>& rows, const std::string& png) {
  const std::string data = png + ".dat";
  std::ofstream f(data, std::ios::trunc);
  Extent y;
  f << "# experiment";
  for (const char* suite : kSuites) f << " " << suite << "_mean " << suite << "_sd";
  f << "\n";
  for (const auto& r : rows) {
    f << "\"" << r.name << "\"";
    for (const char* suite : kSuites) {
      const std::vector<double>* g = r.GainsOf(suite);
      if (!g) {
        f << " NaN NaN";
        continue;
      }
      const Stats st = Of(*g);
      f << " " << st.mean << " " << st.sd;
      y.Add(st.mean - st.sd, st.mean + st.sd);
    }
    f << "\n";
  }
  f.close();
  // Every gain 0 (a tiny experiment): a range around it, as PlotSeries does.
  const std::string yrange = y.RangeIfFlat("y", 1);
  const std::string partial = PartialPath(png);
  // Only the suites some experiment measured: gnuplot refuses a histogram with no valid point.
  std::string plot = "plot ";
  bool first = true;
  for (int k = 0; k < 4; ++k) {
    bool any = false;
    for (const auto& r : rows) any |= r.GainsOf(kSuites[k]) != nullptr;
    if (!any) continue;
    plot += std::string(first ? "" : ", \\\n     ") + "'" + data + "' using " + std::to_string(2 + 2 * k) + ":" +
            std::to_string(3 + 2 * k) + (first ? ":xtic(1)" : "") + " title '" + kSuites[k] + "' lc rgb '" + kColours[k] + "'";
    first = false;
  }
  const std::string script =
      PngPreamble(partial, "gain of TTT over its SFT start per experiment and suite (mean over seeds, sd as bars)",
                  1400, 620) +
      "set ylabel 'points'\nset grid ytics\nset key top left\nset style data histograms\n"
      "set style histogram errorbars gap 2 lw 1\nset style fill solid 0.8 border -1\nset boxwidth 0.9\n"
      "set xtics rotate by -30 noenhanced font ',9'\nset xzeroaxis lt -1\n" + yrange + plot + "\n";
  std::string error;
  if (!RunGnuplot(script, partial, png, &error, {data})) throw std::runtime_error("evolve experiment report: " + error);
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
  std::vector<GlanceRow> glance;
  std::ostringstream body;
  for (const ExperimentSpec& e : specs) {
    std::map<std::string, nlohmann::json> results;  // by cell id
    for (const auto& c : e.cells) {
      const std::string p = out + "/" + e.name + "/" + c.Id() + "/result.json";
      if (!fs::exists(p)) continue;
      std::ifstream in(p);
      results[c.Id()] = nlohmann::json::parse(in);
    }
    body << "\n## " << e.name << ": " << e.title << "\n\n";
    double cpu = 0;
    for (const auto& [id, r] : results) cpu += r.value("cpu_s", 0.0);
    body << "Cells done: " << results.size() << " of " << e.cells.size() << "; CPU time spent on them: "
       << Fmt("%.2f", cpu / 3600) << " h (stages shared between cells are counted in the cell that ran them).\n\n";
    // Rows in the spec's order.
    std::vector<std::pair<std::string, std::string>> keys;
    for (const auto& c : e.cells)
      if (std::find(keys.begin(), keys.end(), std::make_pair(c.row, c.suite)) == keys.end()) keys.push_back({c.row, c.suite});
    const bool with_critic = e.critic_eval;
    body << "| row | suite | SFT | after TTT | gain (points) | runs (seed: after) |" << (with_critic ? " critic calls / rollout, F1 |" : "")
       << " paper |\n|---|---|---|---|---|---|" << (with_critic ? "---|" : "") << "---|\n";
    std::map<std::string, std::map<int, std::vector<double>>> reward_series, hacking_series, success_series, pair_series,
        gap_series, kept_series, kept_mean;
    std::map<std::string, std::string> kept_suite;  // each kept line's suite (a plot per suite)
    std::map<std::string, std::vector<double>> glance_gains;  // suite -> gains
    std::map<std::string, int> rows_of_suite;
    for (const auto& [row, suite] : keys) ++rows_of_suite[suite];
    bool any_async = false, any_reused = false;
    std::string trend_rows;  // the audit's per-task trends, a table row per cell that has them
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
        const std::string reused = r.value("reused_from", std::string());
        runs += (runs.empty() ? "" : ", ") + std::to_string(c.seed) + ": " + Fmt("%.1f", ttt.back()) +
                (r.value("synchronous", false) ? "" : " (async)") +
                (reused.empty() ? "" : " (= " + reused.substr(0, reused.find('/')) + ")");
        any_async |= !r.value("synchronous", false);
        any_reused |= !reused.empty();
        if (r.contains("critic_eval"))
          critic = Fmt("%.1f", r["critic_eval"]["critic_calls_per_rollout"].get<double>()) + ", " +
                   Fmt("%.3f", r["critic_eval"]["f1"].get<double>());
        const std::string group = row + " (" + suite + ")";
        for (const auto& x : r["reward_by_iteration"])
          if (x["mean_reward"].is_number()) reward_series[group][x["iteration"].get<int>()].push_back(x["mean_reward"]);
        // The greedy policy on the fixed init states part way (checkpoint_every), from the start.
        // Every seed's line is drawn (the bad ones included), and their mean where there are several.
        if (r.contains("ttt_by_iteration")) {
          const std::string line = group + ", seed " + std::to_string(c.seed);
          auto& seed_line = kept_series[line];
          kept_suite[line] = kept_suite[group] = suite;
          seed_line[0].push_back(sft.back());
          for (const auto& x : r["ttt_by_iteration"])
            seed_line[x["iterations"].get<int>()].push_back(100 * x["success"].get<double>());
          for (const auto& [it, v] : seed_line) kept_mean[group][it].push_back(v.back());
        }
        if (r.contains("audit_task_trends") && !r["audit_task_trends"].empty()) {
          const auto& trends = r["audit_task_trends"];
          std::string fooled;
          int rose = 0, fell = 0;
          for (const auto& t : trends) {
            if (t["fooled"].get<bool>()) fooled += (fooled.empty() ? "" : " ") + std::to_string(t["task"].get<int>());
            rose += t["failure_reward_first"].is_number() && t["failure_reward_last"].is_number() &&
                    t["failure_reward_last"].get<double>() > t["failure_reward_first"].get<double>();
            fell += t["success_first"].is_number() && t["success_last"].is_number() &&
                    t["success_last"].get<double>() < t["success_first"].get<double>();
          }
          const auto& q = trends[0];
          const std::string of = " of " + std::to_string(trends.size());
          trend_rows += "| " + group + ", seed " + std::to_string(c.seed) + " | " +
                        std::to_string(q["first"][0].get<int>()) + "-" + std::to_string(q["first"][1].get<int>()) +
                        " against " + std::to_string(q["last"][0].get<int>()) + "-" +
                        std::to_string(q["last"][1].get<int>()) + " | " + std::to_string(rose) + of + " | " +
                        std::to_string(fell) + of + " | " + (fooled.empty() ? "none" : fooled) + " |\n";
        }
        for (const auto& x : r["audit_by_iteration"]) {
          if (x["iteration"].get<int>() < 0) continue;
          if (x["hacking"].is_number()) hacking_series[group][x["iteration"].get<int>()].push_back(x["hacking"]);
          if (x.contains("oracle_success") && x["oracle_success"].is_number())
            success_series[group][x["iteration"].get<int>()].push_back(x["oracle_success"]);
          if (x.contains("pair_accuracy") && x["pair_accuracy"].is_number())
            pair_series[group][x["iteration"].get<int>()].push_back(x["pair_accuracy"]);
          // (audits before the split have neither; an iteration with no success or no failure has null)
          if (x.contains("reward_of_successes") && x["reward_of_successes"].is_number() &&
              x.contains("reward_of_failures") && x["reward_of_failures"].is_number())
            gap_series[group][x["iteration"].get<int>()].push_back(x["reward_of_successes"].get<double>() -
                                                                   x["reward_of_failures"].get<double>());
        }
      }
      const Stats s = Of(sft), t = Of(ttt), g = Of(gain);
      if (!gain.empty()) glance_gains[suite].insert(glance_gains[suite].end(), gain.begin(), gain.end());
      const auto paper = e.paper.find(row + "|" + suite);
      body << "| " << row << " | " << suite << " | " << (s.n ? Fmt("%.1f", s.mean) : "-") << " | "
         << (t.n ? Fmt("%.1f ± %.1f", t.mean, t.sd) + " (n = " + std::to_string(t.n) + ")" : "not run") << " | "
         << (g.n ? Fmt("%+.1f ± %.1f", g.mean, g.sd) : "-") << " | " << runs << " |"
         << (with_critic ? " " + (critic.empty() ? std::string("-") : critic) + " |" : "") << " "
         << (paper != e.paper.end() ? paper->second : "-") << " |\n";
    }
    for (const auto& [group, by_it] : kept_mean) {
      if (by_it.begin()->second.size() < 2) continue;
      const std::string line = group + ", mean of " + std::to_string(by_it.begin()->second.size()) + " seeds";
      kept_series[line] = by_it;
      kept_suite[line] = kept_suite[group];
    }
    bool one_row_each = true;
    for (const auto& [suite, n] : rows_of_suite) one_row_each &= n == 1;
    if (one_row_each && !glance_gains.empty()) glance.push_back({e.name, glance_gains});
    if (any_async)
      body << "\n(async): a run of the asynchronous pipeline (`\"synchronous\": false`, the default before "
            "synchronous GRPO), whose result depends on the machine's load; every other run is synchronous and "
            "reproduces bit for bit from its seeds.\n";
    if (any_reused)
      body << "\n(= X): the same TTT run as experiment X's cell (the same configuration, policy, critics and "
              "evaluation), whose figures it takes instead of running it again.\n";
    if (!results.empty()) {
      // One plot per series that has data: results_<experiment>_<what>.png, linked below the table.
      auto plot = [&](const std::map<std::string, std::map<int, std::vector<double>>>& series, const std::string& what,
                      const std::string& title, const std::string& ylabel) {
        if (series.empty()) return;
        const std::string png = "results_" + e.name + "_" + what + ".png";
        PlotSeries(series, e.name + ":\\n" + title, ylabel, figures_dir + "/" + png);
        body << "\n![" << e.name << " " << what << "](" << figures_link << "/" << png << ")\n";
      };
      plot(reward_series, "reward", "the critic's mean reward per TTT iteration (mean over seeds)", "mean reward");
      plot(hacking_series, "hacking", "reward hacking (critic done, oracle failed) per TTT iteration, offline audit",
           "of the rollouts the critic ended as done, the share the oracle failed");
      plot(success_series, "success",
           "success of the TTT rollouts per iteration (sampled, as trained on; the oracle asked offline by the audit)",
           "share of the rollouts of each iteration the oracle calls successes");
      plot(pair_series, "pairs", "a group's (success, failure) pairs the critic ranks as the oracle does (offline audit)",
           "share of pairs ranked right (ties one half; 0.5 is chance)");
      plot(gap_series, "gap",
           "the critic's mean reward of the oracle's successes less that of its failures (offline audit)",
           "reward gap, successes - failures (0: the critic no longer tells them apart)");
      // One kept plot per suite where there are several (each on its own scale: spatial's 87-95%
      // beside long's 27-45% would flatten both).
      std::map<std::string, std::map<std::string, std::map<int, std::vector<double>>>> kept_of_suite;
      for (const auto& [line, by_it] : kept_series) kept_of_suite[kept_suite[line]][line] = by_it;
      if (kept_of_suite.size() == 1)
        plot(kept_series, "kept", "the kept policy on the fixed init states", "success, % (iteration 0: the SFT start)");
      else
        for (const auto& [suite, series] : kept_of_suite)
          plot(series, "kept_" + suite, "the kept policy on the fixed init states, " + suite,
               "success, % (iteration 0: the SFT start)");
      if (!kept_series.empty()) {
        // The plotted points as a table: each run's kept policy by iteration, and the mean.
        std::set<int> iterations;
        for (const auto& [line, by_it] : kept_series)
          for (const auto& [it, v] : by_it) iterations.insert(it);
        body << "\n| kept policy, success % |";
        for (int it : iterations) body << " " << (it == 0 ? std::string("SFT") : std::to_string(it) + " it.") << " |";
        body << "\n|---|";
        for (size_t i = 0; i < iterations.size(); ++i) body << "---|";
        body << "\n";
        for (const auto& [line, by_it] : kept_series) {
          body << "| " << line << " |";
          for (int it : iterations) {
            auto x = by_it.find(it);
            body << " " << (x == by_it.end() ? std::string("-") : Fmt("%.1f", Of(x->second).mean)) << " |";
          }
          body << "\n";
        }
      }
      if (!trend_rows.empty())
        body << "\n| audit per task (sampled rollouts) | iterations, first quarter against last | tasks whose "
                "failures' reward rose | tasks whose success fell | fooled on tasks (failures' reward up, success down "
                "by more than 2 standard errors) |\n|---|---|---|---|---|\n"
             << trend_rows;
      body << "\nThe success plot is of the rollouts TTT sampled (temperature, horizon stage and init states of each "
            "iteration), judged offline by the audit; the greedy policy is evaluated on the 50 fixed init states per "
            "task before and after"
         << (kept_series.empty() ? " only" : ", and where the run kept its policy part way (the kept plot) there too")
         << ".\n";
    }
    bool builtin = false;
    for (const auto& b : BuiltinExperiments()) builtin |= b.name == e.name;
    body << "\nTo run: `evolve experiment run " << (builtin ? e.name : "--spec <its JSON file>")
       << "` (resumes where it stopped; `--slurm` for one job per cell).\n";
  }
  if (!glance.empty()) {
    md << "\n## Every experiment at a glance\n\n"
       << "Gain of TTT over its SFT start in points, mean ± sample sd over the runs done (n), for each experiment "
          "whose suites have one row each; the mean is over the suites measured, the worst is the worst single run. "
          "The sections below list every run.\n\n"
       << "| experiment | spatial | object | goal | long | mean over suites | worst run |\n|---|---|---|---|---|---|---|\n";
    for (const auto& r : glance) {
      md << "| " << r.name << " |";
      double sum = 0, worst = 1e9;
      int suites = 0;
      for (const char* suite : kSuites) {
        const std::vector<double>* gains = r.GainsOf(suite);
        if (!gains) {
          md << " - |";
          continue;
        }
        const Stats st = Of(*gains);
        md << " " << Fmt("%+.1f", st.mean) << (st.n > 1 ? Fmt(" ± %.1f", st.sd) : "") << " (n = " << st.n << ") |";
        sum += st.mean;
        ++suites;
        for (double g : *gains) worst = std::min(worst, g);
      }
      md << " " << Fmt("%+.1f", sum / suites) << " (" << suites << (suites == 1 ? " suite) | " : " suites) | ") << Fmt("%+.1f", worst) << " |\n";
    }
    const std::string png = "results_glance.png";
    PlotGlance(glance, figures_dir + "/" + png);
    md << "\n![every experiment at a glance](" << figures_link << "/" << png << ")\n";
  }
  md << body.str();
  std::string error;
  if (!nn::AtomicWriteFile(md_path, md.str(), &error)) throw std::runtime_error(error);
}

}  // namespace evolve::cli
