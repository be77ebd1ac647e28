#pragma once
/// @file
/// PhysicsOptions: the MuJoCo solver settings a scene is built with (its MJCF <option>), as
/// plain data. The defaults are the settings every published figure was made with; other
/// settings exist to measure speed against the experts' success (`evolve bench sim
/// --physics`, issue 15). Pure data and pure functions; thread-safe.

#include <string>

namespace evolve {

struct PhysicsOptions {
  double timestep = 0.005;          ///< seconds per physics step; 1 / (20 timestep) substeps per control step
  int iterations = 30;              ///< constraint solver iterations, [1, 1000]
  double tolerance = 1e-6;          ///< solver tolerance, [0, 1] (0: run every iteration)
  std::string solver = "Newton";    ///< PGS, CG or Newton
  std::string jacobian = "sparse";  ///< dense, sparse or auto
  std::string cone = "pyramidal";   ///< friction cone: pyramidal or elliptic
  int noslip_iterations = 0;        ///< noslip solver iterations after the main one, [0, 1000]
  std::string integrator = "Euler"; ///< Euler or RK4

  /// Reads "key=value,key=value" over the defaults ("" and "default": the defaults).
  /// Returns false with `error` naming the item, the key and what it accepts.
  static bool Parse(const std::string& text, PhysicsOptions* out, std::string* error);
  /// The MJCF <option .../> element; the defaults give the element every published scene had.
  std::string Mjcf() const;
  /// What differs from the defaults, as Parse reads it ("default" when nothing does).
  std::string Name() const;
  /// Physics steps per 50 ms control step.
  int Substeps() const;
};

}  // namespace evolve
