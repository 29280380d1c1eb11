#pragma once
// `coplanar calibrate`: camera intrinsics from a chessboard filmed or
// photographed in several poses (OpenCV's method, as Pose2Sim and Kinovea
// users know it). Detection (findChessboardCorners + cornerSubPix) on a
// subsample of the frames; a greedy choice of views that differ most in
// where the board is in the image, how large it is and how it is tilted
// (not every frame: neighbouring video frames add nothing but time);
// calibrateCamera; per-view reprojection error, views beyond
// outlier_factor x the median dropped and the camera solved again.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"

namespace coplanar {

struct CalibrateOptions {
  int board_cols = 0;           // inner corners along a row of the board (> 2)
  int board_rows = 0;           // inner corners along a column (> 2)
  double square_m = 0.0;        // side of one square, metres (> 0)
  int max_frames = 240;         // video: frames examined at most, spread evenly
  int detect_width = 960;       // boards are searched for at most this wide, px
                                // (then refined at full resolution)
  int max_views = 30;           // views given to calibrateCamera at most
  int min_views = 6;            // fewer usable views is an error
  double outlier_factor = 3.0;  // drop views whose RMS px > this x median
  double min_outlier_px = 0.5;  // ... and > this many pixels
  // k3 is estimated only when asked: without strongly wide-angle views it
  // trades with k1/k2 and extrapolates badly at the image corners.
  bool estimate_k3 = false;
  bool estimate_tangential = true;  // p1, p2
  void Check() const;               // throws InputError naming the bad field
};

// One detected board.
struct CalibrationView {
  int frame = -1;    // frame index (video) or file order (images)
  std::string name;  // file name for an image folder
  std::vector<Eigen::Vector2d> corners;  // pixels, row by row
  double rms_px = NAN;                   // reprojection error after calibration
  bool chosen = false;                   // picked for calibrateCamera
  bool dropped = false;                  // chosen, then dropped as an outlier
};

struct CalibrateResult {
  std::string input;  // the video or image folder
  Camera camera;
  double rms_px = NAN;  // RMS reprojection error over the views used
  int frames_examined = 0;
  int boards_found = 0;
  int views_used = 0;
  std::vector<CalibrationView> views;  // every detected board
  std::string BriefReport() const;     // a few lines for people
};

// `input`: a video file, or a folder of images (png, jpg, jpeg, bmp, tif).
// Throws InputError naming `input` when nothing can be read, no board is
// found, or fewer than min_views remain.
CalibrateResult Calibrate(const std::string& input,
                          const CalibrateOptions& options);

// Writes out_dir/camera.yml (the FileStorage format `coplanar run
// --camera` reads), out_dir/calibration.txt (BriefReport and the per-view
// errors) and out_dir/coverage.png (every view's corners on the image:
// green used, red dropped, grey not chosen); all-or-nothing.
void WriteCalibration(const CalibrateResult& result,
                      const std::string& out_dir);

// "9x6" -> 9, 6. Throws InputError naming --board.
void ParseBoardSize(const std::string& text, int* cols, int* rows);

}  // namespace coplanar
