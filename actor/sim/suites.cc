#include "actor/sim/suites.h"

#include <stdexcept>

namespace evolve {
namespace {

// Colours of the object catalogue.
constexpr Rgba kBlack = {0.08, 0.08, 0.09, 1};
constexpr Rgba kWhite = {0.93, 0.93, 0.9, 1};
constexpr Rgba kRed = {0.8, 0.12, 0.1, 1};
constexpr Rgba kOrange = {0.95, 0.5, 0.1, 1};
constexpr Rgba kYellow = {0.95, 0.85, 0.2, 1};
constexpr Rgba kGreen = {0.2, 0.6, 0.25, 1};
constexpr Rgba kBlue = {0.15, 0.3, 0.8, 1};
constexpr Rgba kBrown = {0.45, 0.25, 0.1, 1};
constexpr Rgba kPink = {0.9, 0.5, 0.6, 1};
constexpr Rgba kPurple = {0.5, 0.2, 0.6, 1};
constexpr Rgba kCream = {0.95, 0.92, 0.75, 1};
constexpr Rgba kSilver = {0.6, 0.6, 0.65, 1};

ObjectSpec Obj(std::string name, ObjectKind kind, Rgba rgba, double x, double y,
               std::string on = "") {
  ObjectSpec o;
  o.name = std::move(name);
  o.kind = kind;
  o.rgba = rgba;
  o.xy = {x, y};
  o.on = std::move(on);
  if (!o.on.empty()) o.jitter = 0.0;
  return o;
}

Predicate On(std::string a, std::string b) { return {PredicateKind::kOn, std::move(a), std::move(b)}; }
Predicate In(std::string a, std::string b) { return {PredicateKind::kIn, std::move(a), std::move(b)}; }
Skill PickPlace(std::string obj, std::string site, double dx = 0, double dy = 0) {
  return {SkillKind::kPickPlace, std::move(obj), std::move(site), {dx, dy}};
}

TaskSpec Task(const std::string& suite, int index, std::string name, std::string instruction,
              int max_steps) {
  TaskSpec t;
  t.suite = suite;
  t.index = index;
  t.name = suite + "_" + std::to_string(index) + "_" + name;
  t.instruction = std::move(instruction);
  t.max_steps = max_steps;
  return t;
}

// ---------------------------------------------------------------------------------------
// spatial: the same objects in different layouts; the bowl to move is named by its place.
SuiteSpec Spatial() {
  SuiteSpec s{"spatial", "same objects, different layouts; the target bowl is named by its place", 220, {}};
  struct Layout {
    const char* name;
    const char* where;  // phrase after "pick up the black bowl "
    double bx, by;      // target bowl
    std::string on;     // its support ("" table)
    double ox, oy;      // the other bowl
    double px, py;      // plate
    double rx, ry;      // ramekin
    double cx, cy;      // cookie box
    double top_open;    // cabinet top drawer opening
  };
  const std::vector<Layout> layouts = {
      {"between_plate_ramekin", "between the plate and the ramekin", 0.0, 0.0, "", 0.2, -0.12, -0.15, 0.0, 0.14, 0.0, -0.2, -0.15, 0},
      {"next_to_ramekin", "next to the ramekin", 0.21, -0.08, "", -0.12, -0.16, -0.1, 0.02, 0.21, 0.03, 0.05, -0.2, 0},
      {"table_center", "from table center", 0.0, -0.06, "", 0.24, -0.16, -0.2, -0.12, 0.22, 0.0, -0.15, 0.02, 0},
      {"on_cookie_box", "on the cookie box", 0.15, -0.1, "cookie_box", -0.05, -0.2, -0.16, -0.02, 0.0, 0.02, 0.15, -0.1, 0},
      {"in_top_drawer", "in the top drawer of the wooden cabinet", 0.0, 0.0, "cabinet_top_drawer_inside", 0.12, -0.16, 0.06, -0.02, 0.25, -0.1, -0.05, -0.2, kDrawerTravel},
      {"on_ramekin", "on the ramekin", -0.02, -0.18, "ramekin", 0.22, -0.05, 0.12, -0.02, -0.02, -0.18, -0.2, -0.12, 0},
      {"next_to_cookie_box", "next to the cookie box", -0.12, -0.06, "", 0.18, -0.2, 0.1, 0.02, 0.22, -0.1, -0.22, -0.06, 0},
      {"on_stove", "on the stove", 0.0, 0.0, "stove_top", -0.2, -0.14, 0.0, -0.08, -0.14, 0.0, 0.23, -0.14, 0},
      {"next_to_plate", "next to the plate", -0.06, -0.2, "", 0.24, -0.06, 0.08, -0.18, -0.2, 0.0, 0.15, 0.02, 0},
      {"on_cabinet", "on the wooden cabinet", 0.0, 0.0, "cabinet_top", 0.04, -0.2, 0.12, -0.06, 0.24, -0.18, -0.14, -0.14, 0},
  };
  for (int i = 0; i < 10; ++i) {
    const Layout& l = layouts[i];
    TaskSpec t = Task("spatial", i, l.name,
                      std::string("pick up the black bowl ") + l.where + " and place it on the plate", 220);
    FixtureSpec cab{"cabinet", FixtureKind::kCabinet, {-0.24, 0.25}};
    cab.top_drawer_open = l.top_open;
    t.fixtures = {cab, {"stove", FixtureKind::kStove, {0.22, 0.22}}};
    ObjectSpec box = Obj("cookie_box", ObjectKind::kBox, kOrange, l.cx, l.cy);
    box.size = {0.045, 0.045, 0.02};
    t.objects = {box, Obj("ramekin", ObjectKind::kRamekin, kCream, l.rx, l.ry)};
    std::string on = l.on == "cookie_box" || l.on == "ramekin" ? l.on : l.on;
    t.objects.push_back(Obj("plate", ObjectKind::kPlate, kWhite, l.px, l.py));
    t.objects.push_back(Obj("bowl_target", ObjectKind::kBowl, kBlack, l.bx, l.by, on));
    t.objects.push_back(Obj("bowl_other", ObjectKind::kBowl, kBlack, l.ox, l.oy));
    t.goal = {On("bowl_target", "plate_top")};
    t.plan = {PickPlace("bowl_target", "plate_top")};
    s.tasks.push_back(std::move(t));
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// object: different target objects, one goal: into the basket.
struct Grocery {
  const char* name;
  const char* words;
  ObjectKind kind;
  Rgba rgba;
};
const std::vector<Grocery>& Groceries() {
  static const std::vector<Grocery> g = {
      {"alphabet_soup", "alphabet soup", ObjectKind::kCan, kRed},
      {"cream_cheese", "cream cheese", ObjectKind::kBox, kBlue},
      {"salad_dressing", "salad dressing", ObjectKind::kCan, kGreen},
      {"bbq_sauce", "bbq sauce", ObjectKind::kCan, kBrown},
      {"ketchup", "ketchup", ObjectKind::kCan, kPink},
      {"tomato_sauce", "tomato sauce", ObjectKind::kCan, kOrange},
      {"butter", "butter", ObjectKind::kBox, kYellow},
      {"milk", "milk", ObjectKind::kBox, kWhite},
      {"chocolate_pudding", "chocolate pudding", ObjectKind::kBox, kPurple},
      {"orange_juice", "orange juice", ObjectKind::kBox, kCream},
  };
  return g;
}

SuiteSpec ObjectSuite() {
  SuiteSpec s{"object", "different target objects, one goal: put it in the basket", 280, {}};
  const auto& g = Groceries();
  const double slots[4][2] = {{-0.2, -0.12}, {-0.07, -0.17}, {0.07, -0.17}, {0.2, -0.12}};
  for (int i = 0; i < 10; ++i) {
    TaskSpec t = Task("object", i, g[i].name,
                      std::string("pick up the ") + g[i].words + " and place it in the basket", 280);
    t.fixtures = {{"basket", FixtureKind::kBasket, {0.0, 0.15}}};
    // The target and three distractors; the target's slot moves with the task.
    for (int k = 0; k < 4; ++k) {
      const Grocery& item = g[(i + k * 3) % 10];
      const int slot = (i + k) % 4;
      t.objects.push_back(Obj(item.name, item.kind, item.rgba, slots[slot][0], slots[slot][1]));
    }
    t.goal = {In(g[i].name, "basket_inside")};
    t.plan = {PickPlace(g[i].name, "basket_inside")};
    s.tasks.push_back(std::move(t));
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// goal: one scene, different goals.
TaskSpec GoalScene(int index, std::string name, std::string instruction) {
  TaskSpec t = Task("goal", index, std::move(name), std::move(instruction), 300);
  t.fixtures = {{"cabinet", FixtureKind::kCabinet, {-0.25, 0.25}},
                {"stove", FixtureKind::kStove, {0.2, 0.22}},
                {"rack", FixtureKind::kRack, {0.3, -0.08}},
                {"tray", FixtureKind::kTray, {-0.3, -0.1}}};
  t.objects = {Obj("plate", ObjectKind::kPlate, kWhite, -0.02, 0.02),
               Obj("bowl", ObjectKind::kBowl, kBlack, -0.13, -0.13),
               Obj("wine_bottle", ObjectKind::kBottle, {0.35, 0.05, 0.12, 1}, 0.13, -0.12),
               Obj("cream_cheese", ObjectKind::kBox, kBlue, 0.02, -0.2)};
  return t;
}

SuiteSpec Goal() {
  SuiteSpec s{"goal", "one scene, different goals", 300, {}};
  auto add = [&](TaskSpec t) { s.tasks.push_back(std::move(t)); };
  {
    TaskSpec t = GoalScene(0, "open_bottom_drawer", "open the bottom drawer of the cabinet");
    t.goal = {{PredicateKind::kOpen, "cabinet_bottom_drawer", ""}};
    t.plan = {{SkillKind::kOpenDrawer, "cabinet_bottom_drawer", ""}};
    add(t);
  }
  {
    TaskSpec t = GoalScene(1, "bowl_on_stove", "put the bowl on the stove");
    t.goal = {On("bowl", "stove_top")};
    t.plan = {PickPlace("bowl", "stove_top")};
    add(t);
  }
  {
    TaskSpec t = GoalScene(2, "bottle_on_cabinet", "put the wine bottle on top of the cabinet");
    t.goal = {On("wine_bottle", "cabinet_top")};
    t.plan = {PickPlace("wine_bottle", "cabinet_top")};
    add(t);
  }
  {
    TaskSpec t = GoalScene(3, "open_top_drawer_bowl_inside", "open the top drawer and put the bowl inside");
    t.goal = {{PredicateKind::kOpen, "cabinet_top_drawer", ""}, In("bowl", "cabinet_top_drawer_inside")};
    t.plan = {{SkillKind::kOpenDrawer, "cabinet_top_drawer", ""}, PickPlace("bowl", "cabinet_top_drawer_inside", 0, -0.02)};
    add(t);
  }
  {
    TaskSpec t = GoalScene(4, "bowl_on_cabinet", "put the bowl on top of the cabinet");
    t.goal = {On("bowl", "cabinet_top")};
    t.plan = {PickPlace("bowl", "cabinet_top")};
    add(t);
  }
  {
    TaskSpec t = GoalScene(5, "push_plate_front_of_stove", "push the plate to the front of the stove");
    Predicate p{PredicateKind::kInRegion, "plate", "stove", {0.0, -0.21}, {0.07, 0.05}};
    t.goal = {p};
    t.plan = {{SkillKind::kPush, "plate", "stove", {0.0, -0.21}}};
    add(t);
  }
  {
    TaskSpec t = GoalScene(6, "cream_cheese_in_tray", "put the cream cheese in the tray");
    t.goal = {In("cream_cheese", "tray_inside")};
    t.plan = {PickPlace("cream_cheese", "tray_inside")};
    add(t);
  }
  {
    TaskSpec t = GoalScene(7, "turn_on_stove", "turn on the stove");
    t.goal = {{PredicateKind::kTurnedOn, "stove", ""}};
    t.plan = {{SkillKind::kTurnOn, "stove", ""}};
    add(t);
  }
  {
    TaskSpec t = GoalScene(8, "bowl_on_plate", "put the bowl on the plate");
    t.goal = {On("bowl", "plate_top")};
    t.plan = {PickPlace("bowl", "plate_top")};
    add(t);
  }
  {
    TaskSpec t = GoalScene(9, "bottle_on_rack", "put the wine bottle on the rack");
    t.goal = {On("wine_bottle", "rack_top")};
    t.plan = {PickPlace("wine_bottle", "rack_top")};
    add(t);
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// long: two sub-goals chained.
SuiteSpec Long() {
  SuiteSpec s{"long", "two sub-goals chained", 520, {}};
  const auto& g = Groceries();
  auto grocery = [&](int k, double x, double y) { return Obj(g[k].name, g[k].kind, g[k].rgba, x, y); };
  auto two_in_basket = [&](int index, int a, int b, int distractor) {
    TaskSpec t = Task("long", index, std::string(g[a].name) + "_and_" + g[b].name + "_in_basket",
                      std::string("put both the ") + g[a].words + " and the " + g[b].words + " in the basket", 520);
    t.fixtures = {{"basket", FixtureKind::kBasket, {0.0, 0.16}}};
    t.objects = {grocery(a, -0.16, -0.12), grocery(b, 0.16, -0.14), grocery(distractor, 0.0, -0.2)};
    t.goal = {In(g[a].name, "basket_inside"), In(g[b].name, "basket_inside")};
    t.plan = {PickPlace(g[a].name, "basket_inside", -0.035, 0), PickPlace(g[b].name, "basket_inside", 0.035, 0)};
    return t;
  };
  s.tasks.push_back(two_in_basket(0, 0, 5, 6));  // alphabet soup + tomato sauce
  s.tasks.push_back(two_in_basket(1, 1, 6, 3));  // cream cheese + butter
  {
    TaskSpec t = Task("long", 2, "stove_on_and_pot", "turn on the stove and put the moka pot on it", 520);
    t.fixtures = {{"stove", FixtureKind::kStove, {0.12, 0.2}}};
    t.objects = {Obj("moka_pot", ObjectKind::kPot, kSilver, -0.15, -0.1),
                 Obj("bowl", ObjectKind::kBowl, kBlack, 0.2, -0.15)};
    t.goal = {{PredicateKind::kTurnedOn, "stove", ""}, On("moka_pot", "stove_top")};
    t.plan = {{SkillKind::kTurnOn, "stove", ""}, PickPlace("moka_pot", "stove_top")};
    s.tasks.push_back(t);
  }
  {
    TaskSpec t = Task("long", 3, "bowl_in_bottom_drawer_close",
                      "put the black bowl in the bottom drawer of the cabinet and close it", 520);
    FixtureSpec cab{"cabinet", FixtureKind::kCabinet, {-0.05, 0.25}};
    cab.bottom_drawer_open = kDrawerTravel;
    t.fixtures = {cab};
    t.objects = {Obj("bowl", ObjectKind::kBowl, kBlack, 0.2, -0.12),
                 Obj("plate", ObjectKind::kPlate, kWhite, -0.22, -0.1)};
    t.goal = {In("bowl", "cabinet_bottom_drawer_inside"), {PredicateKind::kClosed, "cabinet_bottom_drawer", ""}};
    t.plan = {PickPlace("bowl", "cabinet_bottom_drawer_inside", 0, -0.02),
              {SkillKind::kCloseDrawer, "cabinet_bottom_drawer", ""}};
    s.tasks.push_back(t);
  }
  {
    TaskSpec t = Task("long", 4, "mugs_on_plates",
                      "put the white mug on the left plate and put the yellow and white mug on the right plate", 520);
    t.objects = {Obj("left_plate", ObjectKind::kPlate, kWhite, -0.17, 0.12),
                 Obj("right_plate", ObjectKind::kPlate, kWhite, 0.17, 0.12),
                 Obj("white_mug", ObjectKind::kMug, kWhite, 0.12, -0.14),
                 Obj("yellow_white_mug", ObjectKind::kMug, kYellow, -0.1, -0.16)};
    t.goal = {On("white_mug", "left_plate_top"), On("yellow_white_mug", "right_plate_top")};
    t.plan = {PickPlace("white_mug", "left_plate_top"), PickPlace("yellow_white_mug", "right_plate_top")};
    s.tasks.push_back(t);
  }
  {
    TaskSpec t = Task("long", 5, "book_in_caddy_back",
                      "pick up the book and place it in the back compartment of the caddy", 520);
    t.fixtures = {{"caddy", FixtureKind::kCaddy, {0.05, 0.15}}};
    t.objects = {Obj("book", ObjectKind::kBook, kRed, -0.15, -0.14),
                 Obj("mug", ObjectKind::kMug, kWhite, 0.2, -0.12)};
    t.goal = {In("book", "caddy_back_inside")};
    t.plan = {PickPlace("book", "caddy_back_inside")};
    s.tasks.push_back(t);
  }
  {
    TaskSpec t = Task("long", 6, "mug_on_plate_pudding_right",
                      "put the white mug on the plate and put the chocolate pudding to the right of the plate", 520);
    t.objects = {Obj("plate", ObjectKind::kPlate, kWhite, -0.05, 0.1),
                 Obj("white_mug", ObjectKind::kMug, kWhite, -0.2, -0.14),
                 grocery(8, 0.15, -0.16)};
    Predicate right{PredicateKind::kInRegion, "chocolate_pudding", "plate", {0.14, 0.0}, {0.05, 0.06}};
    t.goal = {On("white_mug", "plate_top"), right};
    t.plan = {PickPlace("white_mug", "plate_top"), PickPlace("chocolate_pudding", "plate_top", 0.14, 0)};
    s.tasks.push_back(t);
  }
  s.tasks.push_back(two_in_basket(7, 0, 1, 7));  // alphabet soup + cream cheese
  {
    TaskSpec t = Task("long", 8, "both_pots_on_stove", "put both moka pots on the stove", 520);
    t.fixtures = {{"stove", FixtureKind::kStove, {0.0, 0.2}}};
    t.objects = {Obj("moka_pot_1", ObjectKind::kPot, kSilver, -0.18, -0.1),
                 Obj("moka_pot_2", ObjectKind::kPot, {0.45, 0.45, 0.5, 1}, 0.18, -0.12)};
    t.goal = {On("moka_pot_1", "stove_top"), On("moka_pot_2", "stove_top")};
    t.plan = {PickPlace("moka_pot_1", "stove_top", -0.04, 0), PickPlace("moka_pot_2", "stove_top", 0.04, 0)};
    s.tasks.push_back(t);
  }
  {
    TaskSpec t = Task("long", 9, "mug_in_top_drawer_close",
                      "put the yellow and white mug in the top drawer of the cabinet and close it", 520);
    FixtureSpec cab{"cabinet", FixtureKind::kCabinet, {0.05, 0.25}};
    cab.top_drawer_open = kDrawerTravel;
    t.fixtures = {cab};
    t.objects = {Obj("yellow_white_mug", ObjectKind::kMug, kYellow, -0.18, -0.12),
                 Obj("white_mug", ObjectKind::kMug, kWhite, 0.22, -0.14)};
    t.goal = {In("yellow_white_mug", "cabinet_top_drawer_inside"), {PredicateKind::kClosed, "cabinet_top_drawer", ""}};
    t.plan = {PickPlace("yellow_white_mug", "cabinet_top_drawer_inside", 0, -0.02),
              {SkillKind::kCloseDrawer, "cabinet_top_drawer", ""}};
    s.tasks.push_back(t);
  }
  return s;
}

}  // namespace

const std::vector<SuiteSpec>& AllSuites() {
  static const std::vector<SuiteSpec> suites = {Spatial(), ObjectSuite(), Goal(), Long()};
  return suites;
}

const SuiteSpec& FindSuite(const std::string& name) {
  for (const auto& s : AllSuites())
    if (s.name == name) return s;
  throw std::invalid_argument("unknown suite '" + name + "'; accepted: spatial, object, goal, long");
}

const TaskSpec& FindTask(const std::string& suite, int index) {
  const SuiteSpec& s = FindSuite(suite);
  if (index < 0 || index >= static_cast<int>(s.tasks.size())) {
    throw std::invalid_argument("task index must be in [0, " + std::to_string(s.tasks.size()) +
                                ") for suite " + suite + ", got " + std::to_string(index));
  }
  return s.tasks[index];
}

std::string DecoyObject(const TaskSpec& task, const Skill& skill) {
  if (skill.kind != SkillKind::kPickPlace) return "";
  const ObjectSpec* moved = nullptr;
  for (const ObjectSpec& o : task.objects)
    if (o.name == skill.object) moved = &o;
  if (!moved) return "";
  for (const ObjectSpec& o : task.objects) {
    if (o.kind != moved->kind || skill.target.rfind(o.name, 0) == 0 || moved->on == o.name) continue;
    // Not one the task itself moves (long's second can: moving it first is another order, no failure).
    bool in_plan = false;
    for (const Skill& s : task.plan) in_plan = in_plan || s.object == o.name;
    if (!in_plan) return o.name;
  }
  return "";
}

bool HasDecoy(const TaskSpec& task) {
  for (const Skill& s : task.plan)
    if (!DecoyObject(task, s).empty()) return true;
  return false;
}

}  // namespace evolve
