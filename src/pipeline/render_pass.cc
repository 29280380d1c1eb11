#include "render_pass.h"

#include <chrono>
#include <map>
#include <memory>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "coplanar/pipeline/encode_queue.h"
#include "coplanar/pipeline/layout.h"
#include "coplanar/video/video_reader.h"

namespace coplanar::internal {
namespace {

// Pass 2's queues (peak memory, issue 14): YUV frames decoded ahead of the
// drawing, and BGR frames waiting for the overlay's encoder (6 MB each at
// 1080p). Pass 2 is limited by the encoders, so short queues cost no
// speed (measured: 720p, 2 cores).
constexpr int kRenderPrefetchFrames = 2;
constexpr int kOverlayQueueFrames = 2;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

std::string PassTwoLine(VideoLayout layout, const LayoutPlan& plan) {
  std::string line = "pass 2: overlay.mp4";
  if (!plan.animation.empty()) line += " and animation.mp4";
  if (!plan.panel.empty()) {
    line += layout == VideoLayout::kSideBySide ? " with the animation beside"
                                               : " with the animation inset";
  }
  return line;
}

// The overlay.mp4 frame of the plan from the drawn input frame `bgr` (its
// buffer is taken when the frame is used as it is) and the animation of
// trajectory row `row`.
cv::Mat ComposeFrame(const LayoutPlan& plan, const AnimationRenderer* animation,
                     int row, cv::Mat* bgr) {
  cv::Mat out;
  if (plan.overlay == plan.input.size()) {
    if (bgr->size() == plan.input.size()) {
      out = *bgr;
      *bgr = cv::Mat();  // the queue owns that buffer now
    } else {
      out = (*bgr)(plan.input).clone();  // an odd size: even-cropped
    }
  } else {
    out.create(plan.overlay, CV_8UC3);
    (*bgr)(plan.input).copyTo(out(plan.input));
  }
  if (!plan.panel.empty() && animation) {
    cv::Mat panel = out(plan.panel);
    animation->RenderInto(row, &panel);
  }
  return out;
}

}  // namespace

void RenderPass(const RunOptions& options, const ExportResult& exported,
                const StageFn& stage, RunResult* result) {
  using Clock = std::chrono::steady_clock;
  RunSummary& summary = result->summary;
  const Tracks2D& tracks = result->tracks;
  const Trajectories3D& trajectories = result->solve.trajectories;
  auto t_render = Clock::now();
  VideoReaderOptions reader_options;
  reader_options.allow_truncated = options.track.allow_truncated;
  // Drawing and encoding are slower than decoding: a short queue keeps up
  // (each frame waiting is 3 MB of YUV at 1080p).
  reader_options.prefetch_frames = kRenderPrefetchFrames;
  VideoReader reader(options.video_path, reader_options);
  const double fps = reader.fps() > 0 ? reader.fps()
                     : tracks.fps > 0 ? tracks.fps
                                      : 30.0;
  OverlayRenderer renderer(tracks, &trajectories, &result->angles,
                           result->camera, result->markers, options.overlay);
  // yuv420p needs an even size: an odd video gets its last row/column
  // cropped in the overlay.
  const LayoutPlan plan =
      PlanLayout(options.layout, reader.width(), reader.height(),
                 options.animation, options.write_animation);
  if (!IsQuiet()) Info(PassTwoLine(options.layout, plan));
  // Each video encodes on its own thread while this one decodes and draws
  // the next frame (both cores busy; the same frames in the same order).
  EncodeQueue writer(
      std::make_unique<VideoWriter>(stage("overlay.mp4"), plan.overlay.width,
                                    plan.overlay.height, fps, options.video),
      kOverlayQueueFrames);
  std::unique_ptr<AnimationRenderer> animation;
  std::unique_ptr<EncodeQueue> animation_writer;
  std::map<int, int> traj_row;
  if (plan.has_animation()) {
    // The floor of the world frame, when one was found.
    const WorldFloor floor =
        exported.frame.valid
            ? WorldFloor::FromWorldFrame(exported.frame.world_from_camera,
                                         exported.frame.translation)
            : WorldFloor();
    animation = std::make_unique<AnimationRenderer>(
        trajectories, result->markers, plan.animation_options, floor);
    for (int i = 0; i < trajectories.num_frames(); ++i) {
      traj_row[trajectories.frame[i]] = i;
    }
  }
  if (!plan.animation.empty()) {
    // One encoder thread for the animation when the count is automatic:
    // x264's frame threads each hold frames (3 threads: 20 MB more at
    // 960x540), and the overlay's encoder and the decoder keep the cores
    // busy anyway.
    VideoWriterOptions animation_video = options.video;
    if (animation_video.threads == 0) animation_video.threads = 1;
    animation_writer =
        std::make_unique<EncodeQueue>(std::make_unique<VideoWriter>(
            stage("animation.mp4"), plan.animation.width, plan.animation.height,
            fps, animation_video));
  }
  Progress progress("render", tracks.num_frames());
  VideoFrame frame;
  long n = 0;
  while (reader.Read(&frame)) {
    renderer.Draw(frame.index, &frame.bgr);
    int row = -1;
    if (animation) {
      auto it = traj_row.find(frame.index);
      if (it != traj_row.end()) row = it->second;
    }
    writer.Push(ComposeFrame(plan, animation.get(), row, &frame.bgr));
    if (animation_writer) animation_writer->Push(animation->Render(row));
    progress.Update(++n);
  }
  writer.Close();
  if (animation_writer) animation_writer->Close();
  progress.Finish();
  if (n != tracks.num_frames()) {
    const std::string warn = "pass 2 decoded " + std::to_string(n) +
                             " frames, pass 1 " +
                             std::to_string(tracks.num_frames());
    Warn(warn);
    summary.warnings.push_back(warn);
  }
  summary.timings.push_back({"render", Seconds(t_render), n});
  summary.extra["layout"] = std::string(ToString(options.layout));
}

}  // namespace coplanar::internal
