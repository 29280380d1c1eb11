// Drawing costs of pass 2 (issue "speed and scale"), per frame, to set
// beside BM_VideoWriterEncode720p (bench_video): the animation's frame at
// 1280x720 and the overlay drawn on a 720p frame.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "coplanar/core/camera.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/io/angles.h"
#include "coplanar/render/animation.h"
#include "coplanar/render/overlay.h"
#include "io/io_test_util.h"

namespace {

void BM_AnimationRender720p(benchmark::State& state) {
  const coplanar::Trajectories3D walk = coplanar::testing::MakeWalk(120);
  const coplanar::AnimationRenderer renderer(walk,
                                             coplanar::MarkerSet::Default());
  int row = 0;
  for (auto _ : state) {
    cv::Mat frame = renderer.Render(row);
    benchmark::DoNotOptimize(frame.data);
    row = (row + 1) % walk.num_frames();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AnimationRender720p)->Unit(benchmark::kMillisecond);

void BM_OverlayDraw720p(benchmark::State& state) {
  const coplanar::Trajectories3D walk = coplanar::testing::MakeWalk(120);
  const coplanar::Camera camera =
      coplanar::Camera::FromHorizontalFov(1280, 720, 60);
  coplanar::Tracks2D tracks;
  tracks.image_width = 1280;
  tracks.image_height = 720;
  tracks.fps = 30;
  tracks.frame = walk.frame;
  tracks.time_s = walk.time_s;
  for (const coplanar::JointTrajectory& j : walk.joints) {
    coplanar::MarkerTrack m;
    m.leg = j.leg;
    m.joint = j.joint;
    for (const Eigen::Vector3d& p : j.camera) {
      m.pixel.push_back(camera.PixelFromCamera(p));
      m.status.push_back(coplanar::MarkerStatus::kDetected);
    }
    tracks.markers.push_back(m);
  }
  const coplanar::AnglesResult angles = coplanar::ComputeAngles(walk);
  const coplanar::OverlayRenderer renderer(tracks, &walk, &angles, camera,
                                           coplanar::MarkerSet::Default());
  const cv::Mat background(720, 1280, CV_8UC3, cv::Scalar(90, 110, 120));
  cv::Mat frame;
  int row = 0;
  for (auto _ : state) {
    background.copyTo(frame);
    renderer.Draw(walk.frame[row], &frame);
    benchmark::DoNotOptimize(frame.data);
    row = (row + 1) % walk.num_frames();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OverlayDraw720p)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
