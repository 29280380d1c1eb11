#pragma once
// animation.mp4 (DESIGN.md "Files"): the recovered 3D legs re-animated from
// a new viewpoint. An orthographic virtual camera follows the legs (centred
// on each frame's points, smoothed) at one scale for the clip: azimuth 0° looks
// as the real camera did, 90° along the image's x axis (turned about the camera
// frame's vertical y axis); elevation tilts it to look down. Links are drawn
// per leg in the marker set's colours (dim where a point comes from the model),
// over a floor grid at the lowest ankle, with the trajectory of each ankle
// trailing behind.
#include <Eigen/Core>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coplanar/core/markers.h"
#include "coplanar/core/trajectories.h"

namespace coplanar {

struct AnimationOptions {
  int width = 640;              // pixels (even)
  int height = 480;             // pixels (even)
  double azimuth_deg = 60.0;    // about the vertical, from the real view
  double elevation_deg = 20.0;  // > 0 looks down, degrees
  int trail_frames = 30;        // ankle trail length, frames (0 = none)
  double margin = 0.08;         // empty border, fraction of the view
  void Check() const;           // throws InputError naming the bad field
};

class AnimationRenderer {
 public:
  // `trajectories` must outlive the renderer.
  AnimationRenderer(const Trajectories3D& trajectories,
                    const MarkerSet& markers,
                    const AnimationOptions& options = {});
  // BGR CV_8UC3 of the options' size; row = trajectory row.
  cv::Mat Render(int row) const;
  // Pixel of a camera-frame point in the animation view of `row`.
  Eigen::Vector2d Project(const Eigen::Vector3d& camera, int row) const;
  int num_frames() const { return trajectories_.num_frames(); }

 private:
  const Trajectories3D& trajectories_;
  MarkerSet markers_;
  AnimationOptions options_;
  Eigen::Matrix3d view_from_camera_;
  std::vector<Eigen::Vector3d> centres_;  // per row: the view's centre
  double pixels_per_unit_ = 1.0;
  double grid_step_ = 1.0;  // floor grid spacing, trajectory units
  double floor_y_ = 0.0;    // camera-frame y of the floor (largest ankle y)
  bool empty_ = true;
};

}  // namespace coplanar
