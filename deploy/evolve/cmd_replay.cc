// evolve replay: a recorded demonstration as an MP4, both cameras side by side, the
// instruction written on it.
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "actor/sim/demo_dataset.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"

namespace evolve::cli {

int Replay(int argc, char** argv) {
  const std::string prog = "evolve replay";
  FlagParser flags(prog, "Write one demonstration of an HDF5 file as an MP4 video.");
  flags.Add("data", "", "demonstration file (HDF5)", true);
  flags.Add("demo", "0", "demonstration index in the file");
  flags.Add("out", "", "output MP4 file", true);
  flags.Add("scale", "3", "pixel upscaling of the frames, [1, 8]");
  flags.Add("fps", "20", "frames per second, [1, 60]");
  if (!flags.Parse(argc, argv)) return 0;
  const std::string out = flags.Get("out");
  CheckOutputPath(out, ".mp4", prog);
  const int scale = static_cast<int>(flags.GetInt("scale", 1, 8));
  const int fps = static_cast<int>(flags.GetInt("fps", 1, 60));
  std::string error;
  auto reader = DemoReader::Open(flags.Get("data"), &error);
  if (!reader) throw UsageError(prog + ": --data: " + error);
  if (reader->num_demos() == 0) throw UsageError(prog + ": --data: " + flags.Get("data") + " holds no demonstrations");
  const int index = static_cast<int>(flags.GetInt("demo", 0, reader->num_demos() - 1));
  const Demo demo = reader->Read(index);

  const int s = demo.image_size * scale, banner = 28;
  const cv::Size frame_size(2 * s, s + banner);
  const std::string partial = PartialPath(out);
  cv::VideoWriter video(partial, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, frame_size);
  if (!video.isOpened()) throw std::runtime_error("OpenCV could not open an MP4 writer for " + partial);
  const size_t plane = static_cast<size_t>(demo.image_size) * demo.image_size * 3;
  cv::Mat frame(frame_size, CV_8UC3);
  for (int t = 0; t < demo.num_samples(); ++t) {
    frame.setTo(cv::Scalar(30, 30, 30));
    const uint8_t* views[2] = {demo.agentview.data() + t * plane, demo.eye_in_hand.data() + t * plane};
    for (int v = 0; v < 2; ++v) {
      cv::Mat rgb(demo.image_size, demo.image_size, CV_8UC3, const_cast<uint8_t*>(views[v])), bgr, big;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      cv::resize(bgr, big, cv::Size(s, s), 0, 0, cv::INTER_NEAREST);
      big.copyTo(frame(cv::Rect(v * s, banner, s, s)));
    }
    const double font = std::min(0.5, 0.9 * 2 * s / (9.0 * std::max<size_t>(1, demo.instruction.size())));
    cv::putText(frame, demo.instruction, cv::Point(6, 19), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    const std::string tag = "t=" + std::to_string(t) + (demo.dones[t] ? "  success" : "");
    cv::putText(frame, tag, cv::Point(6, banner + 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
    video.write(frame);
  }
  video.release();
  MoveIntoPlace(partial, out);
  std::printf("wrote %s: demo %d of %s (%d frames, task '%s')\n", out.c_str(), index, flags.Get("data").c_str(),
              demo.num_samples(), demo.instruction.c_str());
  return 0;
}

}  // namespace evolve::cli
