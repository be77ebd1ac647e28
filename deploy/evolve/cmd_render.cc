// evolve render: one frame of a task's scene, from a camera, to a PNG.
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "actor/sim/init_states.h"
#include "actor/sim/scene_renderer.h"
#include "actor/sim/sim_env.h"
#include "actor/sim/suites.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"

namespace evolve::cli {

int Render(int argc, char** argv) {
  const std::string prog = "evolve render";
  FlagParser flags(prog, "Render a task's scene at an evaluation init state to a PNG.");
  flags.Add("suite", "", "suite: spatial, object, goal, long", true);
  flags.Add("task", "", "task index in the suite, [0, 10)", true);
  flags.Add("init", "0", "evaluation init state, [0, 50)");
  flags.Add("camera", "agentview", "camera: agentview or eye_in_hand");
  flags.Add("size", "128", "image size in pixels (square), [8, 2048]");
  flags.Add("out", "", "output PNG file", true);
  if (!flags.Parse(argc, argv)) return 0;
  const SuiteSpec& suite = SuiteFlag(flags, prog);
  const int task = static_cast<int>(flags.GetInt("task", 0, static_cast<long long>(suite.tasks.size()) - 1));
  const int init = static_cast<int>(flags.GetInt("init", 0, kEvalInitStates - 1));
  const int size = static_cast<int>(flags.GetInt("size", 8, 2048));
  const std::string camera = flags.Get("camera");
  if (camera != "agentview" && camera != "eye_in_hand") {
    throw UsageError(prog + ": --camera must be agentview or eye_in_hand, got '" + camera + "'");
  }
  const std::string out = flags.Get("out");
  CheckOutputPath(out, ".png", prog);

  std::string error;
  auto env = SimEnv::Create(suite.tasks[task], &error, size);
  if (!env) throw std::runtime_error(error);
  env->Reset(InitSeed(SeedUse::kEval, init));
  auto renderer = SceneRenderer::Create(env->model(), size, &error);
  if (!renderer) throw std::runtime_error(error);
  std::vector<uint8_t> rgb;
  renderer->Render(env->data(), camera, &rgb);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(size, size, CV_8UC3, rgb.data()), bgr, cv::COLOR_RGB2BGR);
  const std::string partial = PartialPath(out);
  if (!cv::imwrite(partial, bgr)) throw std::runtime_error("could not write " + partial);
  MoveIntoPlace(partial, out);
  std::printf("wrote %s (%s, task %d '%s', init %d, %s, %dx%d)\n", out.c_str(), suite.name.c_str(), task,
              suite.tasks[task].instruction.c_str(), init, camera.c_str(), size, size);
  return 0;
}

}  // namespace evolve::cli
