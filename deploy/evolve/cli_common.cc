#include "deploy/evolve/cli_common.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "actor/sim/suites.h"
#include "deploy/cli/process_group.h"
#include "deploy/cli/stop_signal.h"

namespace evolve::cli {

const SuiteSpec& SuiteFlag(const FlagParser& flags, const std::string& program) {
  try {
    return FindSuite(flags.Get("suite"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(program + ": --suite: " + e.what());
  }
}

PhysicsOptions PhysicsFlag(const std::string& text, const std::string& program) {
  PhysicsOptions o;
  std::string error;
  if (!PhysicsOptions::Parse(text, &o, &error)) throw UsageError(program + ": --physics: " + error);
  return o;
}

std::vector<int> TaskList(const std::string& text, const SuiteSpec& suite, const std::string& program) {
  std::vector<int> out;
  const int n = static_cast<int>(suite.tasks.size());
  if (text == "all") {
    for (int i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 0 || v >= n) {
      throw UsageError(program + ": --tasks must be 'all' or indices in [0, " + std::to_string(n) +
                       ") separated by commas, got '" + text + "'");
    }
    if (std::find(out.begin(), out.end(), static_cast<int>(v)) != out.end())
      throw UsageError(program + ": --tasks names task " + std::to_string(v) + " twice, got '" + text + "'");
    out.push_back(static_cast<int>(v));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

void CheckOutputPath(const std::string& path, const std::string& extension, const std::string& program) {
  namespace fs = std::filesystem;
  if (path.size() <= extension.size() || path.compare(path.size() - extension.size(), extension.size(), extension) != 0) {
    throw UsageError(program + ": output '" + path + "' must end with " + extension);
  }
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir)) throw UsageError(program + ": output folder '" + dir.string() + "' does not exist");
  if (access(dir.c_str(), W_OK) != 0) throw UsageError(program + ": output folder '" + dir.string() + "' is not writable");
  if (fs::is_directory(path)) throw UsageError(program + ": output '" + path + "' is a folder");
}

std::string PartialPath(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ".partial";
  return path.substr(0, dot) + ".partial" + path.substr(dot);
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  size_t pos = 0;
  while (true) {
    const size_t comma = text.find(',', pos);
    out.push_back(text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (comma == std::string::npos) return out;
    pos = comma + 1;
  }
}

std::string DefaultText(double value) {
  std::ostringstream os;
  os << value;
  return os.str();
}

void AddTrainingFlags(FlagParser* flags, const std::string& default_steps) {
  flags->Add("steps", default_steps,
             default_steps == "auto" ? "optimisation steps, [1, 1000000], or auto (from the frames per task of the data)"
                                     : "optimisation steps, [1, 1000000]");
  flags->Add("batch", "64", "batch size, [1, 4096]");
  flags->Add("lr", "0.001", "Adam learning rate (cosine decay to 10%)");
  flags->Add("threads", "2", "worker threads, [1, 64]");
  flags->Add("seed", "0", "seed of initialisation and sampling");
}

TrainingFlags ReadTrainingFlags(const FlagParser& flags, bool auto_steps) {
  TrainingFlags t;
  t.steps = static_cast<int>(auto_steps ? flags.GetIntOr("steps", "auto", 1, 1000000).value_or(0)
                                        : flags.GetInt("steps", 1, 1000000));
  t.batch = static_cast<int>(flags.GetInt("batch", 1, 4096));
  t.lr = static_cast<float>(flags.GetDouble("lr", 1e-6, 1.0));
  t.threads = static_cast<int>(flags.GetInt("threads", 1, 64));
  t.seed = static_cast<uint64_t>(flags.GetInt("seed", 0, 1LL << 62));
  return t;
}

void AddPolicyShapeFlags(FlagParser* flags, bool auto_hidden) {
  const VlaPolicyConfig d;
  if (auto_hidden)
    flags->Add("hidden", "auto", "hidden width of the action head, [8, 4096], or auto (from the frames per task of the data)");
  else
    flags->Add("hidden", std::to_string(d.hidden), "hidden width of the action head, [8, 4096]");
  flags->Add("views", std::to_string(d.views), "image towers: 1 (both cameras stacked) or 2 (one tower per camera)");
  flags->Add("image", std::to_string(d.image),
             "input size per camera in pixels, [16, 256]; the cameras' frames are averaged down to it, so it must "
             "divide their size (128 in every recorded demonstration)");
  flags->Add("depth", std::to_string(d.depth), "hidden layers of the action head, [1, 4]");
  flags->Add("phase", std::to_string(d.phase), "1: the head also reads the grasp cycles so far (which sub-goal), 0: not");
  flags->Add("bigrams", std::to_string(d.bigrams),
             "1: the instruction embedding adds its word pairs' (word order counts), 0: a bag of words");
}

VlaPolicyConfig ReadPolicyShapeFlags(const FlagParser& flags, bool auto_hidden) {
  VlaPolicyConfig c;
  c.hidden = static_cast<int>(auto_hidden ? flags.GetIntOr("hidden", "auto", 8, 4096).value_or(0)
                                          : flags.GetInt("hidden", 8, 4096));
  c.views = static_cast<int>(flags.GetInt("views", 1, 2));
  c.image = static_cast<int>(flags.GetInt("image", 16, 256));
  c.depth = static_cast<int>(flags.GetInt("depth", 1, 4));
  c.phase = static_cast<int>(flags.GetInt("phase", 0, 1));
  c.bigrams = static_cast<int>(flags.GetInt("bigrams", 0, 1));
  return c;
}

std::function<void(int, float)> SmoothedLossProgress(ProgressBar* bar, const std::string& label) {
  return [bar, label, ema = -1.0f](int, float loss) mutable {
    ema = ema < 0 ? loss : 0.98f * ema + 0.02f * loss;
    char note[64];
    std::snprintf(note, sizeof(note), "%s %.4g", label.c_str(), ema);
    bar->Add(1, note);
  };
}

namespace {
// Loads `path` and builds the model named by its architecture, which must match exactly.
template <typename Model>
std::unique_ptr<Model> LoadModel(const std::string& path, const std::string& program, const std::string& flag,
                                 nn::Checkpoint* ckpt) {
  std::string error;
  if (!nn::LoadCheckpoint(path, "", ckpt, &error)) throw UsageError(program + ": --" + flag + ": " + error);
  std::unique_ptr<Model> model;
  try {
    model = std::make_unique<Model>(Model::ConfigFromArchitecture(ckpt->architecture));
  } catch (const std::invalid_argument& e) {
    throw UsageError(program + ": --" + flag + ": " + e.what());
  }
  if (model->architecture() != ckpt->architecture || model->num_params() != ckpt->params.size()) {
    throw UsageError(program + ": --" + flag + ": architecture '" + ckpt->architecture + "' does not match this build's '" +
                     model->architecture() + "'");
  }
  return model;
}
}  // namespace

LoadedPolicy LoadPolicyFlag(const std::string& path, const std::string& program, const std::string& flag) {
  LoadedPolicy out;
  out.policy = LoadModel<VlaPolicy>(path, program, flag, &out.checkpoint);
  return out;
}

LoadedCritic LoadCriticFlag(const std::string& path, const std::string& program, const std::string& flag) {
  LoadedCritic out;
  out.critic = LoadModel<ProgressCritic>(path, program, flag, &out.checkpoint);
  return out;
}

CriticCheckpoints LoadCriticsFlag(const std::string& list, const std::string& program, const std::string& flag) {
  CriticCheckpoints out;
  const std::string error = LoadCriticCheckpoints(list, &out);
  if (!error.empty()) throw UsageError(program + ": --" + flag + ": " + error);
  return out;
}

int ResolveCriticImage(int configured, int critic_image, const std::string& critic_path, int policy_image,
                       const std::string& program) {
  if (configured == 0) return critic_image == policy_image ? 0 : critic_image;
  if (configured != critic_image) {
    throw UsageError(program + ": the configuration's critic_image is " + std::to_string(configured) + " px but " +
                     critic_path + " takes " + std::to_string(critic_image) + " px frames (leave critic_image 0 to "
                     "take the critic's)");
  }
  return configured;
}

int ResolveCriticImage(int configured, const CriticCheckpoints& critics, int policy_image, const std::string& program) {
  if (critics.size() == 0) return configured;
  return ResolveCriticImage(configured, critics.critics[0]->config().image, critics.paths[0], policy_image, program);
}

void RunEvolveEval(const std::vector<std::string>& args, const std::string& log, const std::string& what) {
  std::vector<std::string> argv = {ExecutableDir() + "/evolve", "eval"};
  argv.insert(argv.end(), args.begin(), args.end());
  ProcessGroup g;
  const size_t i = g.Spawn("eval", argv, log);
  while (!g.Wait(i, 0.2)) {
    if (StopRequested()) throw std::runtime_error("interrupted during " + what);
  }
  if (g.processes()[i].status != 0) throw std::runtime_error(what + " failed, see " + log);
}

void MoveIntoPlace(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0) {
    std::remove(from.c_str());
    throw std::runtime_error("could not move " + from + " to " + to);
  }
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

double MedianSeconds(int reps, const std::function<void()>& f, double* thread_cpu) {
  auto cpu_now = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  std::vector<double> t, cpu;
  for (int r = 0; r < std::max(1, reps); ++r) {
    const double c = thread_cpu ? cpu_now() : 0.0;
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    if (thread_cpu) cpu.push_back(cpu_now() - c);
  }
  if (thread_cpu) *thread_cpu = Percentile(std::move(cpu), 0.5);
  return Percentile(std::move(t), 0.5);  // element n/2 of the sorted times, as before
}

}  // namespace evolve::cli
