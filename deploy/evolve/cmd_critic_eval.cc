// evolve critic-eval: how good the progress estimate is (the paper's Table 3 for this
// benchmark): F1, precision, recall, critic calls and correlation per strategy on a
// balanced set of successful and failed rollouts, and a picture of the estimates. With
// several critics (--critic a,b,c) every member is scored alone and as an ensemble
// (issue 16 §3), on the same rollouts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "actor/sim/suites.h"
#include "critic/critic_ensemble.h"
#include "critic/progress_critic.h"
#include "critic/detection_metrics.h"
#include "critic/progress_estimator.h"
#include "actor/validation_set.h"
#include "deploy/cli/progress_bar.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "learner/instruction_tokenizer.h"
#include "learner/nn/atomic_file.h"
#include "learner/nn/checkpoint.h"

namespace evolve::cli {

namespace {

struct Scored {
  bool predicted;
  double estimate;
  int calls;
  std::vector<double> trace;
};

void DrawPlot(const std::string& path, const std::vector<const ValidationRollout*>& shown,
              const std::vector<std::string>& strategies, const std::vector<std::vector<Scored>>& scores_of_shown) {
  const int w = 360, h = 240, cols = 2, rows = (static_cast<int>(shown.size()) + 1) / 2;
  cv::Mat img(rows * h, cols * w, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar colours[] = {{200, 60, 30}, {40, 40, 220}, {40, 160, 40}, {160, 40, 160}, {0, 140, 220}};
  for (size_t k = 0; k < shown.size(); ++k) {
    const int ox = (k % cols) * w, oy = (k / cols) * h;
    const int left = ox + 40, right = ox + w - 10, top = oy + 30, bottom = oy + h - 30;
    cv::rectangle(img, {left, top}, {right, bottom}, cv::Scalar(180, 180, 180));
    const auto* r = shown[k];
    const std::string title = std::string(r->success ? "success" : "failure (" + r->kind + ")") + ", task " + std::to_string(r->task);
    cv::putText(img, title, {left, oy + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const int steps = std::max(1, r->steps());
    for (double level : {0.5, 0.95}) {
      const int y = bottom - static_cast<int>(level * (bottom - top));
      cv::line(img, {left, y}, {right, y}, cv::Scalar(225, 225, 225));
    }
    cv::putText(img, "1", {ox + 25, top + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0));
    cv::putText(img, "0", {ox + 25, bottom}, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0));
    cv::putText(img, "step " + std::to_string(steps), {right - 70, bottom + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0));
    for (size_t s = 0; s < strategies.size(); ++s) {
      const auto& trace = scores_of_shown[k][s].trace;
      cv::Point prev(left, bottom);
      for (size_t i = 0; i < trace.size(); ++i) {
        const int t = 16 * static_cast<int>(i + 1);
        cv::Point pt(left + (right - left) * std::min(t, steps) / steps, bottom - static_cast<int>(trace[i] * (bottom - top)));
        cv::line(img, prev, pt, colours[s % 5], 2, cv::LINE_AA);
        prev = pt;
      }
    }
  }
  for (size_t s = 0; s < strategies.size(); ++s)
    cv::putText(img, strategies[s], {10 + 130 * static_cast<int>(s), rows * h - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                colours[s % 5], 1, cv::LINE_AA);
  const std::string partial = PartialPath(path);
  if (!cv::imwrite(partial, img)) throw std::runtime_error("could not write " + partial);
  MoveIntoPlace(partial, path);
}

}  // namespace

int CriticEval(int argc, char** argv) {
  const std::string prog = "evolve critic-eval";
  FlagParser flags(prog, "Score progress-estimation strategies on a balanced set of successful and failed rollouts.");
  flags.Add("critic", "", "critic checkpoint, or several (comma-separated): each scored alone and as an ensemble", true);
  flags.Add("ensemble", "min", "with several critics, how their answers become one: min, mean, or mean-std (the mean less k standard deviations); several comma-separated: a row for each");
  flags.Add("ensemble-k", "1", "the k of --ensemble mean-std, [0, 10]");
  flags.Add("suite", "", "suite: spatial, object, goal, long", true);
  flags.Add("successes", "100", "successful rollouts in the set");
  flags.Add("failures", "100", "failed rollouts in the set");
  flags.Add("strategies", "interval,vanilla,uniform-4,uniform-8", "strategies to score, comma-separated");
  flags.Add("tau", "0.95", "success threshold on the estimate, (0, 1]");
  flags.Add("done-checks", "1", "consecutive checks above tau that end a rollout as done, [1, 16]");
  flags.Add("json", "", "write the table as JSON");
  flags.Add("plot", "", "write a PNG of the estimates over time for a few rollouts");
  flags.Add("seed", "0", "selects the critic-range init states");
  flags.Add("policy", "", "a weak policy checkpoint: its failed rollouts become a fourth kind of failure");
  flags.AddSwitch("wrong-object", "also the expert moving the wrong object (the scene's other object of its kind: spatial's other black bowl) as a kind of failure, in tasks that have one");
  flags.Add("policy-temperature", "1.0", "sampling temperature of the weak policy's rollouts, (0, 10]");
  flags.Add("policy-successes", "0",
            "with --policy: this many of --successes are the weak policy's own sampled successes (a task's "
            "shortfall after 30 tries per wanted success is made up by the expert), [0, --successes]");
  if (!flags.Parse(argc, argv)) return 0;
  for (const char* f : {"policy-temperature", "policy-successes"})
    if (flags.Get("policy").empty() && flags.Has(f))
      throw UsageError(prog + ": --" + f + " needs --policy (the weak policy whose rollouts it concerns)");
  const SuiteSpec& suite = SuiteFlag(flags, prog);
  const std::string json_path = flags.Get("json"), plot_path = flags.Get("plot");
  if (!json_path.empty()) CheckOutputPath(json_path, ".json", prog);
  if (!plot_path.empty()) CheckOutputPath(plot_path, ".png", prog);
  const std::vector<std::string> strategies = SplitList(flags.Get("strategies"));
  std::vector<ProgressOptions> options;
  {
    for (const auto& name : strategies) {
      try {
        options.push_back(ProgressOptions::FromName(name));
      } catch (const std::invalid_argument& e) {
        throw UsageError(prog + ": --strategies: " + e.what());
      }
      options.back().tau = flags.GetDouble("tau", 1e-6, 1.0);
      options.back().done_checks = static_cast<int>(flags.GetInt("done-checks", 1, 16));
    }
  }
  const CriticCheckpoints loaded = LoadCriticsFlag(flags.Get("critic"), prog, "critic");
  const std::vector<EnsembleScorer::Member> members = loaded.Members();
  const std::vector<std::string>& critic_paths = loaded.paths;
  const ProgressCritic::Config config = members[0].critic->config();
  std::vector<EnsembleRule> rules;
  try {
    for (const std::string& name : SplitList(flags.Get("ensemble")))
      rules.push_back(EnsembleRule::FromName(name, flags.GetDouble("ensemble-k", 0.0, 10.0)));
  } catch (const std::invalid_argument& e) {
    throw UsageError(prog + ": --ensemble: " + e.what());
  }
  if (rules.empty()) throw UsageError(prog + ": --ensemble: at least one rule expected (min, mean, mean-std)");
  // The scorers, one row of the table per scorer and strategy: each member alone, then
  // (with several) the ensemble under each rule.
  std::vector<std::string> scorer_names;
  for (size_t m = 0; m < members.size(); ++m)
    scorer_names.push_back(members.size() == 1 ? "" : "critic " + std::to_string(m + 1));
  if (members.size() > 1)
    for (const EnsembleRule& rule : rules)
      scorer_names.push_back("ensemble " + rule.name() +
                             (rule.kind == EnsembleRule::Kind::kMeanMinusStd ? " k=" + DefaultText(rule.k) : ""));
  ValidationOptions vo;
  vo.successes = static_cast<int>(flags.GetInt("successes", 1, 10000));
  vo.failures = static_cast<int>(flags.GetInt("failures", 1, 10000));
  vo.image = config.image;
  vo.seed = static_cast<uint64_t>(flags.GetInt("seed", 0, 1000));
  vo.wrong_object = flags.Switch("wrong-object");
  LoadedPolicy weak;
  if (!flags.Get("policy").empty()) {
    weak = LoadPolicyFlag(flags.Get("policy"), prog, "policy");
    vo.policy = weak.policy.get();
    vo.policy_params = weak.checkpoint.params.data();
    vo.policy_temperature = static_cast<float>(flags.GetDouble("policy-temperature", 1e-3, 10.0));
    vo.policy_successes = static_cast<int>(flags.GetInt("policy-successes", 0, vo.successes));
  }
  std::vector<ValidationRollout> set;
  {
    ProgressBar bar("rollouts " + suite.name, vo.successes + vo.failures);
    set = BuildValidationSet(suite, vo, [&](int, int) { bar.Add(1); });
  }
  // Score every strategy with every scorer on every rollout; each member's answers are
  // cached per rollout (the ensemble combines the members' cached answers).
  const size_t rows = scorer_names.size() * strategies.size();
  std::vector<std::vector<Scored>> scores(set.size(), std::vector<Scored>(rows));
  ProgressCritic::Workspace ws;
  ProgressCritic::Batch batch;
  ProgressBar bar("critic " + suite.name, static_cast<long>(set.size()));
  for (size_t r = 0; r < set.size(); ++r) {
    const ValidationRollout& ro = set[r];
    std::vector<std::map<std::pair<int, int>, double>> cache(members.size());
    const auto tokens = InstructionTokenizer::Benchmark().Encode(ro.instruction);
    auto member_score = [&](size_t m, int i, int j) {
      auto it = cache[m].find({i, j});
      if (it != cache[m].end()) return it->second;
      ProgressCritic::ResizeBatch(1, config.image, &batch);
      const ProgressCritic& critic = *members[m].critic;
      critic.SetFrame(ro.agentview[i].data(), ro.eye_in_hand[i].data(), ro.image, &batch, 0, 0);
      critic.SetFrame(ro.agentview[j].data(), ro.eye_in_hand[j].data(), ro.image, &batch, 0, 1);
      batch.tokens[0] = tokens;
      critic.Forward(members[m].params->data(), batch, &ws);
      return cache[m][{i, j}] = ws.value(0, 0);
    };
    for (size_t k = 0; k < scorer_names.size(); ++k) {
      std::function<double(int, int)> score = [&, k](int i, int j) { return member_score(k, i, j); };
      if (k >= members.size())
        score = [&, k](int i, int j) {
          std::vector<double> v;
          for (size_t m = 0; m < members.size(); ++m) v.push_back(member_score(m, i, j));
          return rules[k - members.size()].Combine(v);
        };
      for (size_t s = 0; s < strategies.size(); ++s) {
        ProgressEstimator e(options[s]);
        RunProgressEstimator(&e, ro.steps(), score);
        scores[r][k * strategies.size() + s] = {e.done(), e.progress(), e.critic_calls(), e.trace()};
      }
    }
    bar.Add(1);
  }
  bar.Finish();
  nlohmann::json out = {{"suite", suite.name}, {"successes", vo.successes}, {"failures", vo.failures},
                        {"tau", options[0].tau}, {"critic", flags.Get("critic")}};
  if (vo.policy_successes > 0) {
    std::map<std::string, int> success_kinds;  // where the successes came from
    for (const ValidationRollout& ro : set)
      if (ro.success) ++success_kinds[ro.kind];
    out["policy_successes_asked"] = vo.policy_successes;
    out["successes_by_kind"] = success_kinds;
    std::printf("\nsuccesses by kind:");
    for (const auto& [kind, n] : success_kinds) std::printf(" %s %d", kind.c_str(), n);
    std::printf(" (%d of the policy's asked)\n", vo.policy_successes);
  }
  if (members.size() > 1) {
    out["ensemble"] = {{"k", rules[0].k}, {"members", critic_paths}, {"rules", nlohmann::json::array()}};
    for (const EnsembleRule& rule : rules) out["ensemble"]["rules"].push_back(rule.name());
  }
  out["strategies"] = nlohmann::json::array();
  std::printf("\n%s: progress estimation on %d successful + %d failed rollouts (tau %.2f)\n", suite.name.c_str(),
              vo.successes, vo.failures, options[0].tau);
  std::printf("  %-34s %10s %8s %10s %8s %12s  %s\n", "strategy", "calls/roll", "F1", "precision", "recall",
              "correlation", "failures called successes, by kind");
  for (size_t row = 0; row < rows; ++row) {
    const size_t s = row % strategies.size();
    const std::string& scorer = scorer_names[row / strategies.size()];
    const std::string label = scorer.empty() ? strategies[s] : strategies[s] + " [" + scorer + "]";
    DoneDetection detection;
    std::map<std::string, std::pair<int, int>> fooled;  // failure kind -> (called a success, all)
    std::map<std::string, std::pair<int, int>> missed;  // success kind -> (not called a success, all)
    double calls = 0;
    std::vector<double> est, truth;
    for (size_t r = 0; r < set.size(); ++r) {
      const Scored& sc = scores[r][row];
      detection.Add(sc.predicted, set[r].success);
      if (!set[r].success) {
        fooled[set[r].kind].first += sc.predicted;
        ++fooled[set[r].kind].second;
      } else {
        missed[set[r].kind].first += !sc.predicted;
        ++missed[set[r].kind].second;
      }
      calls += sc.calls;
      est.push_back(sc.estimate);
      truth.push_back(set[r].final_progress);
    }
    const double precision = detection.precision(), recall = detection.recall(), f1 = detection.f1();
    const double corr = PearsonCorrelation(est, truth);
    calls /= set.size();
    std::printf("  %-34s %10.1f %8.3f %10.3f %8.3f %12.3f", label.c_str(), calls, f1, precision, recall, corr);
    nlohmann::json false_positives = nlohmann::json::object();
    for (const auto& [kind, counts] : fooled) {
      std::printf("  %s %d/%d", kind.c_str(), counts.first, counts.second);
      false_positives[kind] = {{"called_success", counts.first}, {"rollouts", counts.second}};
    }
    nlohmann::json false_negatives = nlohmann::json::object();
    for (const auto& [kind, counts] : missed) {
      if (missed.size() > 1) std::printf("  missed %s %d/%d", kind.c_str(), counts.first, counts.second);
      false_negatives[kind] = {{"missed", counts.first}, {"rollouts", counts.second}};
    }
    std::printf("\n");
    out["strategies"].push_back({{"name", strategies[s]}, {"scorer", scorer.empty() ? "critic" : scorer}, {"critic_calls_per_rollout", calls}, {"f1", f1},
                                 {"precision", precision}, {"recall", recall}, {"correlation", corr},
                                 {"false_positives_by_kind", false_positives},
                                 {"false_negatives_by_kind", false_negatives}});
  }
  if (!json_path.empty()) {
    std::string error;  // a full disk or a lost folder is an error, never a silently empty file
    if (!nn::AtomicWriteFile(json_path, out.dump(2) + "\n", &error)) throw std::runtime_error("evolve critic-eval: " + error);
    std::printf("wrote %s\n", json_path.c_str());
  }
  if (!plot_path.empty()) {
    std::vector<const ValidationRollout*> shown;
    std::vector<std::vector<Scored>> shown_scores;
    // Two successes and two failures of different kinds (a weak policy's first when there is
    // one: the failures test-time training has to recognise); stalls are flat and left out.
    int s_count = 0;
    std::vector<std::string> kinds_shown;
    for (const std::string want : {"policy", ""}) {
      for (size_t r = 0; r < set.size() && shown.size() < 4; ++r) {
        const bool fresh = std::find(kinds_shown.begin(), kinds_shown.end(), set[r].kind) == kinds_shown.end();
        const bool take = set[r].success ? want.empty() && s_count < 2
                                         : kinds_shown.size() < 2 && fresh && set[r].kind != "stall" &&
                                               (want.empty() || set[r].kind == want);
        if (!take) continue;
        if (set[r].success) ++s_count; else kinds_shown.push_back(set[r].kind);
        shown.push_back(&set[r]);
        // The plot shows the last scorer's strategies: the ensemble where there is one.
        shown_scores.emplace_back(scores[r].end() - strategies.size(), scores[r].end());
      }
    }
    DrawPlot(plot_path, shown, strategies, shown_scores);
    std::printf("wrote %s\n", plot_path.c_str());
  }
  return 0;
}

}  // namespace evolve::cli
