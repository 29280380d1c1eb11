#pragma once
// animation.mp4 (docs/reference.md "Files"): the recovered 3D legs re-animated
// from a new viewpoint, drawn to fill the frame. An orthographic virtual camera
// follows the walker (centred on the smoothed centre of each frame's
// points) at one scale for the clip, chosen so that the largest frame's
// legs fill the picture: azimuth 0° looks as the real camera did, 90° along
// the image's x axis (turned about the vertical); elevation tilts it to
// look down. Drawn: each leg's links in the marker set's colours (dim where
// a point comes from the model), the pelvis line between the top joints,
// the leg's fitted plane of the current window faintly, the ankles' trails,
// the knee flexion as numbers, and a floor grid with a scale bar in the
// trajectories' unit (metres, or thighs). The floor is the world frame's
// when given (WorldFrame), else the plane through the lowest ankle
// positions, perpendicular to the camera's vertical.
#include <Eigen/Core>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coplanar/core/markers.h"
#include "coplanar/core/trajectories.h"

namespace coplanar {

struct AnimationOptions {
  // 640x360: the stick figure, its knee numbers and its scale bar still
  // read, and `coplanar animate` of a 600-frame 720p walk takes 1.2 s of
  // CPU against 2.4 s at 960x540 (render + x264 veryfast, one thread; a 720p
  // transcode of the clip: 5.5 s), the second video's cost `run --layout
  // separate` (the default) pays.
  int width = 640;              // pixels (even)
  int height = 360;             // pixels (even)
  double azimuth_deg = 60.0;    // about the vertical, from the real view
  double elevation_deg = 20.0;  // > 0 looks down, degrees
  int trail_frames = 30;        // ankle trail length, frames (0 = none)
  double margin = 0.06;         // empty border, fraction of the view
  double follow_s = 0.5;        // the view's centre is smoothed over this, s
  // Floor from the ankles: only (1 - floor_quantile) of the ankle positions
  // lie below it (robust to a few outliers), 0.5..1 (1 = the lowest one).
  double floor_quantile = 0.98;
  bool draw_planes = true;  // each leg's window plane, faintly
  void Check() const;       // throws InputError naming the bad field
};

// The floor of a world frame (issue "gait outputs"): in the trajectories'
// camera frame, a point on the floor and the upward unit normal. Absent =
// estimated from the lowest ankles.
struct WorldFloor {
  Eigen::Vector3d origin = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d up = Eigen::Vector3d::Constant(NAN);
  bool valid() const { return origin.allFinite() && up.allFinite(); }
  // From a world frame (world = rotation * camera + translation, floor at
  // world y = 0, up along +y): its floor in camera terms.
  static WorldFloor FromWorldFrame(const Eigen::Matrix3d& world_from_camera,
                                   const Eigen::Vector3d& translation) {
    WorldFloor floor;
    floor.up = world_from_camera.row(1).transpose();
    floor.origin = -world_from_camera.transpose() * translation;
    return floor;
  }
};

// The scale bar drawn on each frame: a round length in the trajectories'
// unit and its length on screen.
struct ScaleBar {
  double length = 0;  // trajectory units (m or thighs)
  double pixels = 0;  // on screen
  std::string label;  // "0.5 m", "1 thigh"
};

class AnimationRenderer {
 public:
  // `trajectories` must outlive the renderer.
  AnimationRenderer(const Trajectories3D& trajectories,
                    const MarkerSet& markers,
                    const AnimationOptions& options = {},
                    const WorldFloor& floor = {});
  // BGR CV_8UC3 of the options' size; row = trajectory row.
  cv::Mat Render(int row) const;
  // The same picture drawn into `out`, a CV_8UC3 Mat of the options' size
  // (e.g. a panel of a larger frame: `--layout side-by-side|overlay`).
  void RenderInto(int row, cv::Mat* out) const;
  // Pixel of a camera-frame point in the animation view of `row`.
  Eigen::Vector2d Project(const Eigen::Vector3d& camera, int row) const;
  int num_frames() const { return trajectories_.num_frames(); }
  const ScaleBar& scale_bar() const { return scale_bar_; }
  // The upward unit normal of the floor, camera frame (WorldFloor's, else
  // the camera's -y).
  const Eigen::Vector3d& up() const { return up_; }

 private:
  struct DrawnLeg {  // one leg as drawn in a frame
    const LegMarkers* markers;
    std::vector<const JointTrajectory*> chain;  // top to bottom
    cv::Scalar colour, dim;                     // measured, from the model
    double depth;                               // along the view, for order
  };
  void FitPlanePatches();  // planes_, from the trajectories' windows
  void DrawOn(int row, cv::Mat* img) const;  // on the blank picture
  void DrawFloorGrid(cv::Mat* img, int row) const;
  std::vector<DrawnLeg> LegsFarToNear(int row) const;
  void DrawPlanes(cv::Mat* img, int row,
                  const std::vector<DrawnLeg>& legs) const;
  void DrawFigure(cv::Mat* img, int row, const std::vector<DrawnLeg>& legs,
                  int thick) const;
  void DrawLabels(cv::Mat* img, int row, const std::vector<DrawnLeg>& legs,
                  int thick) const;
  struct PlanePatch {  // a window's plane around its points
    Eigen::Vector3d centre, u, v;
    double u_lo, u_hi, v_lo, v_hi;
  };
  const Trajectories3D& trajectories_;
  MarkerSet markers_;
  AnimationOptions options_;
  Eigen::Matrix3d view_from_camera_;
  std::vector<Eigen::Vector3d> centres_;  // per row: the view's centre
  double pixels_per_unit_ = 1.0;
  Eigen::Vector3d up_ = Eigen::Vector3d(0, -1, 0);
  Eigen::Vector3d floor_point_ = Eigen::Vector3d::Zero();
  ScaleBar scale_bar_;
  std::map<std::pair<std::string, int>, PlanePatch> planes_;  // leg, window
  bool empty_ = true;
  // The empty frame, filled once: copying it is a memcpy, filling a 3-channel
  // Mat with a colour is several times slower (a tenth of `run`'s profile).
  cv::Mat blank_;
};

}  // namespace coplanar
