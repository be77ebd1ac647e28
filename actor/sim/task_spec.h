#pragma once
/// @file
/// Plain-data specifications of benchmark tasks, after EnvPool's "specs as data": a task is
/// a list of fixtures (static furniture with joints: cabinet drawers, a stove switch), a list
/// of free objects with their nominal placement, a language instruction, a goal (a
/// conjunction of predicates, LIBERO's BDDL in miniature) and the scripted expert's plan.
/// Nothing here touches MuJoCo: MjcfBuilder turns a TaskSpec into a scene, SimEnv runs it.
/// Immutable after construction; safe to share across threads.
///
/// Frame: the table surface is z = 0 (metres), x to the right and y away from the
/// agentview camera, which looks from -y; "front" means smaller y.

#include <array>
#include <string>
#include <vector>

#include "actor/sim/safety_limits.h"

namespace evolve {

/// Kinds of free (graspable or pushable) objects, all built from primitives.
enum class ObjectKind { kBowl, kPlate, kBox, kCan, kMug, kBottle, kBook, kRamekin, kPot };

/// Kinds of static fixtures.
enum class FixtureKind { kCabinet, kStove, kBasket, kTray, kRack, kCaddy };

using Rgba = std::array<float, 4>;

/// A free object. Its size (half extents for boxes; radius, half height for cylinders)
/// defaults by kind when left zero.
struct ObjectSpec {
  std::string name;            ///< unique in the task, e.g. "bowl_1"; MJCF body name
  ObjectKind kind;
  Rgba rgba;
  std::array<double, 2> xy;    ///< nominal centre on the table, metres
  std::string on;              ///< support: "" for the table, else an object name or a
                               ///< fixture surface ("stove", "cabinet", "cabinet_top_drawer")
  std::array<double, 3> size = {0, 0, 0};
  double jitter = 0.015;       ///< uniform init noise on x and y, metres (0 when on a support)
};

/// A fixture. Surfaces and interiors it exposes become MJCF sites named
/// "<name>_top" / "<name>_inside" (cabinet: "<name>_top_drawer_inside", ...).
struct FixtureSpec {
  std::string name;            ///< e.g. "cabinet"
  FixtureKind kind;
  std::array<double, 2> xy;
  /// Initial opening of the cabinet's drawers, metres ([0, kDrawerTravel]).
  double top_drawer_open = 0, bottom_drawer_open = 0;
};

/// Goal predicates over the simulator state.
enum class PredicateKind {
  kOn,        ///< object `a` rests on surface site or object `b`
  kIn,        ///< object `a` is inside the interior site `b`
  kOpen,      ///< drawer `a` (a slide joint name) is open
  kClosed,    ///< drawer `a` is closed
  kTurnedOn,  ///< stove `a` has its switch turned on
  kInRegion,  ///< object `a` is in the rectangle around body `b` shifted by `offset`
};

struct Predicate {
  PredicateKind kind;
  std::string a, b;
  std::array<double, 2> offset = {0, 0};
  std::array<double, 2> half = {0, 0};
};

/// One step of the scripted expert's plan.
enum class SkillKind { kPickPlace, kOpenDrawer, kCloseDrawer, kTurnOn, kPush };

struct Skill {
  SkillKind kind;
  std::string object;   ///< object to move, or drawer joint / stove name
  std::string target;   ///< destination site or object (pick-place), reference body (push)
  std::array<double, 2> offset = {0, 0};  ///< xy offset from the target's centre
};

struct TaskSpec {
  std::string suite;          ///< "spatial", "object", "goal", "long"
  int index = 0;              ///< [0, 10)
  std::string name;           ///< short id, e.g. "spatial_3_bowl_on_cookie_box"
  std::string instruction;    ///< the language instruction
  int max_steps = 0;          ///< control steps at 20 Hz (OpenVLA-OFT's per-suite limits)
  std::vector<FixtureSpec> fixtures;
  std::vector<ObjectSpec> objects;
  std::vector<Predicate> goal;     ///< conjunction
  std::vector<Skill> plan;         ///< the expert's skills, in order
  SafetyLimits limits;             ///< what exploration may command (actor/sim/safety.h)
};

struct SuiteSpec {
  std::string name;
  std::string description;
  int max_steps = 0;
  std::vector<TaskSpec> tasks;
};

/// Travel of a cabinet drawer's slide joint, metres.
inline constexpr double kDrawerTravel = 0.15;
/// A drawer is open at or beyond this opening and closed at or below kDrawerClosed, metres.
inline constexpr double kDrawerOpen = 0.1;
inline constexpr double kDrawerClosed = 0.01;
/// Stove switch angle (radians) above which the stove is on.
inline constexpr double kStoveOnAngle = 0.5;

}  // namespace evolve
