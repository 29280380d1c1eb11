#include "coplanar/calib/calibrate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "coplanar/core/error.h"
#include "coplanar/video/video_writer.h"
#include "pipeline/pipeline_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {

// Named tolerances of the "Must show".
constexpr double kFocalRelTol = 0.01;  // 1 % of the focal length
constexpr double kK1Tol = 0.02;

// The lens the clip is rendered with.
Camera TrueCamera() {
  Camera c = Camera::FromFocal(1280, 720, 1050);
  c.cx = 652;
  c.cy = 354;
  c.distortion = {-0.22, 0.07, 0, 0, 0};
  return c;
}

constexpr int kCols = 9, kRows = 6;  // inner corners (10 x 7 squares)
constexpr double kSquare = 0.04;     // metres

// Renders the board at pose (R, t: a board point b maps to R b + t in the
// camera frame) by tracing each pixel's ray (undistorted through the
// camera) to the board plane: the distortion is exact, not approximated by
// a warp. White margin of one square around the 10 x 7 squares; grey noisy
// background (sd 2 grey levels); a slight lens blur smooths the edges.
cv::Mat RenderBoard(const Camera& camera,
                    const std::vector<Eigen::Vector2d>& rays,
                    const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                    std::mt19937* rng) {
  cv::Mat grey(camera.height, camera.width, CV_8UC1);
  const Eigen::Vector3d n = R.col(2);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector2d& r2 =
          rays[static_cast<size_t>(y) * camera.width + x];
      const Eigen::Vector3d ray(r2.x(), r2.y(), 1);
      const double depth = n.dot(t) / n.dot(ray);
      int v = 110;  // background
      if (depth > 0) {
        const Eigen::Vector3d b = R.transpose() * (depth * ray - t);
        // In squares; the pattern's first inner corner is at (1, 1).
        const double u = b.x() / kSquare + 1, w = b.y() / kSquare + 1;
        if (u >= -1 && u < kCols + 2 && w >= -1 && w < kRows + 2) {
          v = 235;  // margin
          if (u >= 0 && u < kCols + 1 && w >= 0 && w < kRows + 1) {
            v = (static_cast<int>(std::floor(u)) +
                 static_cast<int>(std::floor(w))) %
                        2
                    ? 235
                    : 25;
          }
        }
      }
      grey.at<unsigned char>(y, x) = static_cast<unsigned char>(v);
    }
  }
  cv::GaussianBlur(grey, grey, cv::Size(0, 0), 0.7);
  cv::Mat noise(grey.size(), CV_16SC1);
  cv::RNG noise_rng((*rng)());  // seeded: the same clip every run
  noise_rng.fill(noise, cv::RNG::NORMAL, 0, 2.0);
  cv::Mat noisy;
  grey.convertTo(noisy, CV_16SC1);
  noisy += noise;
  noisy.convertTo(grey, CV_8UC1);
  cv::Mat img;
  cv::cvtColor(grey, img, cv::COLOR_GRAY2BGR);
  return img;
}

// Normalised rays of the pixel centres.
std::vector<Eigen::Vector2d> Rays(const Camera& camera) {
  std::vector<Eigen::Vector2d> pixels;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) pixels.emplace_back(x, y);
  }
  return camera.NormalisedFromPixel(pixels);
}

// A chessboard clip: the board moved over the image and tilted, one pose
// per frame along a smooth path (as someone waving it would), a few empty
// frames first.
const std::string& ChessboardClip() {
  static const std::string path = [] {
    const std::string p = testing::ClipRoot() / "chessboard.mp4";
    const Camera camera = TrueCamera();
    const std::vector<Eigen::Vector2d> rays = Rays(camera);
    std::mt19937 rng(7);
    VideoWriterOptions vo;
    vo.crf = 12;
    vo.preset = "ultrafast";
    VideoWriter writer(p, camera.width, camera.height, 30, vo);
    const int frames = 48;
    const cv::Mat empty(camera.height, camera.width, CV_8UC3,
                        cv::Scalar(110, 110, 110));
    for (int k = 0; k < 3; ++k) writer.Write(empty);
    for (int k = 0; k < frames; ++k) {
      const double s = static_cast<double>(k) / frames;
      // Tilts up to 40 deg about both axes; positions over the image.
      const double ax = 0.70 * std::sin(2 * M_PI * 2 * s);
      const double ay = 0.70 * std::cos(2 * M_PI * 3 * s + 0.4);
      const double az = 0.25 * std::sin(2 * M_PI * s);
      const Eigen::Matrix3d R =
          (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
      const double depth = 0.75 + 0.2 * std::sin(2 * M_PI * 1.5 * s);
      const Eigen::Vector3d centre_board(kCols / 2.0 * kSquare,
                                         kRows / 2.0 * kSquare, 0);
      const Eigen::Vector3d centre(
          0.30 * std::cos(2 * M_PI * s) * depth,
          0.17 * std::sin(2 * M_PI * 2 * s + 1) * depth, depth);
      const Eigen::Vector3d t = centre - R * centre_board;
      writer.Write(RenderBoard(camera, rays, R, t, &rng));
    }
    writer.Close();
    return p;
  }();
  return path;
}

TEST(Calibrate, RecoversTheLensOfARenderedChessboardClip) {
  CalibrateOptions o;
  o.board_cols = kCols;
  o.board_rows = kRows;
  o.square_m = kSquare;
  o.max_views = 20;
  const CalibrateResult r = Calibrate(ChessboardClip(), o);
  const Camera truth = TrueCamera();
  std::printf("%s", r.BriefReport().c_str());
  EXPECT_EQ(r.frames_examined, 51);
  EXPECT_GE(r.boards_found, 40);  // boards fully in view
  EXPECT_LE(r.views_used, 20);    // a choice, not every frame
  EXPECT_GE(r.views_used, o.min_views);
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_NEAR(r.camera.fx, truth.fx, kFocalRelTol * truth.fx);
  EXPECT_NEAR(r.camera.fy, truth.fy, kFocalRelTol * truth.fy);
  EXPECT_NEAR(r.camera.cx, truth.cx, 8.0);
  EXPECT_NEAR(r.camera.cy, truth.cy, 8.0);
  EXPECT_NEAR(r.camera.distortion[0], truth.distortion[0], kK1Tol);
  EXPECT_NEAR(r.camera.distortion[1], truth.distortion[1], 0.05);
  EXPECT_EQ(r.camera.width, 1280);
}

TEST(Calibrate, CommandWritesACameraFileThatRunReads) {
  testing::TempDir tmp("calib");
  const std::string out = tmp / "cal";
  const testing::CommandResult c =
      testing::RunCoplanar("calibrate " + ChessboardClip() +
                           " --board 9x6 --square 0.04 --out " + out);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find("RMS reprojection error"), std::string::npos);
  const Camera cam = Camera::Load(out + "/camera.yml");
  EXPECT_NEAR(cam.fx, TrueCamera().fx, kFocalRelTol * TrueCamera().fx);
  EXPECT_TRUE(std::filesystem::exists(out + "/calibration.txt"));
  EXPECT_TRUE(std::filesystem::exists(out + "/coverage.png"));
  // The same size as the walker clips: `coplanar run` takes it.
  const testing::Clip& walk =
      testing::MakeClip("calib-walk", testing::DefaultScenario(0.0, 20));
  const testing::CommandResult run = testing::RunCoplanar(
      "run " + walk.video() + " --camera " + out + "/camera.yml --markers " +
      walk.markers() + " --out " + (tmp / "run") +
      " --no-overlay --no-report --quiet");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(std::filesystem::exists(tmp / "run/trajectories.csv"));
}

TEST(Calibrate, NoBoardIsExitTwoNamingTheInput) {
  testing::TempDir tmp("calib");
  const testing::Clip& walk =
      testing::MakeClip("calib-walk", testing::DefaultScenario(0.0, 20));
  const testing::CommandResult c =
      testing::RunCoplanar("calibrate " + walk.video() +
                           " --board 9x6 --square 0.04 --out " + (tmp / "cal"));
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_NE(c.output.find(walk.video()), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("no 9x6 chessboard"), std::string::npos);
  EXPECT_EQ(c.output.find('\n'), c.output.size() - 1) << "one line";
  EXPECT_FALSE(std::filesystem::exists(tmp / "cal/camera.yml"));
}

TEST(Calibrate, TooFewViewsInAnImageFolderIsExitTwo) {
  testing::TempDir tmp("calib");
  const Camera camera = TrueCamera();
  const std::vector<Eigen::Vector2d> rays = Rays(camera);
  std::mt19937 rng(3);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d t(-0.18, -0.12, 0.8);
    cv::imwrite(tmp / ("view" + std::to_string(k) + ".png"),
                RenderBoard(camera, rays, R, t, &rng));
  }
  const testing::CommandResult c =
      testing::RunCoplanar("calibrate " + tmp.str() +
                           " --board 9x6 --square 0.04 --out " + (tmp / "cal"));
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_NE(c.output.find("found in 3 frames"), std::string::npos) << c.output;
}

TEST(Calibrate, BadBoardTextIsNamed) {
  int cols = 0, rows = 0;
  EXPECT_THROW(ParseBoardSize("9by6", &cols, &rows), InputError);
  EXPECT_THROW(ParseBoardSize("2x6", &cols, &rows), InputError);
  ParseBoardSize("9x6", &cols, &rows);
  EXPECT_EQ(cols, 9);
  EXPECT_EQ(rows, 6);
}

}  // namespace
}  // namespace coplanar
