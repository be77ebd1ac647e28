#include "actor/sim/physics_options.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace evolve {
namespace {

bool OneOf(const std::string& v, const std::vector<std::string>& accepted) {
  for (const auto& a : accepted)
    if (v == a) return true;
  return false;
}

// Numbers as MJCF and Parse read them back to the same double.
std::string Text(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

bool PhysicsOptions::Parse(const std::string& text, PhysicsOptions* out, std::string* error) {
  PhysicsOptions o;
  if (text.empty() || text == "default") {
    *out = o;
    return true;
  }
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
    auto fail = [&](const std::string& accepted) {
      *error = "physics option '" + item + "' in '" + text + "': " + key + " takes " + accepted;
      return false;
    };
    auto number = [&](double lo, double hi, double* v) {
      char* end = nullptr;
      *v = std::strtod(value.c_str(), &end);
      return !value.empty() && *end == '\0' && *v >= lo && *v <= hi;
    };
    double v = 0;
    if (key == "timestep") {
      if (!number(1e-4, 0.05, &v)) return fail("seconds in [0.0001, 0.05] that divide 0.05");
      const double substeps = 1.0 / (20.0 * v);
      if (std::abs(substeps - std::lround(substeps)) > 1e-9) return fail("seconds in [0.0001, 0.05] that divide 0.05");
      o.timestep = v;
    } else if (key == "iterations") {
      if (!number(1, 1000, &v) || v != std::floor(v)) return fail("an integer in [1, 1000]");
      o.iterations = static_cast<int>(v);
    } else if (key == "tolerance") {
      if (!number(0, 1, &v)) return fail("a number in [0, 1]");
      o.tolerance = v;
    } else if (key == "noslip_iterations") {
      if (!number(0, 1000, &v) || v != std::floor(v)) return fail("an integer in [0, 1000]");
      o.noslip_iterations = static_cast<int>(v);
    } else if (key == "solver") {
      if (!OneOf(value, {"PGS", "CG", "Newton"})) return fail("PGS, CG or Newton");
      o.solver = value;
    } else if (key == "jacobian") {
      if (!OneOf(value, {"dense", "sparse", "auto"})) return fail("dense, sparse or auto");
      o.jacobian = value;
    } else if (key == "cone") {
      if (!OneOf(value, {"pyramidal", "elliptic"})) return fail("pyramidal or elliptic");
      o.cone = value;
    } else if (key == "integrator") {
      if (!OneOf(value, {"Euler", "RK4"})) return fail("Euler or RK4");
      o.integrator = value;
    } else {
      *error = "physics option '" + item + "' in '" + text +
               "': unknown key (accepted: timestep, iterations, tolerance, solver, jacobian, cone, noslip_iterations, "
               "integrator)";
      return false;
    }
  }
  *out = o;
  return true;
}

std::string PhysicsOptions::Mjcf() const {
  const PhysicsOptions d;
  std::ostringstream os;
  // The published scenes' element, attribute for attribute; the rest only where changed.
  os << "<option timestep=\"" << (timestep == d.timestep ? "0.005" : Text(timestep)) << "\" iterations=\""
     << iterations << "\" tolerance=\"" << (tolerance == d.tolerance ? "1e-6" : Text(tolerance)) << "\" jacobian=\""
     << jacobian << "\" solver=\"" << solver << "\"";
  if (cone != d.cone) os << " cone=\"" << cone << "\"";
  if (noslip_iterations != d.noslip_iterations) os << " noslip_iterations=\"" << noslip_iterations << "\"";
  if (integrator != d.integrator) os << " integrator=\"" << integrator << "\"";
  os << "/>";
  return os.str();
}

std::string PhysicsOptions::Name() const {
  const PhysicsOptions d;
  std::vector<std::string> parts;
  if (timestep != d.timestep) parts.push_back("timestep=" + Text(timestep));
  if (iterations != d.iterations) parts.push_back("iterations=" + std::to_string(iterations));
  if (tolerance != d.tolerance) parts.push_back("tolerance=" + Text(tolerance));
  if (solver != d.solver) parts.push_back("solver=" + solver);
  if (jacobian != d.jacobian) parts.push_back("jacobian=" + jacobian);
  if (cone != d.cone) parts.push_back("cone=" + cone);
  if (noslip_iterations != d.noslip_iterations) parts.push_back("noslip_iterations=" + std::to_string(noslip_iterations));
  if (integrator != d.integrator) parts.push_back("integrator=" + integrator);
  if (parts.empty()) return "default";
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ",") + p;
  return out;
}

int PhysicsOptions::Substeps() const { return static_cast<int>(std::lround(1.0 / (20.0 * timestep))); }

}  // namespace evolve
