#include "actor/sim/mjcf_builder.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace evolve {
namespace {

std::string F(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}
std::string V3(double a, double b, double c) { return F(a) + " " + F(b) + " " + F(c); }
std::string Rgb(const Rgba& c) { return V3(c[0], c[1], c[2]) + " " + F(c[3]); }

// Visual-only geoms: no contact, no mass.
constexpr const char* kVisual = " contype=\"0\" conaffinity=\"0\" group=\"1\" mass=\"0\"";
constexpr Rgba kWood = {0.55, 0.37, 0.22, 1};
constexpr Rgba kDarkWood = {0.42, 0.27, 0.15, 1};
constexpr Rgba kMetal = {0.25, 0.25, 0.27, 1};
constexpr Rgba kWicker = {0.76, 0.6, 0.38, 1};

// Emits a box geom; `solid` false makes it visual only.
void Box(std::ostream& os, const std::string& name, std::array<double, 3> pos,
         std::array<double, 3> half, const Rgba& rgba, bool solid = true,
         const std::string& extra = "") {
  os << "      <geom " << (name.empty() ? "" : "name=\"" + name + "\" ") << "type=\"box\" pos=\""
     << V3(pos[0], pos[1], pos[2]) << "\" size=\"" << V3(half[0], half[1], half[2])
     << "\" rgba=\"" << Rgb(rgba) << "\"" << (solid ? "" : kVisual)
     << " " << extra << "/>\n";
}
void Cyl(std::ostream& os, std::array<double, 3> pos, double r, double hh, const Rgba& rgba,
         bool solid = true, const std::string& extra = "") {
  os << "      <geom type=\"cylinder\" pos=\"" << V3(pos[0], pos[1], pos[2]) << "\" size=\"" << F(r)
     << " " << F(hh) << "\" rgba=\"" << Rgb(rgba) << "\""
     << (solid ? "" : kVisual) << " " << extra << "/>\n";
}
// A round object: a visual cylinder and, for contact, two boxes at 45 degrees (an
// octagonal prism). MuJoCo 2.2 collides boxes with dedicated routines, while its general
// convex collider gives wrong normals for a cylinder's flat face resting on a box.
void Prism(std::ostream& os, std::array<double, 3> pos, double r, double hh, const Rgba& rgba,
           double mass, const std::string& phys) {
  Cyl(os, pos, r, hh, rgba, false);
  const double s = r * 0.88;
  for (const char* q : {"1 0 0 0"}) {
    os << "      <geom type=\"box\" pos=\"" << V3(pos[0], pos[1], pos[2]) << "\" quat=\"" << q
       << "\" size=\"" << V3(s, s, hh) << "\" rgba=\"0 0 0 0\" group=\"3\" mass=\"" << F(mass)
       << "\" " << phys << "/>\n";
  }
}
void Site(std::ostream& os, const std::string& name, std::array<double, 3> pos,
          std::array<double, 3> half) {
  os << "      <site name=\"" << name << "\" type=\"box\" pos=\"" << V3(pos[0], pos[1], pos[2])
     << "\" size=\"" << V3(half[0], half[1], half[2]) << "\" rgba=\"0 1 0 0\" group=\"4\"/>\n";
}

// An open-top container: floor and four walls; interior half extents (hx, hy), wall height h.
void Container(std::ostream& os, const std::string& name, double hx, double hy, double h,
               const Rgba& rgba, bool divided = false) {
  const double t = 0.005;
  Box(os, "", {0, 0, t}, {hx + 2 * t, hy + 2 * t, t}, rgba);
  Box(os, "", {-hx - t, 0, h / 2}, {t, hy + 2 * t, h / 2}, rgba);
  Box(os, "", {hx + t, 0, h / 2}, {t, hy + 2 * t, h / 2}, rgba);
  Box(os, "", {0, -hy - t, h / 2}, {hx, t, h / 2}, rgba);
  Box(os, "", {0, hy + t, h / 2}, {hx, t, h / 2}, rgba);
  if (divided) {
    Box(os, "", {0, 0, h / 2}, {hx, t, h / 2}, rgba);
    const double cy = hy / 2 + t / 2, chy = hy / 2 - t / 2 - 0.004;
    Site(os, name + "_front_inside", {0, -cy, h / 2 + t}, {hx - 0.004, chy, h / 2});
    Site(os, name + "_back_inside", {0, cy, h / 2 + t}, {hx - 0.004, chy, h / 2});
  } else {
    Site(os, name + "_inside", {0, 0, h / 2 + t}, {hx - 0.004, hy - 0.004, h / 2});
  }
}

// Cabinet: shell half extents (W, D, H) with two drawers on slide joints opening toward -y.
constexpr double kCabW = 0.1, kCabD = 0.1, kCabH = 0.12, kCabT = 0.005;

void Drawer(std::ostream& os, const std::string& cab, const std::string& which, double z_low,
            double handle_x, double open) {
  const double wd = kCabW - 2 * kCabT - 0.003, dd = kCabD - kCabT - 0.004;
  const double hh = (kCabH - 3 * kCabT) / 2 - 0.002;
  const double body_y = -kCabD + dd + 0.006;
  const std::string n = cab + "_" + which + "_drawer";
  os << "    <body name=\"" << n << "\" pos=\"" << V3(0, body_y, z_low) << "\">\n";
  os << "      <joint name=\"" << n << "\" type=\"slide\" axis=\"0 -1 0\" range=\"0 "
     << F(kDrawerTravel) << "\" damping=\"8\" frictionloss=\"1\" armature=\"0.05\" ref=\"0\"/>\n";
  (void)open;
  const std::string d = "density=\"400\"";
  Box(os, "", {0, 0, 0.004}, {wd, dd, 0.004}, kWood, true, d);
  Box(os, "", {0, -dd, hh}, {wd + 0.002, 0.006, hh}, kDarkWood, true, d);
  Box(os, "", {0, dd, hh * 0.8}, {wd, 0.004, hh * 0.8}, kWood, true, d);
  Box(os, "", {-wd, 0, hh * 0.8}, {0.004, dd, hh * 0.8}, kWood, true, d);
  Box(os, "", {wd, 0, hh * 0.8}, {0.004, dd, hh * 0.8}, kWood, true, d);
  // Handle: a bar 4.5 cm in front of the panel on two posts, grasped from above.
  const double bar_y = -dd - 0.006 - 0.045;
  Box(os, "", {handle_x, bar_y, hh}, {0.026, 0.006, 0.006}, kMetal, true, d);
  Box(os, "", {handle_x - 0.022, bar_y + 0.0225, hh}, {0.004, 0.0225, 0.005}, kMetal, true, d);
  Box(os, "", {handle_x + 0.022, bar_y + 0.0225, hh}, {0.004, 0.0225, 0.005}, kMetal, true, d);
  os << "      <site name=\"" << n << "_handle\" pos=\"" << V3(handle_x, bar_y, hh)
     << "\" size=\"0.005\" rgba=\"1 0 0 0\" group=\"4\"/>\n";
  Site(os, n + "_inside", {0, 0, hh + 0.004}, {wd - 0.006, dd - 0.006, hh});
  os << "    </body>\n";
}

void Fixture(std::ostream& os, const FixtureSpec& f) {
  const double x = f.xy[0], y = f.xy[1];
  switch (f.kind) {
    case FixtureKind::kCabinet: {
      os << "    <body name=\"" << f.name << "\" pos=\"" << V3(x, y, 0) << "\">\n";
      const double W = kCabW, D = kCabD, H = kCabH, t = kCabT;
      Box(os, "", {-W + t, 0, H}, {t, D, H}, kWood);
      Box(os, "", {W - t, 0, H}, {t, D, H}, kWood);
      Box(os, "", {0, D - t, H}, {W, t, H}, kWood);
      Box(os, "", {0, 0, 2 * H - t}, {W, D, t}, kWood);
      Box(os, "", {0, 0, t}, {W, D, t}, kWood);
      Box(os, "", {0, 0, H}, {W - 2 * t, D, t}, kWood);
      Site(os, f.name + "_top", {0, 0, 2 * H}, {W - 0.02, D - 0.02, 0.001});
      Drawer(os, f.name, "bottom", 2 * t, 0.058, f.bottom_drawer_open);
      Drawer(os, f.name, "top", H + t, -0.058, f.top_drawer_open);
      os << "    </body>\n";
      break;
    }
    case FixtureKind::kStove: {
      os << "    <body name=\"" << f.name << "\" pos=\"" << V3(x, y, 0) << "\">\n";
      Box(os, "", {0, 0, 0.02}, {0.1, 0.09, 0.02}, {0.15, 0.15, 0.16, 1});
      os << "      <geom name=\"" << f.name << "_burner\" type=\"cylinder\" pos=\"0 0 0.0405\" "
         << "size=\"0.055 0.001\" rgba=\"0.3 0.3 0.3 1\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n";
      Site(os, f.name + "_top", {0, 0, 0.04}, {0.075, 0.065, 0.001});
      Box(os, "", {0.06, -0.11, 0.01}, {0.014, 0.02, 0.01}, kMetal);
      os << "      <body name=\"" << f.name << "_switch\" pos=\"0.06 -0.12 0.02\">\n";
      os << "        <joint name=\"" << f.name << "_switch\" type=\"hinge\" axis=\"-1 0 0\" "
         << "range=\"0 0.8\" damping=\"0.05\" frictionloss=\"0.03\" armature=\"0.001\"/>\n";
      os << "        <geom type=\"capsule\" fromto=\"0 0 0 0 0 0.055\" size=\"0.007\" rgba=\"0.8 0.1 0.1 1\" density=\"500\"/>\n";
      os << "        <site name=\"" << f.name << "_switch_tip\" pos=\"0 0 0.055\" size=\"0.005\" rgba=\"1 0 0 0\" group=\"4\"/>\n";
      os << "      </body>\n";
      os << "    </body>\n";
      break;
    }
    case FixtureKind::kBasket:
      os << "    <body name=\"" << f.name << "\" pos=\"" << V3(x, y, 0) << "\">\n";
      Container(os, f.name, 0.08, 0.08, 0.07, kWicker);
      os << "    </body>\n";
      break;
    case FixtureKind::kTray:
      os << "    <body name=\"" << f.name << "\" pos=\"" << V3(x, y, 0) << "\">\n";
      Container(os, f.name, 0.07, 0.06, 0.03, {0.2, 0.45, 0.7, 1});
      os << "    </body>\n";
      break;
    case FixtureKind::kCaddy:
      os << "    <body name=\"" << f.name << "\" pos=\"" << V3(x, y, 0) << "\">\n";
      Container(os, f.name, 0.065, 0.1, 0.05, {0.35, 0.55, 0.3, 1}, /*divided=*/true);
      os << "    </body>\n";
      break;
    case FixtureKind::kRack:
      os << "    <body name=\"" << f.name << "\" pos=\"" << V3(x, y, 0) << "\">\n";
      Box(os, "", {0, 0, 0.045}, {0.065, 0.055, 0.005}, kMetal);
      for (double sx : {-0.055, 0.055})
        for (double sy : {-0.045, 0.045}) Box(os, "", {sx, sy, 0.02}, {0.006, 0.006, 0.02}, kMetal);
      Site(os, f.name + "_top", {0, 0, 0.05}, {0.055, 0.045, 0.001});
      os << "    </body>\n";
      break;
  }
}

void Object(std::ostream& os, const ObjectSpec& o) {
  const auto h = ObjectHalfExtents(o);
  // Placed at the origin; SimEnv::Reset sets the pose of every free body.
  os << "    <body name=\"" << o.name << "\" pos=\"0 0 " << F(h[2]) << "\">\n";
  os << "      <freejoint name=\"" << o.name << "\"/>\n";
  const std::string phys = "friction=\"1.2 0.01 0.001\" solref=\"0.01 1\"";
  const Rgba lighter = {std::min(1.f, o.rgba[0] + 0.25f), std::min(1.f, o.rgba[1] + 0.25f),
                        std::min(1.f, o.rgba[2] + 0.25f), 1};
  switch (o.kind) {
    case ObjectKind::kBowl:
      Prism(os, {0, 0, 0}, h[0], h[2], o.rgba, 0.1, phys);
      Cyl(os, {0, 0, h[2]}, h[0] * 0.8, 0.0012, lighter, false);
      break;
    case ObjectKind::kPlate:
      Prism(os, {0, 0, 0}, h[0], h[2], o.rgba, 0.15, phys);
      Cyl(os, {0, 0, h[2]}, h[0] * 0.7, 0.0008, {0.85, 0.85, 0.85, 1}, false);
      break;
    case ObjectKind::kRamekin:
    case ObjectKind::kCan:
      Prism(os, {0, 0, 0}, h[0], h[2], o.rgba, 0.1, phys);
      Cyl(os, {0, 0, h[2] * 0.3}, h[0] + 0.0008, h[2] * 0.35, lighter, false);
      break;
    case ObjectKind::kPot:
      Prism(os, {0, 0, 0}, h[0], h[2], o.rgba, 0.12, phys);
      Cyl(os, {0, 0, h[2] + 0.006}, 0.008, 0.006, kMetal, false);
      Box(os, "", {h[0] + 0.008, 0, h[2] * 0.3}, {0.008, 0.003, 0.012}, kMetal, false);
      break;
    case ObjectKind::kMug:
      Prism(os, {0, 0, 0}, h[1], h[2], o.rgba, 0.1, phys);
      Box(os, "", {h[1] + 0.007, 0, 0}, {0.007, 0.004, h[2] * 0.55}, lighter, true, phys + " mass=\"0.01\"");
      break;
    case ObjectKind::kBottle:
      Prism(os, {0, 0, -0.015}, h[0], h[2] - 0.015, o.rgba, 0.12, phys);
      Cyl(os, {0, 0, h[2] - 0.015}, 0.008, 0.015, o.rgba, false);
      break;
    case ObjectKind::kBox:
    case ObjectKind::kBook:
      Box(os, "", {0, 0, 0}, h, o.rgba, true, phys + " mass=\"0.1\"");
      Box(os, "", {0, -h[1] - 0.0006, 0}, {h[0] * 0.7, 0.0005, h[2] * 0.5}, lighter, false);
      break;
  }
  Site(os, o.name + "_top", {0, 0, h[2]}, {h[0] * 0.8, h[1] * 0.8, 0.001});
  os << "    </body>\n";
}

void Gripper(std::ostream& os) {
  const auto& home = GripperGeometry::kHome;
  const double hand_z = home[2] + 0.07;  // palm centre above the grip site
  const double ht = GripperGeometry::kFingerHalfThickness;
  os << "    <body name=\"mocap\" mocap=\"true\" pos=\"" << V3(home[0], home[1], hand_z) << "\"/>\n";
  os << "    <body name=\"hand\" pos=\"" << V3(home[0], home[1], hand_z) << "\">\n";
  os << "      <freejoint name=\"hand\"/>\n";
  os << "      <geom type=\"box\" size=\"0.016 0.05 0.01\" rgba=\"0.3 0.3 0.35 1\" mass=\"0.5\"/>\n";
  os << "      <geom type=\"cylinder\" pos=\"0 0 0.03\" size=\"0.014 0.02\" rgba=\"0.8 0.8 0.82 1\"" << kVisual << "/>\n";
  os << "      <site name=\"grip\" pos=\"0 0 -0.07\" size=\"0.004\" rgba=\"1 1 0 0\" group=\"4\"/>\n";
  os << "      <camera name=\"eye_in_hand\" pos=\"0 -0.045 0.01\" xyaxes=\"1 0 0 0 0.94 0.34\" fovy=\"80\"/>\n";
  for (const char* side : {"l", "r"}) {
    const bool left = side[0] == 'l';
    os << "      <body name=\"finger_" << side << "\" pos=\"0 0 -0.01\">\n";
    os << "        <joint name=\"finger_" << side << "\" type=\"slide\" axis=\"0 " << (left ? "1" : "-1")
       << " 0\" range=\"0 " << F(GripperGeometry::kMaxOpening) << "\" damping=\"2\" armature=\"0.01\"/>\n";
    os << "        <geom type=\"box\" pos=\"0 " << F(left ? ht : -ht) << " -0.036\" size=\"0.011 " << F(ht)
       << " 0.036\" rgba=\"0.55 0.55 0.6 1\" mass=\"0.03\" friction=\"2 0.02 0.002\" "
       << "solref=\"0.005 1\"/>\n";
    os << "      </body>\n";
  }
  os << "    </body>\n";
}

}  // namespace

std::array<double, 3> ObjectHalfExtents(const ObjectSpec& o) {
  if (o.size[0] > 0) return o.size;
  switch (o.kind) {
    case ObjectKind::kBowl: return {0.03, 0.03, 0.02};
    case ObjectKind::kPlate: return {0.065, 0.065, 0.008};
    case ObjectKind::kBox: return {0.025, 0.02, 0.03};
    case ObjectKind::kCan: return {0.022, 0.022, 0.035};
    case ObjectKind::kMug: return {0.04, 0.026, 0.032};
    case ObjectKind::kBottle: return {0.02, 0.02, 0.07};
    case ObjectKind::kBook: return {0.05, 0.018, 0.013};
    case ObjectKind::kRamekin: return {0.025, 0.025, 0.015};
    case ObjectKind::kPot: return {0.024, 0.024, 0.04};
  }
  throw std::logic_error("unknown object kind");
}

std::string BuildMjcf(const TaskSpec& task, int render_size, const PhysicsOptions& physics) {
  std::ostringstream os;
  os << "<mujoco model=\"" << task.name << "\">\n"
     << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
     << "  " << physics.Mjcf() << "\n"
     << "  <size nconmax=\"150\" njmax=\"500\"/>\n"
     << "  <visual>\n"
     << "    <global offwidth=\"" << render_size << "\" offheight=\"" << render_size << "\"/>\n"
     << "    <quality shadowsize=\"0\" offsamples=\"0\"/>\n"
     << "    <headlight ambient=\"0.45 0.45 0.45\" diffuse=\"0.5 0.5 0.5\" specular=\"0.1 0.1 0.1\"/>\n"
     << "  </visual>\n"
     << "  <default>\n"
     << "    <geom solimp=\"0.95 0.99 0.001\" solref=\"0.01 1\"/>\n"
     << "  </default>\n"
     << "  <worldbody>\n"
     << "    <light directional=\"true\" castshadow=\"false\" pos=\"0 -0.5 1.5\" dir=\"0.2 0.4 -1\" diffuse=\"0.5 0.5 0.5\"/>\n"
     // The table top collides as a plane (cheaper than box-box contacts); the box is its look.
     << "    <geom name=\"floor\" type=\"box\" pos=\"0 0 -0.76\" size=\"1.5 1.5 0.01\" rgba=\"0.32 0.34 0.38 1\"" << kVisual << "/>\n"
     << "    <geom name=\"table_top\" type=\"plane\" pos=\"0 0 0\" size=\"0.5 0.4 0.01\" rgba=\"0 0 0 0\" group=\"3\" friction=\"0.8 0.01 0.001\"/>\n"
     << "    <geom name=\"table\" type=\"box\" pos=\"0 0 -0.02\" size=\"0.5 0.4 0.02\" rgba=\"0.78 0.72 0.62 1\"" << kVisual << "/>\n"
     << "    <camera name=\"agentview\" pos=\"0 -0.72 0.62\" xyaxes=\"1 0 0 0 0.62 0.78\" fovy=\"52\"/>\n";
  for (const auto& f : task.fixtures) Fixture(os, f);
  for (const auto& o : task.objects) Object(os, o);
  Gripper(os);
  os << "  </worldbody>\n";
  os << "  <contact>\n";
  for (const auto& f : task.fixtures) {
    if (f.kind == FixtureKind::kCabinet) {
      for (const char* w : {"_top_drawer", "_bottom_drawer"})
        os << "    <exclude body1=\"" << f.name << "\" body2=\"" << f.name << w << "\"/>\n";
      os << "    <exclude body1=\"" << f.name << "_top_drawer\" body2=\"" << f.name << "_bottom_drawer\"/>\n";
    }
    if (f.kind == FixtureKind::kStove)
      os << "    <exclude body1=\"" << f.name << "\" body2=\"" << f.name << "_switch\"/>\n";
  }
  os << "  </contact>\n"
     << "  <equality>\n"
     << "    <weld body1=\"mocap\" body2=\"hand\" solref=\"0.01 1\"/>\n"
     << "    <joint joint1=\"finger_r\" joint2=\"finger_l\" polycoef=\"0 1 0 0 0\" solref=\"0.005 1\"/>\n"
     << "  </equality>\n"
     << "  <actuator>\n"
     << "    <position name=\"gripper\" joint=\"finger_l\" kp=\"1000\" ctrlrange=\"0 "
     << F(GripperGeometry::kMaxOpening) << "\" forcerange=\"-25 25\"/>\n"
     << "  </actuator>\n"
     << "</mujoco>\n";
  return os.str();
}

}  // namespace evolve
