#include "actor/sim/scripted_expert.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "actor/sim/goal_oracle.h"
#include "actor/sim/mjcf_builder.h"

namespace evolve {

ScriptedExpert::ScriptedExpert(const SimEnv& env, uint64_t seed) : ScriptedExpert(env, seed, Options()) {}

ScriptedExpert::ScriptedExpert(const SimEnv& env, uint64_t seed, Options options)
    : env_(env), options_(options), plan_(options_.plan.empty() ? env.task().plan : options_.plan), rng_(seed) {
  if (options_.retries < 0) throw std::invalid_argument("ScriptedExpert: retries " + std::to_string(options_.retries) + " < 0");
  if (options_.retries > 0 && (!options_.plan.empty() || env.task().goal.size() != plan_.size())) {
    throw std::invalid_argument("ScriptedExpert: retries need the task's own plan with one goal predicate per skill; task " +
                                env.task().name + " has " + std::to_string(plan_.size()) + " skills and " +
                                std::to_string(env.task().goal.size()) + " predicates" +
                                (options_.plan.empty() ? "" : ", and a replaced plan was given"));
  }
}

size_t ScriptedExpert::NextSkill(size_t finished) const {
  if (options_.retries == 0) return finished + 1;
  if (skill_runs_ >= static_cast<int>(plan_.size()) + options_.retries) return plan_.size();
  const auto& goal = env_.task().goal;
  for (size_t i = 0; i < goal.size(); ++i)
    if (!PredicateHolds(goal[i], env_)) return i;
  return plan_.size();
}

ScriptedExpert::Vec3 ScriptedExpert::Ee() const { return env_.GetProprio().ee_pos; }

std::string ScriptedExpert::phase_name() const {
  if (done()) return "done";
  return phase_ < phases_.size() ? phases_[phase_].name : "planning";
}

void ScriptedExpert::PlanPickPlace(const Skill& s) {
  const std::string obj = s.object, site = s.target;
  const auto h = env_.ObjectHalf(obj);
  const auto sh = env_.SiteHalf(site);
  const bool into = site.find("_inside") != std::string::npos;
  // Height of the destination surface (the interior's floor, or the top surface) and of
  // whatever must be cleared on the way (a container's rim).
  auto surface_z = [this, site, sh, into] { return env_.SitePos(site)[2] - (into ? sh[2] : 0.0); };
  auto clear_z = [this, site, sh, into] { return env_.SitePos(site)[2] + (into ? sh[2] : 0.0); };
  auto grasp_z = [this, obj, h] {
    const double c = env_.BodyPos(obj)[2];
    return std::max(c + std::max(0.0, h[2] - 0.045), c - h[2] + 0.016);
  };
  auto travel_z = [this, obj, h, clear_z, grasp_z] {
    const double offset = grasp_z() - (env_.BodyPos(obj)[2] - h[2]);
    const double pick_bottom = env_.BodyPos(obj)[2] - h[2];
    return std::max({0.12, clear_z() + 0.05, pick_bottom + 0.05}) + offset;
  };
  auto dest = [this, site, s] {
    auto p = env_.SitePos(site);
    return Vec3{p[0] + s.offset[0], p[1] + s.offset[1], 0.0};
  };
  const double open = -1.0, closed = 1.0;
  // Fly in high enough that the fingers clear whatever surrounds the object (a drawer's
  // walls), then descend onto it.
  auto hover_z = [this, obj, h, travel_z] { return std::max(travel_z(), env_.BodyPos(obj)[2] + h[2] + 0.08); };
  phases_.push_back({"pick:rise", [=, this] { auto e = Ee(); return Vec3{e[0], e[1], std::max(e[2], hover_z())}; }, open, 0.02, 0, 30});
  phases_.push_back({"pick:above", [=, this] { auto p = env_.BodyPos(obj); return Vec3{p[0], p[1], hover_z()}; }, open, 0.01, 0, 60});
  phases_.push_back({"pick:descend", [=, this] { auto p = env_.BodyPos(obj); return Vec3{p[0], p[1], grasp_z()}; }, open, 0.005, 2, 40});
  phases_.push_back({"pick:close", [=, this] { return Ee(); }, closed, 1.0, 6, 6});
  phases_.push_back({"pick:lift", [=, this] {
                       grasp_offset_ = Ee()[2] - (env_.BodyPos(obj)[2] - h[2]);
                       auto e = Ee();
                       return Vec3{e[0], e[1], std::max(std::max(0.12, clear_z() + 0.05) + grasp_offset_, e[2] + 0.11)};
                     }, closed, 0.015, 0, 40});
  phases_.push_back({"place:carry", [=, this] { auto d = dest(); return Vec3{d[0], d[1], std::max(Ee()[2], std::max(0.12, clear_z() + 0.05) + grasp_offset_)}; }, closed, 0.01, 0, 80});
  phases_.push_back({"place:lower", [=, this] { auto d = dest(); return Vec3{d[0], d[1], surface_z() + grasp_offset_ + 0.012}; }, closed, 0.006, 0, 40});
  phases_.push_back({"place:release", [=, this] { return Ee(); }, open, 1.0, 5, 5});
  phases_.push_back({"place:retreat", [=, this] { auto e = Ee(); return Vec3{e[0], e[1], e[2] + 0.07}; }, open, 0.015, 0, 20});
  // A retrying expert resumes a pick that is under way rather than start it over: with the
  // object already in its grasp it lifts and carries (starting over would open the hand
  // and drop it), and right above the object with the hand open it descends.
  if (options_.retries > 0) {
    const auto e = Ee();
    const auto p = env_.BodyPos(obj);
    if (env_.Grasped(obj)) {
      phase_ = 4;  // pick:lift
    } else if (std::hypot(e[0] - p[0], e[1] - p[1]) < 0.01 && e[2] < hover_z() && e[2] > grasp_z()) {
      phase_ = 2;  // pick:descend
    }
  }
}

void ScriptedExpert::PlanDrawer(const Skill& s, bool open) {
  const std::string joint = s.object, handle = s.object + "_handle";
  const double half = 0.0, closed = 1.0;
  if (open) {  // grasp the handle from above and pull it out
    phases_.push_back({"drawer:rise", [=, this] { auto e = Ee(); auto h = env_.SitePos(handle); return Vec3{e[0], e[1], std::max(e[2], h[2] + 0.1)}; }, half, 0.02, 0, 30});
    phases_.push_back({"drawer:above", [=, this] { auto h = env_.SitePos(handle); return Vec3{h[0], h[1], h[2] + 0.08}; }, half, 0.008, 0, 60});
    phases_.push_back({"drawer:descend", [=, this] { auto h = env_.SitePos(handle); return Vec3{h[0], h[1], h[2] + 0.004}; }, half, 0.005, 2, 40});
    phases_.push_back({"drawer:grasp", [=, this] { return Ee(); }, closed, 1.0, 6, 6});
    phases_.push_back({"drawer:pull", [=, this] {
                         auto e = Ee();
                         return Vec3{e[0], e[1] - (kDrawerTravel - env_.JointPos(joint)) - 0.01, e[2]};
                       }, closed, 0.008, 0, 50});
    phases_.push_back({"drawer:release", [=, this] { return Ee(); }, half, 1.0, 4, 4});
    phases_.push_back({"drawer:retreat", [=, this] { auto e = Ee(); return Vec3{e[0], e[1] - 0.02, e[2] + 0.08}; }, half, 0.015, 0, 20});
  } else {  // push the handle from the front with closed fingers
    phases_.push_back({"drawer:rise", [=, this] { auto e = Ee(); auto h = env_.SitePos(handle); return Vec3{e[0], e[1], std::max(e[2], h[2] + 0.1)}; }, closed, 0.02, 0, 30});
    phases_.push_back({"drawer:front", [=, this] { auto h = env_.SitePos(handle); return Vec3{h[0], h[1] - 0.035, h[2] + 0.08}; }, closed, 0.008, 0, 60});
    phases_.push_back({"drawer:descend", [=, this] { auto h = env_.SitePos(handle); return Vec3{h[0], h[1] - 0.035, h[2]}; }, closed, 0.005, 0, 40});
    phases_.push_back({"drawer:push", [=, this] {
                         auto h = env_.SitePos(handle);
                         return Vec3{h[0], h[1] + env_.JointPos(joint) + 0.012, h[2]};
                       }, closed, 0.008, 0, 50});
    phases_.push_back({"drawer:back", [=, this] { auto e = Ee(); return Vec3{e[0], e[1] - 0.03, e[2]}; }, closed, 0.01, 0, 15});
    phases_.push_back({"drawer:retreat", [=, this] { auto e = Ee(); return Vec3{e[0], e[1], e[2] + 0.08}; }, closed, 0.015, 0, 20});
  }
}

void ScriptedExpert::PlanTurnOn(const Skill& s) {
  const std::string tip = s.object + "_switch_tip";
  const double closed = 1.0;
  phases_.push_back({"switch:rise", [=, this] { auto e = Ee(); auto t = env_.SitePos(tip); return Vec3{e[0], e[1], std::max(e[2], t[2] + 0.08)}; }, closed, 0.02, 0, 30});
  phases_.push_back({"switch:front", [=, this] { auto t = env_.SitePos(tip); return Vec3{t[0], t[1] - 0.045, t[2] + 0.04}; }, closed, 0.008, 0, 60});
  phases_.push_back({"switch:descend", [=, this] { auto t = env_.SitePos(tip); return Vec3{t[0], t[1] - 0.04, t[2] - 0.0}; }, closed, 0.006, 0, 30});
  phases_.push_back({"switch:push", [=, this] { auto t = env_.SitePos(tip); return Vec3{t[0], t[1] + 0.045, t[2] - 0.012}; }, closed, 0.008, 0, 30});
  // Lift clear of the lever before backing off, so the fingers cannot drag it back.
  phases_.push_back({"switch:lift", [=, this] { auto e = Ee(); return Vec3{e[0], e[1], e[2] + 0.06}; }, closed, 0.01, 0, 20});
  phases_.push_back({"switch:retreat", [=, this] { auto e = Ee(); return Vec3{e[0], e[1] - 0.04, e[2] + 0.02}; }, closed, 0.015, 0, 20});
}

void ScriptedExpert::PlanPush(const Skill& s) {
  const std::string obj = s.object, ref = s.target;
  const auto h = env_.ObjectHalf(obj);
  const double r = std::max(h[0], h[1]);
  const auto offset = s.offset;
  auto goal = [=, this] { auto b = env_.BodyPos(ref); return Vec3{b[0] + offset[0], b[1] + offset[1], 0}; };
  auto dir = [=, this] {
    auto p = env_.BodyPos(obj);
    auto g = goal();
    double dx = g[0] - p[0], dy = g[1] - p[1], n = std::max(1e-6, std::hypot(dx, dy));
    return Vec3{dx / n, dy / n, 0};
  };
  const double closed = 1.0;
  // Fingertips at a third of the object's height, so they meet its side, never its top.
  const double push_z = 0.7 * h[2] + GripperGeometry::kTipBelowGrip;
  auto start = [=, this](double z) {
    auto p = env_.BodyPos(obj);
    auto d = dir();
    return Vec3{p[0] - d[0] * (r + 0.03), p[1] - d[1] * (r + 0.03), z};
  };
  phases_.push_back({"push:rise", [=, this] { auto e = Ee(); return Vec3{e[0], e[1], std::max(e[2], 0.12)}; }, closed, 0.02, 0, 30});
  phases_.push_back({"push:behind", [=] { return start(0.1); }, closed, 0.008, 0, 60});
  phases_.push_back({"push:descend", [=] { return start(push_z); }, closed, 0.005, 0, 30});
  // Three strokes, each aimed anew from where the object went (a pushed box turns and
  // drifts sideways); the gripper re-aligns behind the object between strokes.
  const double fractions[3] = {0.6, 1.0, 1.0};
  for (int stroke = 0; stroke < 3; ++stroke) {
    if (stroke > 0) {
      phases_.push_back({"push:lift", [=, this] { auto e = Ee(); return Vec3{e[0], e[1], 0.06}; }, closed, 0.01, 0, 15});
      phases_.push_back({"push:realign", [=] { return start(0.06); }, closed, 0.008, 0, 30});
      phases_.push_back({"push:descend", [=] { return start(push_z); }, closed, 0.005, 0, 20});
    }
    const double frac = fractions[stroke];
    phases_.push_back({"push:stroke", [=, this] {
                         auto p = env_.BodyPos(obj);
                         auto g = goal();
                         auto d = dir();
                         return Vec3{p[0] + (g[0] - p[0]) * frac - d[0] * (r + 0.008),
                                     p[1] + (g[1] - p[1]) * frac - d[1] * (r + 0.008), push_z};
                       }, closed, 0.008, 0, 50});
  }
  phases_.push_back({"push:retreat", [=, this] { auto e = Ee(); return Vec3{e[0], e[1], 0.12}; }, closed, 0.015, 0, 20});
}

void ScriptedExpert::PlanSkill() {
  phases_.clear();
  phase_ = 0;
  phase_started_ = false;
  const Skill& s = plan_[skill_];
  switch (s.kind) {
    case SkillKind::kPickPlace: PlanPickPlace(s); break;
    case SkillKind::kOpenDrawer: PlanDrawer(s, true); break;
    case SkillKind::kCloseDrawer: PlanDrawer(s, false); break;
    case SkillKind::kTurnOn: PlanTurnOn(s); break;
    case SkillKind::kPush: PlanPush(s); break;
  }
}

Action ScriptedExpert::Act() {
  Action a{};
  if (!started_) {
    started_ = true;
    if (options_.retries > 0) skill_ = NextSkill(0);
  }
  for (int guard = 0; guard < 64; ++guard) {
    if (done()) {
      a[6] = -1;
      command_ = a;
      return a;
    }
    if (phases_.empty()) {
      PlanSkill();
      ++skill_runs_;
    }
    if (phase_ >= phases_.size()) {
      skill_ = NextSkill(skill_);
      phases_.clear();
      continue;
    }
    Phase& ph = phases_[phase_];
    if (!phase_started_) {
      target_ = ph.target();
      if (ph.tol < 0.5) {
        for (int i = 0; i < 3; ++i) target_[i] += options_.waypoint_noise * normal_(rng_);
      }
      phase_steps_ = 0;
      phase_started_ = true;
    }
    const Vec3 e = Ee();
    const double err = std::sqrt(std::pow(target_[0] - e[0], 2) + std::pow(target_[1] - e[1], 2) +
                                 std::pow(target_[2] - e[2], 2));
    const bool reached = ph.tol >= 0.5 || err < ph.tol;
    if ((reached && phase_steps_ >= ph.hold) || phase_steps_ >= ph.max_steps) {
      ++phase_;
      phase_started_ = false;
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      const double u = (target_[i] - e[i]) / ControlSpec::kMaxDeltaPos;
      command_[i] = std::clamp(u, -1.0, 1.0);
      a[i] = std::clamp(u + options_.action_noise * normal_(rng_), -1.0, 1.0);
    }
    // Hold the hand upright: rotate back against the current orientation.
    const auto ori = env_.GetProprio().ee_ori;
    for (int i = 0; i < 3; ++i) a[3 + i] = std::clamp(-ori[i] / ControlSpec::kMaxDeltaRot, -1.0, 1.0);
    a[6] = ph.grip;
    for (int i = 3; i < 7; ++i) command_[i] = a[i];
    ++phase_steps_;
    return a;
  }
  command_ = a;
  return a;
}

}  // namespace evolve
