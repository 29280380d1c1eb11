#include "coplanar/calib/calibrate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/video/video_reader.h"

namespace coplanar {
namespace fs = std::filesystem;

void CalibrateOptions::Check() const {
  if (board_cols < 3) {
    ThrowBadOption("CalibrateOptions.board_cols", board_cols,
                   "inner corners per row must be >= 3");
  }
  if (board_rows < 3) {
    ThrowBadOption("CalibrateOptions.board_rows", board_rows,
                   "inner corners per column must be >= 3");
  }
  if (!(square_m > 0 && std::isfinite(square_m))) {
    ThrowBadOption("CalibrateOptions.square_m", square_m, "must be > 0 metres");
  }
  if (detect_width < 160) {
    ThrowBadOption("CalibrateOptions.detect_width", detect_width,
                   "must be >= 160 pixels");
  }
  if (max_frames < 1) {
    ThrowBadOption("CalibrateOptions.max_frames", max_frames, "must be >= 1");
  }
  if (min_views < 3) {
    ThrowBadOption("CalibrateOptions.min_views", min_views, "must be >= 3");
  }
  if (max_views < min_views) {
    ThrowBadOption("CalibrateOptions.max_views", max_views,
                   "must be >= min_views");
  }
  if (!(outlier_factor > 1)) {
    ThrowBadOption("CalibrateOptions.outlier_factor", outlier_factor,
                   "must be > 1");
  }
  if (!(min_outlier_px >= 0)) {
    ThrowBadOption("CalibrateOptions.min_outlier_px", min_outlier_px,
                   "must be >= 0");
  }
}

void ParseBoardSize(const std::string& text, int* cols, int* rows) {
  int c = 0, r = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &c, &x, &r, &extra) != 3 ||
      (x != 'x' && x != 'X') || c < 3 || r < 3) {
    throw InputError("--board: '" + text +
                     "' is not COLSxROWS of inner corners, e.g. 9x6");
  }
  *cols = c;
  *rows = r;
}

namespace {

// A view's place in the space the choice spreads over: the board's centre
// and size in the image, and its tilt (how much its outline's opposite
// edges differ in length, the perspective a tilt adds).
Eigen::Matrix<double, 5, 1> Descriptor(const CalibrationView& v, int cols,
                                       int rows, int width, int height) {
  const auto& p = v.corners;
  const Eigen::Vector2d tl = p[0], tr = p[cols - 1], bl = p[(rows - 1) * cols],
                        br = p[rows * cols - 1];
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& q : p) centre += q;
  centre /= p.size();
  const double top = (tr - tl).norm(), bottom = (br - bl).norm();
  const double left = (bl - tl).norm(), right = (br - tr).norm();
  const double diag = std::hypot(width, height);
  Eigen::Matrix<double, 5, 1> d;
  d << centre.x() / width, centre.y() / height,
      0.5 * ((tr - tl).norm() + (bl - tl).norm()) / diag,
      (top - bottom) / (top + bottom), (left - right) / (left + right);
  // Tilt weighs as much as position: a fifth of the range maps to a
  // quarter of the image.
  d.tail<2>() *= 1.25;
  return d;
}

// Greedy max-min choice: start with the most tilted view, then repeatedly
// take the view farthest from every view taken.
std::vector<int> ChooseViews(const std::vector<Eigen::Matrix<double, 5, 1>>& d,
                             int count) {
  const int n = static_cast<int>(d.size());
  std::vector<int> chosen;
  if (n == 0) return chosen;
  int first = 0;
  for (int i = 1; i < n; ++i) {
    if (d[i].tail<2>().norm() > d[first].tail<2>().norm()) first = i;
  }
  chosen.push_back(first);
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(chosen.size()) < std::min(count, n)) {
    const int last = chosen.back();
    int best = -1;
    for (int i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], (d[i] - d[last]).norm());
      if (nearest[i] > 0 && (best < 0 || nearest[i] > nearest[best])) best = i;
    }
    if (best < 0) break;  // only duplicates left
    chosen.push_back(best);
    nearest[best] = 0;
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

bool IsImageFile(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(c));
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" ||
         e == ".tif" || e == ".tiff";
}

}  // namespace

std::string CalibrateResult::BriefReport() const {
  std::ostringstream s;
  s << "RMS reprojection error: " << rms_px << " px over " << views_used
    << " views (" << boards_found << " boards found in " << frames_examined
    << " frames examined)\n";
  s << "focal: " << camera.fx << " / " << camera.fy << " px, principal point "
    << camera.cx << ", " << camera.cy << " px, image " << camera.width << "x"
    << camera.height << "\n";
  s << "distortion k1 k2 p1 p2 k3:";
  for (double d : camera.distortion) s << " " << d;
  s << "\n";
  return s.str();
}

namespace {

// The board's inner corners in one image, refined to sub-pixel; false when
// the board is not found. Found on an image at most detect_width wide (the
// search's cost grows with the pixels; a board that fills a fraction of a
// 4K frame is still many pixels per square there), then refined at full
// resolution.
bool FindBoard(const cv::Mat& bgr, const CalibrateOptions& options,
               std::vector<Eigen::Vector2d>* found) {
  const cv::Size pattern(options.board_cols, options.board_rows);
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  const double scale =
      std::min(1.0, static_cast<double>(options.detect_width) / gray.cols);
  cv::Mat search = gray;
  if (scale < 1) {
    cv::resize(gray, search, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(search, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH |
                                     cv::CALIB_CB_NORMALIZE_IMAGE |
                                     cv::CALIB_CB_FAST_CHECK)) {
    return false;
  }
  for (cv::Point2f& c : corners) {
    c = (c + cv::Point2f(0.5f, 0.5f)) / static_cast<float>(scale) -
        cv::Point2f(0.5f, 0.5f);
  }
  // Sub-pixel refinement in a window of about a third of a square.
  double square_px = 1e9;
  for (int r = 0; r < pattern.height; ++r) {
    for (int c = 0; c + 1 < pattern.width; ++c) {
      const cv::Point2f d =
          corners[r * pattern.width + c + 1] - corners[r * pattern.width + c];
      square_px = std::min<double>(square_px, std::hypot(d.x, d.y));
    }
  }
  const int half = std::clamp(static_cast<int>(square_px / 3), 2, 11);
  cv::cornerSubPix(
      gray, corners, cv::Size(half, half), cv::Size(-1, -1),
      cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 40,
                       0.001));
  found->clear();
  for (const cv::Point2f& p : corners) found->emplace_back(p.x, p.y);
  return true;
}

// Every board in the input (a folder of images, or frames spread evenly
// over a video): result->views, frames_examined and the image size.
void CollectViews(const std::string& input, const CalibrateOptions& options,
                  CalibrateResult* result, int* width, int* height) {
  auto detect = [&](const cv::Mat& bgr, int index, const std::string& name) {
    if (*width == 0) {
      *width = bgr.cols;
      *height = bgr.rows;
    } else if (bgr.cols != *width || bgr.rows != *height) {
      ThrowInputError(input, name + " is " + std::to_string(bgr.cols) + "x" +
                                 std::to_string(bgr.rows) + ", the first " +
                                 std::to_string(*width) + "x" +
                                 std::to_string(*height));
    }
    ++result->frames_examined;
    CalibrationView v;
    if (!FindBoard(bgr, options, &v.corners)) return;
    v.frame = index;
    v.name = name;
    result->views.push_back(std::move(v));
  };
  if (fs::is_directory(input)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input)) {
      if (e.is_regular_file() && IsImageFile(e.path()))
        files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) ThrowInputError(input, "no image files in the folder");
    for (size_t i = 0; i < files.size(); ++i) {
      const cv::Mat img = cv::imread(files[i].string(), cv::IMREAD_COLOR);
      if (img.empty()) {
        ThrowInputError(files[i].string(), "cannot be read as an image");
      }
      detect(img, static_cast<int>(i), files[i].filename().string());
    }
    return;
  }
  VideoReader reader(input);
  const long count = reader.frame_count();
  // Frames spread evenly over the clip (every one for a short clip).
  const long step = count > options.max_frames
                        ? (count + options.max_frames - 1) / options.max_frames
                        : 1;
  VideoFrame frame;
  while (reader.Read(&frame)) {
    if (frame.index % step != 0) continue;
    detect(frame.bgr, frame.index, "frame " + std::to_string(frame.index));
  }
  if (result->frames_examined == 0) {
    ThrowInputError(input, "no frame could be decoded");
  }
}

// OpenCV's calibration on the views `use`: K, dist and each view's RMS
// reprojection error; returns the overall RMS, pixels.
double SolveViews(const std::vector<int>& use,
                  const std::vector<cv::Point3f>& board_points, int flags,
                  cv::Size size, CalibrateResult* result, cv::Mat* K,
                  cv::Mat* dist) {
  std::vector<std::vector<cv::Point3f>> object(use.size(), board_points);
  std::vector<std::vector<cv::Point2f>> image;
  for (int i : use) {
    std::vector<cv::Point2f> pts;
    for (const auto& p : result->views[i].corners) {
      pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
    image.push_back(std::move(pts));
  }
  std::vector<cv::Mat> rvecs, tvecs;
  *K = cv::Mat();
  *dist = cv::Mat();
  const double rms =
      cv::calibrateCamera(object, image, size, *K, *dist, rvecs, tvecs, flags);
  for (size_t k = 0; k < use.size(); ++k) {
    std::vector<cv::Point2f> projected;
    cv::projectPoints(board_points, rvecs[k], tvecs[k], *K, *dist, projected);
    double sum = 0;
    for (size_t j = 0; j < projected.size(); ++j) {
      const cv::Point2f d = projected[j] - image[k][j];
      sum += d.x * d.x + d.y * d.y;
    }
    result->views[use[k]].rms_px = std::sqrt(sum / projected.size());
  }
  return rms;
}

}  // namespace

CalibrateResult Calibrate(const std::string& input,
                          const CalibrateOptions& options) {
  options.Check();
  CalibrateResult result;
  result.input = input;
  int width = 0, height = 0;
  CollectViews(input, options, &result, &width, &height);
  result.boards_found = static_cast<int>(result.views.size());
  char board[64];
  std::snprintf(board, sizeof(board), "%dx%d", options.board_cols,
                options.board_rows);
  if (result.views.empty()) {
    ThrowInputError(input, std::string("no ") + board +
                               " chessboard found in " +
                               std::to_string(result.frames_examined) +
                               " frames (--board counts inner corners: a "
                               "board of 10x7 squares is 9x6)");
  }
  if (result.boards_found < options.min_views) {
    ThrowInputError(input, "the board was found in " +
                               std::to_string(result.boards_found) +
                               " frames; calibration needs at least " +
                               std::to_string(options.min_views) +
                               " views in different poses");
  }

  // Choose the views.
  std::vector<Eigen::Matrix<double, 5, 1>> desc;
  for (const CalibrationView& v : result.views) {
    desc.push_back(
        Descriptor(v, options.board_cols, options.board_rows, width, height));
  }
  std::vector<int> chosen = ChooseViews(desc, options.max_views);
  std::vector<cv::Point3f> board_points;
  for (int r = 0; r < options.board_rows; ++r) {
    for (int c = 0; c < options.board_cols; ++c) {
      board_points.emplace_back(static_cast<float>(c * options.square_m),
                                static_cast<float>(r * options.square_m), 0.f);
    }
  }
  int flags = 0;
  if (!options.estimate_k3) flags |= cv::CALIB_FIX_K3;
  if (!options.estimate_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  cv::Mat K, dist;
  const cv::Size size(width, height);
  double rms =
      SolveViews(chosen, board_points, flags, size, &result, &K, &dist);
  // Outliers (a blurred or mis-detected board): dropped once, then solved
  // again without them.
  std::vector<double> errors;
  for (int i : chosen) errors.push_back(result.views[i].rms_px);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2,
                   errors.end());
  const double limit =
      std::max(options.min_outlier_px,
               options.outlier_factor * errors[errors.size() / 2]);
  std::vector<int> kept;
  for (int i : chosen) {
    if (result.views[i].rms_px > limit) {
      result.views[i].dropped = true;
    } else {
      kept.push_back(i);
    }
  }
  if (static_cast<int>(kept.size()) < options.min_views) {
    ThrowInputError(input, std::to_string(kept.size()) +
                               " views left after dropping outliers (over " +
                               std::to_string(limit) +
                               " px); calibration needs at least " +
                               std::to_string(options.min_views));
  }
  if (kept.size() != chosen.size()) {
    rms = SolveViews(kept, board_points, flags, size, &result, &K, &dist);
  }
  for (int i : chosen) result.views[i].chosen = true;
  result.views_used = static_cast<int>(kept.size());
  result.rms_px = rms;

  Camera& cam = result.camera;
  cam.width = width;
  cam.height = height;
  cam.fx = K.at<double>(0, 0);
  cam.fy = K.at<double>(1, 1);
  cam.cx = K.at<double>(0, 2);
  cam.cy = K.at<double>(1, 2);
  dist = dist.reshape(1, 1);
  for (int i = 0; i < 5; ++i) {
    cam.distortion[i] = i < dist.cols ? dist.at<double>(0, i) : 0.0;
  }
  cam.Check(input);
  return result;
}

void WriteCalibration(const CalibrateResult& result,
                      const std::string& out_dir) {
  OutputDir out(out_dir, {result.input});
  result.camera.Save(out.Stage("camera.yml"));
  {
    std::ofstream txt(out.Stage("calibration.txt"));
    txt << result.BriefReport() << "\nview,frame,name,rms_px,status\n";
    for (size_t i = 0; i < result.views.size(); ++i) {
      const CalibrationView& v = result.views[i];
      txt << i << "," << v.frame << "," << v.name << "," << v.rms_px << ","
          << (v.dropped  ? "dropped"
              : v.chosen ? "used"
                         : "not chosen")
          << "\n";
    }
    if (!txt) ThrowInputError(out_dir, "cannot write calibration.txt");
  }
  // Coverage: where the boards were in the image.
  cv::Mat img(result.camera.height, result.camera.width, CV_8UC3,
              cv::Scalar(30, 30, 30));
  for (int pass = 0; pass < 2; ++pass) {  // used views on top
    for (const CalibrationView& v : result.views) {
      const bool used = v.chosen && !v.dropped;
      if ((pass == 1) != used) continue;
      const cv::Scalar colour = used        ? cv::Scalar(60, 200, 60)
                                : v.dropped ? cv::Scalar(40, 40, 220)
                                            : cv::Scalar(110, 110, 110);
      for (const auto& p : v.corners) {
        cv::circle(img,
                   cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())),
                   2, colour, -1, cv::LINE_AA);
      }
    }
  }
  if (!cv::imwrite(out.Stage("coverage.png"), img)) {
    ThrowInputError(out_dir, "cannot write coverage.png");
  }
  out.Commit();
}

}  // namespace coplanar
