// evolve eval: success rates of a policy on a suite's fixed evaluation (or validation) init states.
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "actor/sim/goal_oracle.h"
#include "actor/sim/init_states.h"
#include "actor/sim/physics_options.h"
#include "actor/sim/suites.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "coordinator/ttt_config.h"
#include "deploy/evolve/eval_execution.h"
#include "learner/nn/atomic_file.h"
#include "learner/nn/checkpoint.h"
#include "actor/policy_rollout.h"

namespace evolve::cli {

namespace {

constexpr int kRenderSize = 128;

// A recorded frame (kRenderSize square, RGB) as BGR at `size` pixels, nearest neighbour.
cv::Mat Upscaled(const std::vector<uint8_t>& rgb_frame, int size) {
  cv::Mat rgb(kRenderSize, kRenderSize, CV_8UC3, const_cast<uint8_t*>(rgb_frame.data())), bgr, big;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::resize(bgr, big, cv::Size(size, size), 0, 0, cv::INTER_NEAREST);
  return big;
}

// One picture of a rollout beside its video: 8 frames spread over the episode (the last
// is the final frame), each labelled with its step, under the instruction and outcome. A
// failure's sheet shows at a glance which sub-goal it reached and where it went wrong.
void WriteContactSheet(const std::string& path, const std::vector<std::vector<uint8_t>>& frames, const std::string& text,
                       bool success) {
  if (frames.empty()) return;
  const int cells = 8, s = kRenderSize * 2, banner = 28, cols = 4, rows = cells / cols;
  cv::Mat sheet(banner + rows * s, cols * s, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::putText(sheet, text + (success ? "  [SUCCESS]" : "  [FAILURE]"), cv::Point(4, 19), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              success ? cv::Scalar(0, 220, 0) : cv::Scalar(80, 80, 255), 1, cv::LINE_AA);
  for (int c = 0; c < cells; ++c) {
    const size_t t = (frames.size() - 1) * c / (cells - 1);
    cv::Mat big = Upscaled(frames[t], s);
    cv::putText(big, "step " + std::to_string(t), cv::Point(6, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    big.copyTo(sheet(cv::Rect((c % cols) * s, banner + (c / cols) * s, s, s)));
  }
  const std::string partial = PartialPath(path);  // keeps .png: imwrite picks the format from it
  if (cv::imwrite(partial, sheet)) MoveIntoPlace(partial, path);
}

void WriteVideo(const std::string& path, const std::vector<std::vector<uint8_t>>& frames, const std::string& text,
                bool success) {
  const int s = kRenderSize * 3, banner = 28;
  cv::VideoWriter video(PartialPath(path), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 20, cv::Size(s, s + banner));
  if (!video.isOpened()) return;
  cv::Mat frame(s + banner, s, CV_8UC3);
  for (size_t t = 0; t < frames.size(); ++t) {
    frame.setTo(cv::Scalar(30, 30, 30));
    Upscaled(frames[t], s).copyTo(frame(cv::Rect(0, banner, s, s)));
    cv::putText(frame, text, cv::Point(4, 18), cv::FONT_HERSHEY_SIMPLEX, std::min(0.45, 40.0 / text.size()),
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    if (t + 1 == frames.size())
      cv::putText(frame, success ? "SUCCESS" : "FAILURE", cv::Point(8, banner + 24), cv::FONT_HERSHEY_SIMPLEX, 0.8,
                  success ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 230), 2, cv::LINE_AA);
    video.write(frame);
  }
  video.release();
  MoveIntoPlace(PartialPath(path), path);
  WriteContactSheet(path.substr(0, path.size() - 4) + ".png", frames, text, success);
}

// Takes the next (task, trial) pair of `tasks` from `next` (shared by the workers: pair j is
// trial j % trials of task tasks[j / trials]) until none is left, so a worker that drew short
// trials takes more of them and none waits on another's long ones; writes one line per trial
// ("task trial success steps at_end ever") to `fd`. Pairs come in task order, so a worker
// builds each task's scene at most once and keeps one at a time. A trial's result does not
// depend on the worker that runs it (each starts from a reset scene and its own seed).
// `execute_steps` and `ensemble_decay` are per task of the suite. More than one policy is a
// product of experts: the first acts on the mean of all their log-probabilities.
void EvaluateShard(const std::vector<LoadedPolicy>& policies, const SuiteSpec& suite, const std::vector<int>& tasks,
                   int trials, SeedUse states, std::atomic<int>* next, const std::string& video_dir, int videos_per_task,
                   const std::vector<int>& execute_steps, const std::vector<std::optional<double>>& ensemble_decay,
                   bool ensemble_gripper, float temperature, int sample_window,
                   const PhysicsOptions& physics, int fd) {
  const int pairs = static_cast<int>(tasks.size()) * trials;
  int built = -1;  // the index in `tasks` of the scene held
  std::unique_ptr<SimEnv> env;
  std::unique_ptr<SceneRenderer> renderer;
  std::unique_ptr<PolicyRollout> rollout;
  const nn::Vec& params = policies[0].checkpoint.params;
  for (int j = next->fetch_add(1); j < pairs; j = next->fetch_add(1)) {
    const int i = j / trials, k = j % trials;
    const size_t t = static_cast<size_t>(tasks[i]);
    if (i != built) {
      rollout.reset();
      renderer.reset();
      std::string error;
      env = SimEnv::Create(suite.tasks[t], &error, kRenderSize, physics);
      if (!env) throw std::runtime_error(error);
      renderer = SceneRenderer::Create(env->model(), kRenderSize, &error);
      if (!renderer) throw std::runtime_error(error);
      rollout = std::make_unique<PolicyRollout>(*policies[0].policy, *env, *renderer);
      for (size_t m = 1; m < policies.size(); ++m) rollout->AddMember(*policies[m].policy, policies[m].checkpoint.params.data());
      built = i;
    }
    env->Reset(InitSeed(states, k));
    RolloutOptions o;
    o.max_steps = suite.tasks[t].max_steps;
    // Argmax actions, or sampled at `temperature` from a seed of the task and the trial
    // (the same trial samples the same actions every time).
    o.greedy = temperature == 0;
    o.temperature = o.greedy ? o.temperature : temperature;
    o.sample_window = sample_window;  // refused without a temperature; the argmax ignores it
    o.seed = (static_cast<uint64_t>(t) << 32 | static_cast<uint64_t>(k)) ^ 0x5a3b1e7d;
    o.execute_steps = execute_steps[t];
    o.ensemble_decay = ensemble_decay[t];
    o.ensemble_gripper = ensemble_gripper;
    o.record_frames = !video_dir.empty() && k < videos_per_task;
    // Which goal predicates hold after every step: success is all of them; the masks say
    // which sub-goals a failure reached (ever) and kept (at the end).
    const auto& goal = suite.tasks[t].goal;
    const unsigned all = (1u << goal.size()) - 1;
    unsigned now = 0, ever = 0;
    bool success = false;
    const RolloutResult r = rollout->Run(params.data(), o, [&](const SimEnv& e) {
      now = GoalHeldMask(e);
      ever |= now;
      return success = now == all;
    });
    if (o.record_frames) {
      WriteVideo(video_dir + "/" + suite.tasks[t].name + "_trial" + std::to_string(k) + (success ? "_success" : "_failure") + ".mp4",
                 r.frames, suite.tasks[t].instruction, success);
    }
    char line[96];
    const int n = std::snprintf(line, sizeof(line), "%zu %d %d %d %u %u\n", t, k, success ? 1 : 0, r.steps, now, ever);
    if (write(fd, line, n) != n) throw std::runtime_error("result pipe closed");
  }
}

}  // namespace

int Eval(int argc, char** argv) {
  const std::string prog = "evolve eval";
  FlagParser flags(prog, "Evaluate a policy on a suite's fixed evaluation (or validation) init states (argmax actions unless --temperature, suite max steps).");
  flags.Add("policy", "",
            "policy checkpoint; or several, 'a.ckpt,b.ckpt,...': a policy ensemble (a product of experts) that acts on "
            "the mean of their log-probabilities, each reading the observation as its own architecture says, run "
            "as the first's checkpoint records (--ensemble auto)",
            true);
  flags.Add("suite", "", "suite: spatial, object, goal, long", true);
  flags.Add("trials", "50", "trials per task, [1, 50] (the first of the fixed init states --states names)");
  flags.Add("states", "eval",
            "which fixed init states: 'eval' (seeds 0..49, every published figure) or 'validation' (seeds "
            "4000000..4000049, as many, used by nothing else: for choosing a setting without looking at the "
            "states it is reported on)");
  flags.Add("tasks", "all", "task indices, 'all' or e.g. 2,8 (the suite's success rate is then over these tasks)");
  flags.Add("json", "", "write the results as JSON to this file");
  flags.Add("video", "", "write rollout videos into this folder");
  flags.Add("videos-per-task", "1", "videos per task when --video is given");
  flags.Add("workers", "2", "worker processes, [1, 64]");
  flags.Add("execute", "auto",
            "steps of each 8-step chunk executed before planning again, [1, 8]; auto: what the checkpoint's record "
            "says with --ensemble auto (evolve sft may choose 4), else 8, or 1 when ensembling (whole chunks never "
            "overlap, so there would be nothing to average)");
  flags.Add("ensemble", "auto",
            "temporal ensembling: 'off' (whole chunks), or D in [-2, 2]: each step's action is the mean of what "
            "every chunk planned in the last 8 steps gives it, a plan made a steps earlier weighted exp(-D a) (it "
            "plans at every step unless --execute says otherwise); auto: as evolve sft chose on the validation "
            "states and recorded in the checkpoint, whole chunks where it records no choice (test-time "
            "training's policies: GRPO trained them through whole chunks)");
  flags.Add("execution", "",
            "per-task executions as a TTT configuration's \"execution\" names them, comma-separated: one for every "
            "task or one per task of the suite, each 'off' (whole chunks), 'off/K' (K = 1, 2, 4) or a decay D "
            "(ensembling, planning at every step); instead of --ensemble and --execute");
  flags.Add("ensemble-gripper", "mean",
            "with --ensemble: 'mean' blends the gripper command as the arm's, 'newest' takes the newest plan's");
  flags.Add("temperature", "0",
            "0: argmax actions (how every success rate here is measured); T in (0, 10]: actions sampled at T, as "
            "test-time training samples them, seeded by task and trial");
  flags.Add("sample-window", "0",
            "with --temperature: 0 samples each token from its whole distribution; W in [1, 255] only from the "
            "bins within W of its argmax (as TTT samples with \"sample_window\": W)");
  flags.Add("physics", "default",
            "MuJoCo solver settings, 'key=value,...' over the published ones ('default', every figure), as "
            "`evolve bench sim --physics` compares them: e.g. 'timestep=0.0071428571428571' (7 substeps per control "
            "step instead of 10)");
  if (!flags.Parse(argc, argv)) return 0;
  const PhysicsOptions physics = PhysicsFlag(flags.Get("physics"), prog);
  const double temperature = flags.GetDouble("temperature", 0.0, 10.0);
  const int sample_window = static_cast<int>(flags.GetInt("sample-window", 0, 255));
  if (sample_window > 0 && temperature == 0)
    throw UsageError(prog + ": --sample-window " + std::to_string(sample_window) +
                     " needs --temperature T > 0 (it says which bins a sample may take; argmax takes one)");
  std::optional<double> ensemble_decay = flags.GetDoubleOr("ensemble", {"auto", "off"}, -2.0, 2.0);
  const std::string ensemble_word = flags.Get("ensemble");
  const bool ensemble_auto = ensemble_word == "auto";
  const std::optional<long long> execute_flag = flags.GetIntOr("execute", "auto", 1, kChunk);
  const std::string gripper = flags.Get("ensemble-gripper");
  if (gripper != "mean" && gripper != "newest")
    throw UsageError(prog + ": --ensemble-gripper must be mean or newest, got '" + gripper + "'");
  const bool ensemble_gripper = gripper == "mean";
  const std::string states_word = flags.Get("states");
  if (states_word != "eval" && states_word != "validation")
    throw UsageError(prog + ": --states must be eval or validation, got '" + states_word + "'");
  const SeedUse states = states_word == "eval" ? SeedUse::kEval : SeedUse::kValidation;
  const SuiteSpec& suite = SuiteFlag(flags, prog);
  const int trials = static_cast<int>(flags.GetInt("trials", 1, kEvalInitStates));
  const std::vector<int> tasks = TaskList(flags.Get("tasks"), suite, prog);
  const int workers = static_cast<int>(flags.GetInt("workers", 1, 64));
  const int videos_per_task = static_cast<int>(flags.GetInt("videos-per-task", 0, kEvalInitStates));
  const std::string json_path = flags.Get("json"), video_dir = flags.Get("video");
  if (!json_path.empty()) CheckOutputPath(json_path, ".json", prog);
  if (!video_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(video_dir, ec);
    if (ec || access(video_dir.c_str(), W_OK) != 0) throw UsageError(prog + ": --video folder '" + video_dir + "' is not writable");
  }
  std::vector<LoadedPolicy> policies;
  for (const std::string& path : SplitList(flags.Get("policy"))) policies.push_back(LoadPolicyFlag(path, prog, "policy"));
  if (policies.empty()) throw UsageError(prog + ": --policy names no checkpoint ('" + flags.Get("policy") + "')");
  const nn::Checkpoint& ckpt = policies[0].checkpoint;
  if (policies.size() > 1)
    std::printf("policy ensemble: %zu policies, acting on the mean of their log-probabilities\n", policies.size());
  // Per task of the suite: --ensemble auto follows the checkpoint's record, which may choose
  // per task (eval_execution.h).
  std::vector<std::optional<double>> decays(suite.tasks.size(), ensemble_decay);
  std::vector<int> executes(suite.tasks.size());
  const std::vector<std::string> execution_words =
      flags.Get("execution").empty() ? std::vector<std::string>() : SplitList(flags.Get("execution"));
  const bool execution_list = !execution_words.empty();
  if (execution_list && (!ensemble_auto || execute_flag))
    throw UsageError(prog + ": --execution names each task's execution: give it without --ensemble and --execute");
  if (execution_list && execution_words.size() != 1 && execution_words.size() != suite.tasks.size())
    throw UsageError(prog + ": --execution must name one execution or one per task of " + suite.name + " (" +
                     std::to_string(suite.tasks.size()) + "), got " + std::to_string(execution_words.size()));
  for (size_t t = 0; t < suite.tasks.size(); ++t) {
    Execution chosen;
    if (execution_list) {
      TttConfig::Execution e;
      try {
        e = TttConfig::ParseExecution(execution_words[execution_words.size() == 1 ? 0 : t]);
      } catch (const std::invalid_argument& ex) {
        throw UsageError(prog + ": --execution: " + ex.what());
      }
      chosen = {e.ensemble_decay, e.execute_steps};
    } else {
      chosen = ensemble_auto ? AutoExecution(ckpt.metadata, suite.tasks[t].name)
                             : Execution{decays[t], DefaultExecuteSteps(decays[t])};
    }
    decays[t] = chosen.decay;
    executes[t] = static_cast<int>(execute_flag.value_or(chosen.execute));
  }
  bool mixed = false;
  for (int t : tasks) mixed |= decays[t] != decays[tasks[0]] || executes[t] != executes[tasks[0]];
  ensemble_decay = decays[tasks[0]];
  const int execute_steps = executes[tasks[0]];
  auto mode_text = [&](int t) { return ExecutionText({decays[t], executes[t]}); };
  if (mixed) {
    std::string line;
    for (int t : tasks) line += (line.empty() ? "" : "; ") + std::to_string(t) + " " + mode_text(t);
    if (execution_list)
      std::printf("execution: per task, as --execution names it: %s\n", line.c_str());
    else
      std::printf("execution: per task, as evolve sft chose on the validation states (--ensemble auto; --ensemble off for "
                  "whole chunks): %s\n", line.c_str());
  } else if (ensemble_decay)
    std::printf("execution: temporal ensembling, D = %s, planning %s%s\n", DefaultText(*ensemble_decay).c_str(),
                execute_steps == 1 ? "at every step" : ("every " + std::to_string(execute_steps) + " steps").c_str(), ensemble_auto ? " (--ensemble auto: as evolve sft chose on the validation states; --ensemble off for whole chunks)" : "");
  else
    std::printf("execution: whole chunks, %d of each 8 steps executed%s\n", execute_steps,
                !ensemble_auto ? ""
                : HasExecutionRecord(ckpt.metadata) ? " (--ensemble auto: as evolve sft chose on the validation states)"
                                                    : " (--ensemble auto: the checkpoint records no choice)");
  std::fflush(stdout);

  // Workers are separate processes: each owns its EGL context and scenes. They draw trials
  // from one counter in memory shared across fork.
  void* shared = mmap(nullptr, sizeof(std::atomic<int>), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (shared == MAP_FAILED) throw std::runtime_error("mmap of the trial counter failed");
  static_assert(std::atomic<int>::is_always_lock_free, "the trial counter must work across processes");
  std::atomic<int>* next_trial = new (shared) std::atomic<int>(0);
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::vector<pid_t> children;
  for (int w = 0; w < workers; ++w) {
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      close(fds[0]);
      int status = 0;
      try {
        EvaluateShard(policies, suite, tasks, trials, states, next_trial, video_dir, videos_per_task, executes,
                      decays, ensemble_gripper, static_cast<float>(temperature), sample_window, physics, fds[1]);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "evolve eval: worker %d: %s\n", w, e.what());
        status = 1;
      }
      _exit(status);
    }
    children.push_back(pid);
  }
  close(fds[1]);
  std::map<int, std::pair<int, int>> per_task;  // task -> (successes, trials)
  struct Trial {
    int task, trial, success, steps;
    unsigned at_end, ever;
  };
  std::vector<Trial> results;
  ProgressBar bar("eval " + suite.name, static_cast<long>(trials) * tasks.size());
  FILE* in = fdopen(fds[0], "r");
  int task, trial, success, steps, done = 0, ok = 0;
  unsigned at_end, ever;
  while (std::fscanf(in, "%d %d %d %d %u %u", &task, &trial, &success, &steps, &at_end, &ever) == 6) {
    results.push_back({task, trial, success, steps, at_end, ever});
    per_task[task].first += success;
    per_task[task].second += 1;
    ok += success;
    ++done;
    bar.Add(1, "success " + std::to_string(ok) + "/" + std::to_string(done));
  }
  std::fclose(in);
  bar.Finish();
  bool failed = false;
  for (pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    failed |= !WIFEXITED(status) || WEXITSTATUS(status) != 0;
  }
  munmap(shared, sizeof(std::atomic<int>));
  if (failed || done != trials * static_cast<int>(tasks.size())) {
    throw std::runtime_error("evaluation incomplete: " + std::to_string(done) + " of " +
                             std::to_string(trials * tasks.size()) + " trials reported");
  }
  nlohmann::json out = {{"suite", suite.name}, {"trials_per_task", trials}, {"policy", flags.Get("policy")}};
  if (mixed) {
    out["execution_per_task"] = true;  // each task's entry says how it ran
    out["ensemble_gripper"] = gripper;
  } else {
    out["execute_steps"] = execute_steps;
  }
  if (policies.size() > 1) out["ensemble_policies"] = policies.size();  // absent: one policy
  if (temperature > 0) out["temperature"] = temperature;  // absent: argmax, as every earlier file
  if (sample_window > 0) out["sample_window"] = sample_window;  // absent: the whole distribution
  if (states == SeedUse::kValidation) out["states"] = "validation";  // absent: the evaluation states
  if (physics.Name() != PhysicsOptions().Name()) out["physics"] = physics.Name();  // absent: the published settings
  if (ensemble_decay && !mixed) {  // absent: no temporal ensembling (or per task, below)
    out["ensemble_decay"] = *ensemble_decay;
    out["ensemble_gripper"] = gripper;
  }
  out["ensemble"] = ensemble_auto ? "auto" : ensemble_word;  // what was asked; ensemble_decay says what ran
  if (tasks.size() != suite.tasks.size()) out["task_indices"] = tasks;  // absent: every task
  out["tasks"] = nlohmann::json::array();
  std::printf("\n%s: success per task (%d trials each, %s init states %llu..%llu)\n", suite.name.c_str(), trials,
              states == SeedUse::kEval ? "evaluation" : "validation", static_cast<unsigned long long>(InitSeed(states, 0)),
              static_cast<unsigned long long>(InitSeed(states, trials - 1)));
  std::sort(results.begin(), results.end(),
            [](const Trial& a, const Trial& b) { return std::tie(a.task, a.trial) < std::tie(b.task, b.trial); });
  std::vector<std::string> breakdown;
  for (const auto& [t, r] : per_task) {
    const double rate = static_cast<double>(r.first) / r.second;
    // Per goal predicate, over this task's failures: how many reached it at some step and
    // how many still held it at the end (a sub-goal done, then undone, or never done).
    const auto& goal = suite.tasks[t].goal;
    nlohmann::json goals = nlohmann::json::array();
    const int failures = r.second - r.first;
    std::string line;
    for (size_t g = 0; g < goal.size(); ++g) {
      int reached = 0, kept = 0;
      for (const Trial& x : results)
        if (x.task == t && !x.success) {
          reached += (x.ever >> g) & 1u;
          kept += (x.at_end >> g) & 1u;
        }
      goals.push_back({{"predicate", DescribePredicate(goal[g])}, {"failures_reaching_it", reached}, {"failures_ending_with_it", kept}});
      line += (g ? "; " : "") + DescribePredicate(goal[g]) + " reached " + std::to_string(reached) + ", kept " + std::to_string(kept);
    }
    out["tasks"].push_back({{"name", suite.tasks[t].name}, {"instruction", suite.tasks[t].instruction}, {"success_rate", rate},
                            {"failures", failures}, {"goal_in_failures", goals}});
    if (mixed) {
      out["tasks"].back()["ensemble_decay"] = decays[t] ? nlohmann::json(*decays[t]) : nlohmann::json(nullptr);
      out["tasks"].back()["execute_steps"] = executes[t];
    }
    std::printf("  %2d  %5.1f%%  %s%s\n", t, 100 * rate, suite.tasks[t].instruction.c_str(),
                mixed ? ("  [" + mode_text(t) + "]").c_str() : "");
    if (failures > 0 && goal.size() > 1)
      breakdown.push_back("  " + std::to_string(t) + "  " + std::to_string(failures) + " failures: " + line);
  }
  out["trials"] = nlohmann::json::array();
  for (const Trial& x : results)
    out["trials"].push_back({{"task", x.task}, {"trial", x.trial}, {"success", x.success != 0}, {"steps", x.steps},
                             {"goal_held_at_end", x.at_end}, {"goal_ever_held", x.ever}});
  const double rate = static_cast<double>(ok) / done;
  out["success_rate"] = rate;
  std::printf("  suite %5.1f%%\n", 100 * rate);
  if (!breakdown.empty()) {
    std::printf("sub-goals in the failures of tasks with several (reached at some step, kept at the end):\n");
    for (const auto& b : breakdown) std::printf("%s\n", b.c_str());
  }
  if (!json_path.empty()) {
    std::string error;
    if (!nn::AtomicWriteFile(json_path, out.dump(2) + "\n", &error)) throw std::runtime_error(prog + ": " + error);
    std::printf("wrote %s\n", json_path.c_str());
  }
  return 0;
}

}  // namespace evolve::cli
