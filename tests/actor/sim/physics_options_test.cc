// PhysicsOptions: the published scenes' solver element by default, settings read and named
// back, bad settings refused with what is accepted, and a changed setting reaching MuJoCo.
#include "actor/sim/physics_options.h"

#include <gtest/gtest.h>

#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

TEST(PhysicsOptions, TheDefaultsAreThePublishedScenesElement) {
  EXPECT_EQ(PhysicsOptions().Mjcf(),
            "<option timestep=\"0.005\" iterations=\"30\" tolerance=\"1e-6\" jacobian=\"sparse\" solver=\"Newton\"/>");
  EXPECT_EQ(PhysicsOptions().Name(), "default");
  EXPECT_EQ(PhysicsOptions().Substeps(), 10);
}

TEST(PhysicsOptions, SettingsAreReadNamedBackAndReachTheModel) {
  PhysicsOptions o;
  std::string error;
  ASSERT_TRUE(PhysicsOptions::Parse("iterations=10,solver=CG,timestep=0.01,cone=elliptic,tolerance=1e-4", &o, &error))
      << error;
  EXPECT_EQ(o.Name(), "timestep=0.01,iterations=10,tolerance=0.0001,solver=CG,cone=elliptic");
  PhysicsOptions back;
  ASSERT_TRUE(PhysicsOptions::Parse(o.Name(), &back, &error)) << error;
  EXPECT_EQ(back.Mjcf(), o.Mjcf());
  EXPECT_EQ(o.Substeps(), 5);
  auto env = SimEnv::Create(FindTask("object", 0), &error, 64, o);
  ASSERT_TRUE(env) << error;
  EXPECT_EQ(env->model()->opt.iterations, 10);
  EXPECT_EQ(env->model()->opt.solver, mjSOL_CG);
  EXPECT_EQ(env->model()->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_DOUBLE_EQ(env->model()->opt.timestep, 0.01);
  EXPECT_EQ(env->substeps(), 5);
  ASSERT_TRUE(PhysicsOptions::Parse("default", &o, &error));
  EXPECT_EQ(o.Name(), "default");
}

TEST(PhysicsOptions, BadSettingsAreRefusedWithWhatIsAccepted) {
  PhysicsOptions o;
  std::string error;
  EXPECT_FALSE(PhysicsOptions::Parse("iterations=0", &o, &error));
  EXPECT_NE(error.find("an integer in [1, 1000]"), std::string::npos) << error;
  EXPECT_FALSE(PhysicsOptions::Parse("solver=fast", &o, &error));
  EXPECT_NE(error.find("PGS, CG or Newton"), std::string::npos) << error;
  EXPECT_FALSE(PhysicsOptions::Parse("timestep=0.003", &o, &error));
  EXPECT_NE(error.find("divide 0.05"), std::string::npos) << error;
  EXPECT_FALSE(PhysicsOptions::Parse("iterations=10,warp=9", &o, &error));
  EXPECT_NE(error.find("'warp=9'"), std::string::npos) << error;
  EXPECT_NE(error.find("accepted: timestep"), std::string::npos) << error;
  EXPECT_FALSE(PhysicsOptions::Parse("iterations", &o, &error));
}

}  // namespace
}  // namespace evolve
