// Rendering through EGL gives images in which the scene's objects are visible.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"

namespace evolve {
namespace {

double Variance(const std::vector<uint8_t>& img) {
  double sum = 0, sq = 0;
  for (uint8_t v : img) {
    sum += v;
    sq += double(v) * v;
  }
  const double n = img.size();
  return sq / n - (sum / n) * (sum / n);
}

double MeanAbsDiff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d += std::abs(int(a[i]) - int(b[i]));
  return d / a.size();
}

TEST(SceneRenderer, BothCamerasShowAStructuredScene) {
  std::string error;
  auto env = SimEnv::Create(FindTask("goal", 0), &error, 128);
  ASSERT_NE(env, nullptr) << error;
  auto renderer = SceneRenderer::Create(env->model(), 128, &error);
  ASSERT_NE(renderer, nullptr) << error;
  for (const char* cam : {"agentview", "eye_in_hand"}) {
    std::vector<uint8_t> rgb;
    renderer->Render(env->data(), cam, &rgb);
    ASSERT_EQ(rgb.size(), 128u * 128 * 3);
    EXPECT_GT(Variance(rgb), 200.0) << cam << " frame is blank or uniform";
  }
}

TEST(SceneRenderer, MovingAnObjectChangesTheFrameWhereItWas) {
  std::string error;
  auto env = SimEnv::Create(FindTask("spatial", 2), &error, 64);
  auto renderer = SceneRenderer::Create(env->model(), 64, &error);
  ASSERT_NE(renderer, nullptr) << error;
  std::vector<uint8_t> with, without, again;
  renderer->Render(env->data(), "agentview", &with);
  renderer->Render(env->data(), "agentview", &again);
  EXPECT_EQ(with, again) << "rendering is deterministic";
  env->SetObjectPosition("bowl_target", {0, 0, -5});  // out of view, below the table
  renderer->Render(env->data(), "agentview", &without);
  EXPECT_GT(MeanAbsDiff(with, without), 0.2) << "the black bowl is visible in agentview";
}

// The context rasterises in the calling thread unless the user chose otherwise
// (egl_context.h); evolve_cli_test.sh checks that the pixels do not depend on it.
TEST(SceneRenderer, RendersInTheCallingThreadUnlessTheUserChoseOtherwise) {
  const char* before = std::getenv("LP_NUM_THREADS");
  const std::string chosen = before ? before : "";
  std::string error;
  auto env = SimEnv::Create(FindTask("object", 0), &error, 64);
  ASSERT_NE(env, nullptr) << error;
  auto renderer = SceneRenderer::Create(env->model(), 64, &error);
  ASSERT_NE(renderer, nullptr) << error;
  const char* after = std::getenv("LP_NUM_THREADS");
  ASSERT_NE(after, nullptr);
  // This process's context may have been made by an earlier test; the variable is set once.
  EXPECT_EQ(std::string(after), chosen.empty() ? "0" : chosen);
}

TEST(SceneRenderer, RejectsSizesBeyondTheOffscreenBuffer) {
  std::string error;
  auto env = SimEnv::Create(FindTask("goal", 0), &error, 64);
  EXPECT_EQ(SceneRenderer::Create(env->model(), 128, &error), nullptr);
  EXPECT_NE(error.find("offscreen buffer"), std::string::npos) << error;
  EXPECT_EQ(SceneRenderer::Create(env->model(), 4, &error), nullptr);
  EXPECT_NE(error.find("[8, 2048]"), std::string::npos) << error;
}

TEST(SceneRenderer, UnknownCameraIsAnError) {
  std::string error;
  auto env = SimEnv::Create(FindTask("goal", 0), &error, 32);
  auto renderer = SceneRenderer::Create(env->model(), 32, &error);
  ASSERT_NE(renderer, nullptr) << error;
  std::vector<uint8_t> rgb;
  EXPECT_THROW(renderer->Render(env->data(), "birdseye", &rgb), std::invalid_argument);
}

}  // namespace
}  // namespace evolve
