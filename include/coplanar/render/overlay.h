#pragma once
// The overlay of `coplanar run` (overlay.mp4): on each input frame, every
// marker's tracking status (filled disc = detected, ring = predicted,
// cross = lost, drawn where the 3D model puts it), the thigh and shank
// links coloured per leg, the solver window of each leg, the 3D solution
// reprojected into the image (small crosses), the knee flexion as text, and
// a small live plot of knee flexion over time in a corner.
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/angles.h"

namespace coplanar {

struct OverlayOptions {
  // Sizes scale with the image height; these are for 720 rows.
  double marker_radius_px = 7.0;  // drawn marker radius, pixels at 720p
  double line_width_px = 2.0;     // link line width, pixels at 720p
  double text_scale = 0.55;       // OpenCV Hershey font scale at 720p
  bool draw_links = true;
  bool draw_reprojection = true;  // the 3D solution projected back
  bool draw_text = true;          // frame, window, knee angle per leg
  bool draw_legend = true;
  bool draw_plot = true;           // live knee-flexion plot
  double plot_width_frac = 0.30;   // plot width as a fraction of the width
  double plot_height_frac = 0.22;  // plot height as a fraction of the height
  // Colour of the reprojected 3D points (BGR).
  cv::Scalar reprojection_bgr = cv::Scalar(255, 255, 255);
  void Check() const;  // throws InputError naming the bad field
};

// Holds the clip's data (not copied: the referenced objects must outlive
// it) and draws one frame at a time.
class OverlayRenderer {
 public:
  // `trajectories` and `angles` may be null (tracking only).
  OverlayRenderer(const Tracks2D& tracks, const Trajectories3D* trajectories,
                  const AnglesResult* angles, const Camera& camera,
                  const MarkerSet& markers, const OverlayOptions& options = {});

  // Draws the overlay of video frame `frame_index` onto `bgr` (CV_8UC3).
  // A frame the tracks do not know is left untouched (returns false).
  // Not thread-safe (the plot's layer is kept between calls); frames in
  // increasing order are cheapest.
  bool Draw(int frame_index, cv::Mat* bgr) const;

 private:
  struct Scale {
    double s;  // image height / 720
    int radius, line, font_thickness;
    double font;
  };
  Scale ScaleFor(const cv::Mat& bgr) const;
  cv::Scalar LegColour(const std::string& leg) const;
  void DrawLeg(const std::string& leg, int track_row, int traj_row,
               const Scale& sc, cv::Mat* bgr) const;
  void DrawText(int track_row, int traj_row, const Scale& sc,
                cv::Mat* bgr) const;
  void DrawLegend(const Scale& sc, cv::Mat* bgr) const;
  void DrawPlot(int traj_row, const Scale& sc, cv::Mat* bgr) const;
  // The plot's title, grid and curves up to traj_row in `plot_` (drawn
  // once, the curves extended frame by frame).
  void UpdatePlotLayer(int traj_row, const Scale& sc, const cv::Size& image,
                       const cv::Rect& box) const;
  cv::Point2d PlotPoint(const cv::Rect& area, double t, double deg) const;

  const Tracks2D& tracks_;
  const Trajectories3D* trajectories_;
  const AnglesResult* angles_;
  Camera camera_;
  MarkerSet markers_;
  OverlayOptions options_;
  std::map<int, int> track_row_of_frame_;
  std::map<int, int> traj_row_of_frame_;
  double plot_max_deg_ = 90.0;
  // The plot's drawing over a transparent background, premultiplied:
  // colour (CV_8UC3) and coverage (CV_8UC1) of its box, composited over
  // the shaded frame (Porter-Duff "over", what drawing on the frame
  // itself gives, to the rounding). Frames drawn in order extend its
  // curves by one segment, so a frame costs the same at the clip's end as
  // at its start (drawing every segment again grew with the clip's
  // length); an earlier frame redraws it.
  struct PlotLayer {
    cv::Size image;  // frame size it was drawn for
    cv::Rect box, area;
    cv::Mat colour, coverage;
    int drawn_to = -1;  // curves drawn up to this trajectory row
  };
  mutable PlotLayer plot_;
};

}  // namespace coplanar
