#include "deploy/evolve/experiment_runner.h"
#include "deploy/evolve/ttt_launch.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "coordinator/ttt_config.h"
#include "deploy/cli/process_group.h"
#include "deploy/cli/stop_signal.h"
#include "deploy/evolve/cli_common.h"
#include "learner/nn/atomic_file.h"

namespace evolve::cli {
namespace fs = std::filesystem;

namespace {

double ChildrenCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  return nlohmann::json::parse(in);
}

void WriteJson(const std::string& path, const nlohmann::json& j) {
  std::string error;
  if (!nn::AtomicWriteFile(path, j.dump(2) + "\n", &error)) throw std::runtime_error(error);
}

// An exclusive lock on a file, released when it goes out of scope.
class FileLock {
 public:
  explicit FileLock(const std::string& path) : fd_(open(path.c_str(), O_CREAT | O_RDWR, 0644)) {
    if (fd_ < 0 || flock(fd_, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + path);
  }
  ~FileLock() {
    if (fd_ >= 0) close(fd_);
  }

 private:
  int fd_;
};

std::string Join(const std::vector<std::string>& argv) {
  std::string s;
  for (size_t i = 0; i < argv.size(); ++i) s += (i ? " " : "") + (i == 0 ? std::string("evolve") : argv[i]);
  return s;
}

// A number as written in an artefact's name and on its command line (one text for both:
// the shortest the stream gives, 0.4 and not 0.400000).
std::string NumberText(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

ExperimentRunner::ExperimentRunner(const ExperimentSpec& spec, std::string out, std::string evolve)
    : spec_(spec), out_(std::move(out)), evolve_(std::move(evolve)) {}

std::string ExperimentRunner::Shared() const {
  // Artefacts are shared between experiments made at the same scale only.
  std::ostringstream s;
  if (spec_.record_per_task == 0 && spec_.sft_steps == 0 && spec_.critic_steps == 2000 &&
      spec_.critic_failures_per_task == -1 && spec_.trials == 50)
    s << "default";
  else
    s << "r" << spec_.record_per_task << "_s" << spec_.sft_steps << "_c" << spec_.critic_steps << "_f"
      << spec_.critic_failures_per_task << "_t" << spec_.trials;
  return out_ + "/shared/" + s.str();
}

std::string ExperimentRunner::CellDir(const ExperimentCell& c) const { return out_ + "/" + spec_.name + "/" + c.Id(); }

bool ExperimentRunner::CellDone(const ExperimentCell& c) const { return fs::exists(ResultPath(c)); }

void ExperimentRunner::CheckAndWriteManifest() const {
  const std::string dir = out_ + "/" + spec_.name, path = dir + "/manifest.json";
  std::set<std::string> mine;
  for (const auto& c : spec_.cells) mine.insert(c.Id());
  if (fs::exists(path)) {
    const nlohmann::json m = ReadJson(path);
    for (const auto& id : m.value("cells", std::vector<std::string>()))
      if (!mine.count(id))
        throw std::invalid_argument(dir + " holds cells of another experiment named " + spec_.name + " (cell " + id +
                                    " is not one of this one's); choose another --out");
  }
  fs::create_directories(dir);
  WriteJson(path, {{"experiment", spec_.name}, {"title", spec_.title}, {"cells", std::vector<std::string>(mine.begin(), mine.end())}});
}

void ExperimentRunner::Stage(const std::string& name, const std::string& output, const std::string& partial,
                             const std::vector<std::string>& argv, const std::string& log, bool shared) {
  if (fs::exists(output)) return;
  std::unique_ptr<FileLock> lock;
  if (shared) {
    lock = std::make_unique<FileLock>(output + ".lock");
    if (fs::exists(output)) return;  // another job made it while this one waited
  }
  if (on_stage_) on_stage_(name);
  commands_.push_back(Join(argv));
  const double cpu0 = ChildrenCpuSeconds();
  ProcessGroup g;
  const size_t i = g.Spawn(name, argv, log);
  // Every attempt's stages, a stage stopped part way included, so a cell's CPU time and its
  // commands count what earlier attempts ran too (a runner killed outright logs nothing of
  // the stage it was in).
  auto log_stage = [&](const std::string& exit) {
    const double cpu = ChildrenCpuSeconds() - cpu0;
    cpu_s_ += cpu;
    std::ofstream(stages_log_, std::ios::app)
        << nlohmann::json{{"stage", name}, {"cpu_s", cpu}, {"exit", exit}, {"command", commands_.back()}}.dump() << "\n";
  };
  while (!g.Wait(i, 0.2)) {
    if (StopRequested()) {
      g.StopAll(10.0);
      log_stage("stopped");
      throw std::runtime_error("stopped during " + name + " (it goes on from here when run again)");
    }
  }
  log_stage(ProcessGroup::Describe(g.processes()[i]));
  if (g.processes()[i].status != 0)
    throw std::runtime_error(name + " failed (" + ProcessGroup::Describe(g.processes()[i]) + "), see " + log);
  if (!partial.empty()) {
    if (!fs::exists(partial)) throw std::runtime_error(name + " exited 0 but wrote no " + partial + ", see " + log);
    MoveIntoPlace(partial, output);
  }
  if (!fs::exists(output)) throw std::runtime_error(name + " exited 0 but " + output + " is missing, see " + log);
}

void ExperimentRunner::RunCell(const ExperimentCell& c, const std::function<void(const std::string&)>& stage) {
  on_stage_ = stage;
  commands_.clear();
  cpu_s_ = 0;
  const auto start = std::chrono::steady_clock::now();
  const std::string sh = Shared(), cell = CellDir(c), logs = cell + "/logs";
  fs::create_directories(sh);
  fs::create_directories(logs);
  stages_log_ = cell + "/stages.jsonl";
  auto demos = [&](const std::string& suite) {
    const int n = spec_.RecordPerTask(c);
    const std::string out = sh + "/demos_" + suite + "_" + std::to_string(n) + ".hdf5";
    Stage("demos " + suite, out, PartialPath(out),
          {evolve_, "demos", "--suite", suite, "--per-task", std::to_string(n), "--seed", "0", "--out", PartialPath(out)},
          sh + "/demos_" + suite + ".log", true);
    return out;
  };
  // The policy: SFT on the cell's demonstrations, with evolve sft's defaults unless scaled.
  const std::string sft_demos = demos(c.sft_suite);
  // The head's width every table was made with: 256 for long from 50 demonstrations per task,
  // 128 otherwise (evolve sft's choice before it widened the head of all data of 1,500 frames
  // per task and more, issue 19). Pinned, so that the shared checkpoints and the tables keep
  // their bytes; a spec's sft_hidden gives another, and its policy another name.
  const int pinned = c.sft_suite == "long" && c.demos_per_task >= 50 ? 256 : 128;
  const int hidden = spec_.sft_hidden > 0 ? spec_.sft_hidden : pinned;
  const std::string tag = c.sft_suite + "_" + std::to_string(c.demos_per_task) + "of" +
                          std::to_string(spec_.RecordPerTask(c)) + (hidden != pinned ? "_h" + std::to_string(hidden) : "");
  const std::string policy = sh + "/sft_" + tag + ".ckpt";
  // No choice of execution: the cell evaluates whole chunks, as TTT runs them (and the shared
  // checkpoints keep the bytes the tables were made with).
  std::vector<std::string> sft = {evolve_, "sft", "--data", sft_demos, "--demos-per-task", std::to_string(c.demos_per_task),
                                  "--execution-trials", "0", "--out", PartialPath(policy)};
  if (spec_.sft_steps > 0) sft.insert(sft.end(), {"--steps", std::to_string(spec_.sft_steps)});
  sft.insert(sft.end(), {"--hidden", std::to_string(hidden)});
  Stage("sft " + tag, policy, PartialPath(policy), sft, sh + "/sft_" + tag + ".log", true);
  // The spec's TTT overrides, read once: the critic-eval stage takes the run's ensemble rule
  // from them and the run's config is made from them. An "execution" given per suite (an
  // object of suite: words) becomes this cell's suite's words.
  nlohmann::json overrides = nlohmann::json::parse(spec_.ttt_overrides);
  if (overrides.contains("execution") && overrides["execution"].is_object()) {
    const nlohmann::json per_suite = overrides["execution"];
    overrides.erase("execution");
    if (per_suite.contains(c.suite)) overrides["execution"] = per_suite[c.suite];
  }
  // The run's execution in evolve eval's words (empty: whole chunks), read as evolve ttt
  // will read the cell's configuration.
  const std::string execution =
      overrides.contains("execution")
          ? TttConfig::FromJson(nlohmann::json{{"suite", c.suite}, {"execution", overrides["execution"]}}.dump(),
                                spec_.name + " (ttt)", TttConfig())
                .ExecutionWords()
          : "";
  // Whole chunks, as test-time training samples them and its evaluation runs them (and as
  // every table was made), whatever a checkpoint of the cell's SFT records; or the run's own
  // execution, named in the file.
  std::string exec_tag;
  for (char ch : execution) exec_tag += ch == ',' ? '_' : ch == '/' ? '-' : ch;
  const std::string eval_name = "eval_sft_" + tag + "_on_" + c.suite + (execution.empty() ? "" : "_exec_" + exec_tag);
  const std::string eval_before = sh + "/" + eval_name + ".json";
  std::vector<std::string> eval_sft = {evolve_, "eval", "--policy", policy, "--suite", c.suite, "--trials", std::to_string(spec_.trials)};
  if (execution.empty())
    eval_sft.insert(eval_sft.end(), {"--ensemble", "off"});
  else
    eval_sft.insert(eval_sft.end(), {"--execution", execution});
  eval_sft.insert(eval_sft.end(), {"--json", PartialPath(eval_before)});
  Stage("eval sft " + tag, eval_before, PartialPath(eval_before), eval_sft, sh + "/" + eval_name + ".log", true);
  // The critic, trained on the critic suite's demonstrations (never on a TTT rollout).
  const bool oracle = c.reward == "oracle";
  // Empty where the spec leaves critic-train's default.
  const std::string failure_fraction =
      spec_.critic_failure_fraction >= 0 ? NumberText(spec_.critic_failure_fraction) : "";
  const std::string mismatch_fraction =
      spec_.critic_mismatch_fraction >= 0 ? NumberText(spec_.critic_mismatch_fraction) : "";
  const std::string policy_temperature =
      spec_.critic_policy_temperature > 0 ? NumberText(spec_.critic_policy_temperature) : "";
  std::string critic, critic_eval, members;
  if (!oracle) {
    const std::string critic_demos = demos(c.critic_suite);
    // A critic that saw the cell's own SFT policy is the cell's policy's, and named after it.
    std::string base = sh + "/critic_" + c.critic_suite + "_" + std::to_string(spec_.RecordPerTask(c));
    if (spec_.critic_policy_rollouts > 0) base += "_pol" + std::to_string(spec_.critic_policy_rollouts) + "_" + tag;
    if (spec_.critic_policy_success_hold > 0) base += "_hold" + std::to_string(spec_.critic_policy_success_hold);
    if (!policy_temperature.empty()) base += "_T" + policy_temperature;
    if (!failure_fraction.empty()) base += "_ff" + failure_fraction;
    if (!mismatch_fraction.empty()) base += "_mm" + mismatch_fraction;
    if (spec_.critic_wrong_object) base += "_wo";
    if (spec_.critic_image > 0) base += "_i" + std::to_string(spec_.critic_image);
    critic = base + ".ckpt";
    // Member k (0: the one every such cell shares): the same data and steps, seed k.
    auto critic_train = [&](int k, const std::string& out) {
      std::vector<std::string> a = {evolve_, "critic-train", "--data", critic_demos, "--steps", std::to_string(spec_.critic_steps)};
      if (k > 0) a.insert(a.end(), {"--seed", std::to_string(k), "--failure-seed", std::to_string(k)});
      a.insert(a.end(), {"--out", PartialPath(out)});
      if (spec_.critic_failures_per_task >= 0)
        a.insert(a.end(), {"--failures-per-task", std::to_string(spec_.critic_failures_per_task)});
      if (spec_.critic_policy_rollouts > 0)
        a.insert(a.end(), {"--policy", policy, "--policy-rollouts-per-task", std::to_string(spec_.critic_policy_rollouts)});
      if (spec_.critic_policy_success_hold > 0)
        a.insert(a.end(), {"--policy-success-hold", std::to_string(spec_.critic_policy_success_hold)});
      if (!policy_temperature.empty()) a.insert(a.end(), {"--policy-temperature", policy_temperature});
      if (!failure_fraction.empty()) a.insert(a.end(), {"--failure-fraction", failure_fraction});
      if (!mismatch_fraction.empty()) a.insert(a.end(), {"--mismatch-fraction", mismatch_fraction});
      if (spec_.critic_wrong_object) a.push_back("--wrong-object");
      if (spec_.critic_image > 0) a.insert(a.end(), {"--image", std::to_string(spec_.critic_image)});
      return a;
    };
    Stage("critic " + c.critic_suite, critic, PartialPath(critic), critic_train(0, critic), critic + ".log", true);
    members = critic;
    for (int k = 1; k < spec_.critic_members; ++k) {
      const std::string member = base + "_m" + std::to_string(k) + ".ckpt";
      Stage("critic " + c.critic_suite + " member " + std::to_string(k + 1), member, PartialPath(member),
            critic_train(k, member), member + ".log", true);
      members += "," + member;
    }
    if (spec_.critic_eval) {
      // Every member, and with several the ensemble under the run's rule (the reward TTT
      // gets); the policy's own failures are a kind of failure of the set. Named after what
      // it scores: the critic or the ensemble and its rule, the policy, the suite.
      const std::string rule = overrides.value("critic_ensemble", std::string("min"));
      const std::string k = NumberText(overrides.value("critic_ensemble_k", 1.0));
      std::vector<std::string> ce = {evolve_, "critic-eval", "--critic", members, "--suite", c.suite, "--strategies",
                                     "vanilla,uniform-4,uniform-8,interval", "--policy", policy};
      if (spec_.critic_wrong_object) ce.push_back("--wrong-object");
      std::string ensemble;
      if (spec_.critic_members > 1) {
        ce.insert(ce.end(), {"--ensemble", rule, "--ensemble-k", k});
        ensemble = "_x" + std::to_string(spec_.critic_members) + "_" + rule + (rule == "mean-std" ? "_k" + k : "");
      }
      critic_eval = base + ensemble + "_eval_" + tag + "_on_" + c.suite + ".json";
      ce.insert(ce.end(), {"--json", PartialPath(critic_eval)});
      Stage("critic-eval " + c.suite, critic_eval, PartialPath(critic_eval), ce, critic_eval + ".log", true);
    }
  }
  // The TTT run, resumed if it was cut off.
  nlohmann::json config = overrides;
  config["seed"] = c.seed;
  config["reward"] = c.reward;
  config["horizon_stages"] = c.horizon_stages;
  config["suite"] = c.suite;
  // The demonstration anchor clones the cell's own SFT demonstrations unless the spec names others.
  if (config.value("demo_loss", 0.0) > 0 && !config.contains("demo_data")) {
    config["demo_data"] = sft_demos;
    config["demo_per_task"] = c.demos_per_task;
  }
  WriteJson(cell + "/config.json", config);
  const std::string run = cell + "/run";
  std::vector<std::string> ttt = {evolve_, "ttt", "--suite", c.suite, "--policy", policy, "--config", cell + "/config.json",
                                  "--out", run, "--trials", std::to_string(spec_.trials), "--eval-before", eval_before,
                                  "--actors", std::to_string(spec_.actors), "--critics", oracle ? "0" : std::to_string(spec_.critics)};
  if (!oracle) ttt.insert(ttt.end(), {"--critic", members});
  // What decides the run's outcome (its configuration, policy, critics, evaluation): a cell of
  // another experiment in this folder with the same key has made this very run already.
  const nlohmann::json run_key = {{"config", config},           {"policy", policy},
                                  {"critic", members},          {"eval_before", eval_before},
                                  {"trials", spec_.trials},     {"actors", spec_.actors},
                                  {"critics", oracle ? 0 : spec_.critics}};
  nlohmann::json result;
  std::string source;
  if (!fs::exists(run + "/run.json")) source = FindSameRun(run_key, &result);
  if (source.empty() && !fs::exists(run + "/run.json")) CopyRunToContinue(c, run_key, run);
  if (source.empty()) {
    if (fs::exists(run + "/run.json")) ttt.push_back("--resume");
    Stage("ttt", run + "/eval_after.json", "", ttt, logs + "/ttt.log", false);
    // A run that recorded one plan per 8 steps cannot be replayed (evolve audit refuses it).
    if (execution.empty())
      Stage("audit", cell + "/audit.json", PartialPath(cell + "/audit.json"),
            {evolve_, "audit", "--run", run, "--json", PartialPath(cell + "/audit.json")}, logs + "/audit.log", false);
    result = RunResult(c, run, eval_before, execution.empty() ? cell + "/audit.json" : "");
    if (!execution.empty()) result["execution"] = execution;
    if (fs::exists(cell + "/continued_from.json")) {
      const nlohmann::json from = ReadJson(cell + "/continued_from.json");
      result["continued_from"] = from["cell"];
      result["continued_from_iterations"] = from["iterations"];
      result["continued_from_commands"] = from["commands"];
      result["continued_from_cpu_s"] = from["cpu_s"];
    }
  } else {
    // The figures are that run's, and so are the commands that made them; what this cell ran
    // (shared stages its source did not need) is listed apart.
    if (!result.contains("reused_from")) result["reused_from"] = source;
    result.erase("critic_eval");
  }
  result["experiment"] = spec_.name;
  result["cell"] = c.Id();
  result["row"] = c.row;
  result["run_key"] = run_key;

  double total_cpu = 0;
  nlohmann::json all_commands = nlohmann::json::array();
  {
    std::ifstream in(stages_log_);
    std::string line;
    while (std::getline(in, line)) {
      try {
        const auto j = nlohmann::json::parse(line);
        total_cpu += j.value("cpu_s", 0.0);
        // (a stage logged before the log kept commands says which stage it was)
        all_commands.push_back(j.contains("command") ? j["command"].get<std::string>()
                                                     : "(" + j.value("stage", std::string("?")) +
                                                           " of an earlier attempt: its command was not recorded)");
      } catch (const std::exception&) {  // a line torn by a kill
      }
    }
  }
  result["cpu_s"] = total_cpu;
  // Every attempt's commands, so a cell cut off and resumed names the stages it ran before
  // the cut too (`commands_this_attempt`: this attempt's alone). A reused run's commands are
  // its source's, and what this cell ran is apart.
  if (!result.contains("reused_from")) result["commands"] = all_commands;
  result["commands_this_attempt"] = commands_;
  result["cpu_s_this_attempt"] = cpu_s_;
  result["wall_s_this_attempt"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!critic_eval.empty()) {
    // The last row of the cell's strategy: the ensemble's where there are several critics.
    // (Held in a variable: a range-for over ReadJson(...)["strategies"] would iterate a
    // member of a temporary destroyed before the loop began.)
    const nlohmann::json scored = ReadJson(critic_eval);
    for (const auto& s : scored["strategies"])
      if (s["name"] == c.reward)
        result["critic_eval"] = {{"f1", s["f1"]}, {"critic_calls_per_rollout", s["critic_calls_per_rollout"]},
                                 {"scorer", s.value("scorer", std::string("critic 1"))}};
  }
  WriteJson(ResultPath(c), result);
}

void ExperimentRunner::CopyRunToContinue(const ExperimentCell& c, const nlohmann::json& run_key, const std::string& run) {
  if (spec_.continues.empty()) return;
  const std::string name = spec_.continues + "/" + c.Id(), from = out_ + "/" + name;
  if (!fs::exists(from + "/result.json")) {
    std::fprintf(stderr, "experiment %s: %s has no finished run to continue; %s runs from the start\n", spec_.name.c_str(),
                 name.c_str(), c.Id().c_str());
    return;
  }
  const nlohmann::json source = ReadJson(from + "/result.json");
  // The same run but for its length: everything in the run key but the iterations.
  nlohmann::json theirs = source.value("run_key", nlohmann::json::object()), ours = run_key;
  const int their_iterations = theirs["config"].value("iterations", 0), our_iterations = ours["config"].value("iterations", 0);
  theirs["config"].erase("iterations");
  ours["config"].erase("iterations");
  if (theirs != ours || their_iterations >= our_iterations) {
    std::string differ;
    for (const auto& [key, value] : ours.items())
      if (key != "config" && theirs.value(key, nlohmann::json()) != value) differ += " " + key;
    for (const auto& [key, value] : ours["config"].items())
      if (theirs["config"].value(key, nlohmann::json()) != value) differ += " config." + key;
    throw std::runtime_error("experiment " + spec_.name + ", cell " + c.Id() + ": 'continues' names " + name +
                             ", which is not this run with fewer iterations (" + std::to_string(their_iterations) +
                             " against " + std::to_string(our_iterations) +
                             (differ.empty() ? "" : "; differing:" + differ) + ")");
  }
  if (source.contains("reused_from"))
    throw std::runtime_error("experiment " + spec_.name + ", cell " + c.Id() + ": " + name + " took its figures from " +
                             source["reused_from"].get<std::string>() + " and holds no run; continue that one");
  // A clone holds a result's result.json but not its run directory (results/.gitignore).
  if (!fs::exists(from + "/run/run.json")) {
    std::fprintf(stderr,
                 "experiment %s: %s has a result but no run directory here (%s/run: a clone keeps only result.json); %s "
                 "runs from the start\n",
                 spec_.name.c_str(), name.c_str(), from.c_str(), c.Id().c_str());
    return;
  }
  // Copied (the continued run appends to its files), under a partial name, then renamed.
  const std::string partial = run + ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  fs::copy(from + "/run", partial, fs::copy_options::recursive, ec);
  if (ec) throw std::runtime_error("experiment " + spec_.name + ": cannot copy " + from + "/run to " + partial + ": " + ec.message());
  const std::string why = RetireEndEvaluation(partial, their_iterations, ours["config"].value("checkpoint_every", 0));
  if (!why.empty()) throw std::runtime_error("experiment " + spec_.name + ": " + why);
  WriteJson(CellDir(c) + "/continued_from.json", {{"cell", name},
                                                    {"iterations", their_iterations},
                                                    {"commands", source.value("commands", nlohmann::json::array())},
                                                    {"cpu_s", source.value("cpu_s", 0.0)}});
  fs::rename(partial, run, ec);
  if (ec) throw std::runtime_error("experiment " + spec_.name + ": cannot rename " + partial + " to " + run + ": " + ec.message());
  std::fprintf(stderr, "experiment %s: %s continues %s's run from %d to %d iterations\n", spec_.name.c_str(), c.Id().c_str(),
               name.c_str(), their_iterations, our_iterations);
}

std::string ExperimentRunner::FindSameRun(const nlohmann::json& run_key, nlohmann::json* result) const {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out_, ec)) {
    const std::string experiment = e.path().filename().string();
    if (!e.is_directory() || experiment == "shared" || experiment == spec_.name) continue;
    for (const auto& d : fs::directory_iterator(e.path(), ec)) {
      const fs::path p = d.path() / "result.json";
      if (!fs::exists(p)) continue;
      nlohmann::json r;
      try {
        r = ReadJson(p.string());
      } catch (const std::exception&) {  // not a result this runner wrote: not a source
        continue;
      }
      if (r.value("run_key", nlohmann::json()) != run_key) continue;
      *result = r;
      return experiment + "/" + d.path().filename().string();
    }
  }
  return "";
}

nlohmann::json ExperimentRunner::RunResult(const ExperimentCell& c, const std::string& run, const std::string& eval_before,
                                           const std::string& audit_path) const {
  // The result: what the report reads (small; committed).
  const nlohmann::json before = ReadJson(eval_before), after = ReadJson(run + "/eval_after.json");
  nlohmann::json tasks = nlohmann::json::array();
  for (size_t t = 0; t < before["tasks"].size() && t < after["tasks"].size(); ++t)
    tasks.push_back({{"name", before["tasks"][t]["name"]}, {"sft", before["tasks"][t]["success_rate"]},
                     {"ttt", after["tasks"][t]["success_rate"]}});
  nlohmann::json rewards = nlohmann::json::array();
  {
    std::ifstream m(run + "/metrics.jsonl");
    std::string line;
    while (std::getline(m, line)) {
      try {
        const auto j = nlohmann::json::parse(line);
        rewards.push_back({{"iteration", j["iteration"]}, {"mean_reward", j["mean_reward"]}, {"horizon", j["horizon"]}});
      } catch (const std::exception&) {
      }
    }
  }
  const nlohmann::json audit = audit_path.empty() ? nlohmann::json{{"iterations", nlohmann::json::array()}} : ReadJson(audit_path);
  nlohmann::json audit_iterations = nlohmann::json::array();
  for (const auto& it : audit["iterations"])
    if (it["iteration"].get<int>() >= 0) {  // -1 is the whole run's row
      nlohmann::json row = {{"iteration", it["iteration"]}, {"hacking", it["hacking"]}, {"missed", it["missed"]},
                            {"correlation", it["correlation"]}, {"oracle_success", it["oracle_success"]}};
      // (an audit before the within-group ranking has none of these)
      for (const char* k : {"pair_accuracy", "ranked_pairs", "hacked_progress", "reward_of_successes", "reward_of_failures"})
        if (it.contains(k)) row[k] = it[k];
      audit_iterations.push_back(row);
    }
  // The policy part way (checkpoint_every): each kept point's evaluation, then the end's.
  nlohmann::json by_iteration = nlohmann::json::array();
  const nlohmann::json config = ReadJson(run + "/config.json");
  const int every = config.value("checkpoint_every", 0), iterations = config.value("iterations", 16);
  for (int k = every; every > 0 && k < iterations; k += every) {
    const std::string path = IterationEvalPath(run, k);
    if (!fs::exists(path)) continue;
    const nlohmann::json e = ReadJson(path);
    nlohmann::json per_task = nlohmann::json::array();
    for (const auto& t : e["tasks"]) per_task.push_back(t["success_rate"]);
    by_iteration.push_back({{"iterations", k}, {"success", e["success_rate"]}, {"tasks", per_task}});
  }
  if (every > 0) {
    nlohmann::json per_task = nlohmann::json::array();
    for (const auto& t : after["tasks"]) per_task.push_back(t["success_rate"]);
    by_iteration.push_back({{"iterations", iterations}, {"success", after["success_rate"]}, {"tasks", per_task}});
  }
  nlohmann::json out = {{"suite", c.suite}, {"sft_suite", c.sft_suite}, {"critic_suite", c.critic_suite},
          {"demos_per_task", c.demos_per_task}, {"reward", c.reward}, {"horizon_stages", c.horizon_stages},
          {"seed", c.seed},
          // The run's own configuration says (a run before the key existed was asynchronous).
          {"synchronous", config.value("synchronous", false)},
          {"trials_per_task", spec_.trials}, {"sft_success", before["success_rate"]},
          {"ttt_success", after["success_rate"]}, {"tasks", tasks}, {"reward_by_iteration", rewards},
          {"audit_by_iteration", audit_iterations}};
  if (!by_iteration.empty()) out["ttt_by_iteration"] = by_iteration;
  // Each task's first quarter of iterations against its last (an older audit has none).
  if (audit.contains("task_trends")) out["audit_task_trends"] = audit["task_trends"];
  return out;
}

}  // namespace evolve::cli
