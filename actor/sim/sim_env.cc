#include "actor/sim/sim_env.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <random>
#include <stdexcept>

#include "actor/sim/init_states.h"
#include "actor/sim/mjcf_builder.h"

namespace evolve {
namespace {

// MuJoCo reports compiler warnings through a global callback; collect them per thread.
thread_local std::string* tl_warnings = nullptr;
void CaptureWarning(const char* msg) {
  if (tl_warnings) {
    *tl_warnings += msg;
    *tl_warnings += "\n";
  }
}
std::once_flag g_install_handler;

}  // namespace

MjModelPtr LoadMjcfString(const std::string& xml, std::string* error) {
  std::call_once(g_install_handler, [] { mju_user_warning = CaptureWarning; });
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kName = "scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) != 0) {
    *error = "could not allocate the MuJoCo virtual file";
    return nullptr;
  }
  const int idx = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  std::string warnings;
  tl_warnings = &warnings;
  char err[1000] = "";
  MjModelPtr model(mj_loadXML(kName, vfs.get(), err, sizeof(err)));
  tl_warnings = nullptr;
  mj_deleteVFS(vfs.get());
  if (!model) {
    *error = std::string("MJCF did not compile: ") + err;
    return nullptr;
  }
  if (err[0] != '\0' || !warnings.empty()) {
    *error = std::string("MJCF compiled with warnings: ") + err + warnings;
    return nullptr;
  }
  return model;
}

std::unique_ptr<SimEnv> SimEnv::Create(const TaskSpec& task, std::string* error, int render_size,
                                       const PhysicsOptions& physics) {
  MjModelPtr model = LoadMjcfString(BuildMjcf(task, render_size, physics), error);
  if (!model) {
    *error = "task " + task.name + ": " + *error;
    return nullptr;
  }
  return std::unique_ptr<SimEnv>(new SimEnv(task, std::move(model)));
}

SimEnv::SimEnv(const TaskSpec& task, MjModelPtr model)
    : task_(task), model_(std::move(model)), data_(mj_makeData(model_.get())) {
  const mjModel* m = model_.get();
  substeps_ = static_cast<int>(std::lround(1.0 / (ControlSpec::kHz * m->opt.timestep)));
  hand_body_ = mj_name2id(m, mjOBJ_BODY, "hand");
  mocap_id_ = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "mocap")];
  grip_site_ = mj_name2id(m, mjOBJ_SITE, "grip");
  finger_l_qpos_ = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "finger_l")];
  finger_r_qpos_ = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "finger_r")];
  for (const auto& o : task_.objects) object_half_[o.name] = ObjectHalfExtents(o);
  for (const auto& f : task_.fixtures) {
    if (f.kind != FixtureKind::kStove) continue;
    const int j = mj_name2id(m, mjOBJ_JOINT, (f.name + "_switch").c_str());
    const int g = mj_name2id(m, mjOBJ_GEOM, (f.name + "_burner").c_str());
    stove_switch_burner_.push_back({m->jnt_qposadr[j], g});
  }
  Reset(0);
}

void SimEnv::PlaceObjects(uint64_t init_seed) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  std::mt19937_64 rng(InitStateRngSeed(task_.name, init_seed));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  // Drawers first: their interiors are supports.
  for (const auto& f : task_.fixtures) {
    if (f.kind != FixtureKind::kCabinet) continue;
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, (f.name + "_top_drawer").c_str())]] = f.top_drawer_open;
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, (f.name + "_bottom_drawer").c_str())]] = f.bottom_drawer_open;
  }
  mj_forward(m, d);
  std::vector<std::array<double, 3>> placed;  // x, y, footprint radius of table objects
  for (const auto& o : task_.objects) {
    const auto h = object_half_.at(o.name);
    double x = o.xy[0], y = o.xy[1], z = h[2];
    if (!o.on.empty()) {
      const auto it = object_half_.find(o.on);
      if (it != object_half_.end()) {  // on another object, placed before it
        const auto p = BodyPos(o.on);
        x = p[0];
        y = p[1];
        z = p[2] + it->second[2] + h[2];
      } else {  // on a fixture surface or in a drawer: its site's bottom face
        const auto p = SitePos(o.on), sh = SiteHalf(o.on);
        x = p[0];
        y = p[1] - (o.on.find("drawer") != std::string::npos ? 0.02 : 0.0);
        z = p[2] - sh[2] + h[2] + 0.001;
      }
    } else {
      const double r = std::max(h[0], h[1]);
      for (int attempt = 0; attempt < 50; ++attempt) {
        x = o.xy[0] + o.jitter * unit(rng);
        y = o.xy[1] + o.jitter * unit(rng);
        bool clear = true;
        for (const auto& q : placed) clear &= std::hypot(x - q[0], y - q[1]) >= r + q[2] + 0.008;
        if (clear) break;
      }
      placed.push_back({x, y, r});
    }
    const int j = mj_name2id(m, mjOBJ_JOINT, o.name.c_str());
    double* q = d->qpos + m->jnt_qposadr[j];
    q[0] = x;
    q[1] = y;
    q[2] = z + 0.002;
    q[3] = 1;
    q[4] = q[5] = q[6] = 0;
    mj_forward(m, d);  // later objects may rest on this one
  }
}

void SimEnv::Reset(uint64_t init_seed) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  PlaceObjects(init_seed);
  d->ctrl[0] = GripperGeometry::kMaxOpening;
  d->qpos[finger_l_qpos_] = d->qpos[finger_r_qpos_] = GripperGeometry::kMaxOpening;
  mj_forward(m, d);
  // Settle for 0.25 s with the hand held at home.
  const int settle = static_cast<int>(0.25 / m->opt.timestep);
  for (int i = 0; i < settle; ++i) mj_step(m, d);
  std::fill(d->qvel, d->qvel + m->nv, 0.0);
  d->time = 0;
  steps_ = 0;
  unstable_ = !StateIsFinite();
  UpdateIndicators();
}

bool SimEnv::StateIsFinite() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(d->qpos[i]) || std::abs(d->qpos[i]) > 1e3) return false;
  for (int i = 0; i < m->nv; ++i)
    if (!std::isfinite(d->qvel[i]) || std::abs(d->qvel[i]) > 1e3) return false;
  // MuJoCo resets the state itself when it meets a bad qpos/qvel/qacc; its warning
  // counters are how we learn of it.
  return d->warning[mjWARN_BADQPOS].number == 0 && d->warning[mjWARN_BADQVEL].number == 0 &&
         d->warning[mjWARN_BADQACC].number == 0;
}

StepStatus SimEnv::Step(const Action& action) {
  if (unstable_) return StepStatus::kUnstable;
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  Action a;
  for (int i = 0; i < kActionDim; ++i) a[i] = std::isfinite(action[i]) ? std::clamp(action[i], -1.0, 1.0) : 0.0;

  // The mocap target moves by the action's delta, interpolated over the substeps so the
  // hand moves smoothly instead of jerking once per control step.
  double* mp = d->mocap_pos + 3 * mocap_id_;
  const double* hp = d->xpos + 3 * hand_body_;
  double start[3], goal[3];
  for (int i = 0; i < 3; ++i) {
    start[i] = mp[i];
    goal[i] = mp[i] + a[i] * ControlSpec::kMaxDeltaPos;
  }
  // Anti-windup: the target never runs more than 6 cm ahead of the hand.
  double dx[3] = {goal[0] - hp[0], goal[1] - hp[1], goal[2] - hp[2]};
  const double dist = std::sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
  if (dist > 0.06)
    for (int i = 0; i < 3; ++i) goal[i] = hp[i] + dx[i] * 0.06 / dist;
  goal[0] = std::clamp(goal[0], -0.45, 0.45);
  goal[1] = std::clamp(goal[1], -0.38, 0.4);
  goal[2] = std::clamp(goal[2], 0.06, 0.55);
  double rot[3] = {a[3] * ControlSpec::kMaxDeltaRot, a[4] * ControlSpec::kMaxDeltaRot,
                   a[5] * ControlSpec::kMaxDeltaRot};
  const double angle = mju_norm3(rot);
  if (angle > 1e-9) {
    double axis[3] = {rot[0] / angle, rot[1] / angle, rot[2] / angle}, dq[4], q[4];
    mju_axisAngle2Quat(dq, axis, angle);
    mju_mulQuat(q, dq, d->mocap_quat + 4 * mocap_id_);
    mju_normalize4(q);
    mju_copy4(d->mocap_quat + 4 * mocap_id_, q);
  }
  d->ctrl[0] = GripperGeometry::kMaxOpening * (1.0 - a[6]) / 2.0;
  for (int i = 0; i < substeps_; ++i) {
    const double f = static_cast<double>(i + 1) / substeps_;
    for (int k = 0; k < 3; ++k) mp[k] = start[k] + f * (goal[k] - start[k]);
    mj_step(m, d);
    if (!StateIsFinite()) {
      unstable_ = true;
      return StepStatus::kUnstable;
    }
  }
  ++steps_;
  UpdateIndicators();
  return StepStatus::kOk;
}

void SimEnv::UpdateIndicators() {
  for (auto [adr, geom] : stove_switch_burner_) {
    const bool on = data_->qpos[adr] > kStoveOnAngle;
    float* rgba = model_->geom_rgba + 4 * geom;
    rgba[0] = on ? 0.95f : 0.3f;
    rgba[1] = on ? 0.25f : 0.3f;
    rgba[2] = on ? 0.05f : 0.3f;
  }
}

Proprio SimEnv::GetProprio() const {
  const mjData* d = data_.get();
  Proprio p;
  for (int i = 0; i < 3; ++i) p.ee_pos[i] = d->site_xpos[3 * grip_site_ + i];
  const double* q = d->xquat + 4 * hand_body_;
  const double s = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double angle = 2.0 * std::atan2(s, q[0]);
  for (int i = 0; i < 3; ++i) p.ee_ori[i] = s > 1e-9 ? q[i + 1] / s * angle : 0.0;
  p.gripper = {d->qpos[finger_l_qpos_], d->qpos[finger_r_qpos_]};
  return p;
}

namespace {
int Lookup(const mjModel* m, mjtObj type, const std::string& name, const char* what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::invalid_argument(std::string("scene has no ") + what + " named '" + name + "'");
  return id;
}
}  // namespace

std::array<double, 3> SimEnv::BodyPos(const std::string& body) const {
  const int id = Lookup(model_.get(), mjOBJ_BODY, body, "body");
  const double* p = data_->xpos + 3 * id;
  return {p[0], p[1], p[2]};
}
bool SimEnv::Grasped(const std::string& object) const {
  const mjModel* m = model_.get();
  const int obj = Lookup(m, mjOBJ_BODY, object, "body");
  const int left = Lookup(m, mjOBJ_BODY, "finger_l", "body"), right = Lookup(m, mjOBJ_BODY, "finger_r", "body");
  bool touch_left = false, touch_right = false;
  for (int i = 0; i < data_->ncon; ++i) {
    const int a = m->geom_bodyid[data_->contact[i].geom1], b = m->geom_bodyid[data_->contact[i].geom2];
    if (a != obj && b != obj) continue;
    const int other = a == obj ? b : a;
    touch_left |= other == left;
    touch_right |= other == right;
  }
  return touch_left && touch_right;
}
std::array<double, 3> SimEnv::SitePos(const std::string& site) const {
  const int id = Lookup(model_.get(), mjOBJ_SITE, site, "site");
  const double* p = data_->site_xpos + 3 * id;
  return {p[0], p[1], p[2]};
}
std::array<double, 3> SimEnv::SiteHalf(const std::string& site) const {
  const int id = Lookup(model_.get(), mjOBJ_SITE, site, "site");
  const double* s = model_->site_size + 3 * id;
  return {s[0], s[1], s[2]};
}
double SimEnv::JointPos(const std::string& joint) const {
  const int id = Lookup(model_.get(), mjOBJ_JOINT, joint, "joint");
  return data_->qpos[model_->jnt_qposadr[id]];
}
std::array<double, 3> SimEnv::ObjectHalf(const std::string& object) const {
  auto it = object_half_.find(object);
  if (it == object_half_.end()) throw std::invalid_argument("task has no object named '" + object + "'");
  return it->second;
}
void SimEnv::SetObjectPosition(const std::string& object, const std::array<double, 3>& pos) {
  const int j = Lookup(model_.get(), mjOBJ_JOINT, object, "free joint");
  double* q = data_->qpos + model_->jnt_qposadr[j];
  double* v = data_->qvel + model_->jnt_dofadr[j];
  for (int i = 0; i < 3; ++i) q[i] = pos[i];
  q[3] = 1;
  q[4] = q[5] = q[6] = 0;
  for (int i = 0; i < 6; ++i) v[i] = 0;
  mj_forward(model_.get(), data_.get());
}

void SimEnv::SetJointPos(const std::string& joint, double value) {
  const int j = Lookup(model_.get(), mjOBJ_JOINT, joint, "joint");
  data_->qpos[model_->jnt_qposadr[j]] = value;
  mj_forward(model_.get(), data_.get());
  UpdateIndicators();
}

bool SimEnv::HasSite(const std::string& site) const {
  return mj_name2id(model_.get(), mjOBJ_SITE, site.c_str()) >= 0;
}

}  // namespace evolve
