#pragma once
/// @file
/// ScriptedExpert: a planner with access to the simulator state that produces the
/// demonstrations. It runs the task's plan (pick-and-place, open/close a drawer, turn on a
/// stove, push) as a sequence of waypoint phases; each phase fixes its target from the state
/// when it starts, and a proportional controller turns the remaining error into the
/// 7-number action. Gaussian action noise and per-waypoint offsets make demonstrations
/// differ. With `retries` > 0 it closes the loop over its skills: it runs the first skill
/// of the plan whose goal predicate does not hold, so it skips what is already done (taking
/// over from another controller) and tries a missed grasp or placement again. Reads the
/// SimEnv it was given (which must outlive it); one thread.

#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "actor/sim/sim_env.h"

namespace evolve {

class ScriptedExpert {
 public:
  struct Options {
    double action_noise = 0.08;    ///< std of Gaussian noise on each position action
    double waypoint_noise = 0.003; ///< std of per-waypoint target offsets, metres
    /// Replaces the task's plan when not empty (perturbed experts for validation sets).
    std::vector<Skill> plan;
    /// 0: run the plan's skills once each, in order. N > 0: after every skill (and before
    /// the first) pick the first skill whose goal predicate (the task's goal[i] for plan[i])
    /// does not hold, done when all hold, giving up after N skill runs beyond the plan's
    /// length. Needs the task's own plan with one goal predicate per skill.
    int retries = 0;
  };

  ScriptedExpert(const SimEnv& env, uint64_t seed);
  ScriptedExpert(const SimEnv& env, uint64_t seed, Options options);

  /// The next action for the current state, execution noise included.
  Action Act();
  /// The planner's command behind the last Act(), before execution noise: what the expert
  /// meant to do in the state it saw (the label of a noise-injected demonstration, as in
  /// DART). All zeros but the gripper before the first Act() and once done().
  const Action& last_command() const { return command_; }
  /// True once every skill of the plan has run.
  bool done() const { return skill_ >= plan_.size(); }
  /// Index into the plan of the skill behind the last Act() (the plan's size once done()).
  size_t skill_index() const { return skill_; }
  /// Skills started so far (more than the plan's length only when a skill was retried).
  int skill_runs() const { return skill_runs_; }
  /// Name of the current phase, for debugging ("pick_place:descend").
  std::string phase_name() const;

 private:
  using Vec3 = std::array<double, 3>;
  struct Phase {
    std::string name;
    std::function<Vec3()> target;  // evaluated when the phase starts
    double grip;                    // gripper command held through the phase
    double tol = 0.006;             // position tolerance to finish, metres
    int hold = 0;                   // minimum steps in the phase
    int max_steps = 60;             // the phase ends after this many steps regardless
  };
  void PlanSkill();
  // The skill to run next: the next in order, or with retries the first whose predicate
  // does not hold (the plan's size when none is left).
  size_t NextSkill(size_t finished) const;
  void PlanPickPlace(const struct Skill& s);
  void PlanDrawer(const struct Skill& s, bool open);
  void PlanTurnOn(const struct Skill& s);
  void PlanPush(const struct Skill& s);
  Vec3 Ee() const;

  const SimEnv& env_;
  Options options_;
  std::vector<Skill> plan_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  size_t skill_ = 0;
  int skill_runs_ = 0;
  bool started_ = false;
  std::vector<Phase> phases_;
  size_t phase_ = 0;
  bool phase_started_ = false;
  Vec3 target_{};
  Action command_{};
  int phase_steps_ = 0;
  double grasp_offset_ = 0.0;  // grip height above the held object's bottom
};

}  // namespace evolve
