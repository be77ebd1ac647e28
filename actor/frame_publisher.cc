#include "actor/frame_publisher.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "evolve/frame_t.hpp"
#include "lcmtypes/heartbeat_publisher.h"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"

namespace evolve {
namespace {
constexpr size_t kMaxJpegBytes = 60000;
}  // namespace

FramePublisher::FramePublisher(lcm::LCM* lcm, std::string run_id, std::string sender, double hz)
    : lcm_(lcm),
      run_id_(std::move(run_id)),
      sender_(std::move(sender)),
      channel_(RunChannel(run_id_, "FRAME")),
      period_s_(hz > 0 ? 1.0 / hz : -1.0) {}

void FramePublisher::Maybe(const std::string& suite, int task, int64_t job_id, int step, const uint8_t* rgb, int size,
                           double progress) {
  if (period_s_ <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (last_ != std::chrono::steady_clock::time_point{} && std::chrono::duration<double>(now - last_).count() < period_s_)
    return;
  last_ = now;
  cv::Mat in(size, size, CV_8UC3, const_cast<uint8_t*>(rgb)), bgr;
  cv::cvtColor(in, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> jpeg;
  if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85}) || jpeg.size() > kMaxJpegBytes) {
    ++oversized_;
    return;
  }
  frame_t f{};
  f.utime = NowMicros();
  f.run_id = run_id_;
  f.sender = sender_;
  f.suite = suite;
  f.task = task;
  f.job_id = job_id;
  f.step = step;
  f.progress = static_cast<float>(progress);
  f.camera = "agentview";
  f.width = f.height = size;
  f.format = "jpeg";
  f.size = static_cast<int32_t>(jpeg.size());
  f.data.assign(jpeg.begin(), jpeg.end());
  PublishSigned(lcm_, channel_, f);
  ++published_;
}

}  // namespace evolve
