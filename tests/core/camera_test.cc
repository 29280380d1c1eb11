#include "coplanar/core/camera.h"

#include <gtest/gtest.h>

#include "coplanar/core/error.h"
#include "test_util.h"

namespace coplanar {
namespace {

TEST(Camera, SaveLoadRoundTripKeepsAllFields) {
  testing::TempDir dir("camera");
  Camera camera = Camera::FromFocal(1920, 1080, 1400);
  camera.distortion = {-0.12, 0.03, 0.001, -0.002, 0.0};
  camera.Save(dir / "cam.yml");
  Camera loaded = Camera::Load(dir / "cam.yml");
  EXPECT_DOUBLE_EQ(loaded.fx, 1400);
  EXPECT_DOUBLE_EQ(loaded.cy, 540);
  EXPECT_EQ(loaded.width, 1920);
  EXPECT_DOUBLE_EQ(loaded.distortion[0], -0.12);
  EXPECT_DOUBLE_EQ(loaded.distortion[3], -0.002);
}

TEST(Camera, LoadAcceptsCapitalisedOpenCvTutorialNames) {
  testing::TempDir dir("camera");
  testing::WriteText(dir / "cam.yml",
                     "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                     "Camera_Matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
                     "   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., "
                     "0., 1. ]\nDistortion_Coefficients: !!opencv-matrix\n"
                     "   rows: 5\n   cols: 1\n   dt: d\n"
                     "   data: [ 0.1, 0., 0., 0., 0. ]\n");
  Camera camera = Camera::Load(dir / "cam.yml");
  EXPECT_DOUBLE_EQ(camera.fx, 500);
  EXPECT_DOUBLE_EQ(camera.distortion[0], 0.1);
}

TEST(Camera, LoadRejectsMissingMatrixAndBadFocalNamingTheFile) {
  testing::TempDir dir("camera");
  testing::WriteText(dir / "none.yml", "%YAML:1.0\n---\nimage_width: 640\n");
  try {
    Camera::Load(dir / "none.yml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("none.yml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("camera_matrix"), std::string::npos);
  }
  Camera bad;
  bad.fx = 0;
  bad.Save(dir / "zero.yml");
  EXPECT_THROW(Camera::Load(dir / "zero.yml"), InputError);
  EXPECT_THROW(Camera::Load(dir / "absent.yml"), InputError);
}

TEST(Camera, UndistortInvertsDistortion) {
  Camera camera = Camera::FromFocal(1920, 1080, 1200);
  camera.distortion = {-0.12, 0.02, 0.0005, -0.0003, 0.0};
  for (double x : {-0.7, -0.2, 0.0, 0.4, 0.75}) {
    for (double y : {-0.4, 0.0, 0.35}) {
      Eigen::Vector2d pixel = camera.PixelFromNormalised({x, y});
      Eigen::Vector2d back = camera.NormalisedFromPixel(pixel);
      EXPECT_NEAR(back.x(), x, 1e-9);
      EXPECT_NEAR(back.y(), y, 1e-9);
    }
  }
}

// A camera file as OpenCV's calibration sample writes it, with `extra` lines
// and the given distortion vector.
std::string CameraYaml(const std::string& extra, const std::string& dist,
                       int count) {
  return "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\n" + extra +
         "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
         "   data: [ 900., 0., 640., 0., 900., 360., 0., 0., 1. ]\n"
         "distortion_coefficients: !!opencv-matrix\n   rows: " +
         std::to_string(count) + "\n   cols: 1\n   dt: d\n   data: [ " + dist +
         " ]\n";
}

// The one-line message of loading `path`, or "" when it loads.
std::string LoadError(const std::string& path) {
  try {
    Camera::Load(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Camera, RationalModelWithNonZeroK4IsRefusedNamingTheKey) {
  testing::TempDir dir("camera");
  testing::WriteText(
      dir / "rational.yml",
      CameraYaml("", "-0.2, 0.05, 0., 0., 0.01, 0.3, 0.02, 0.", 8));
  std::string error = LoadError(dir / "rational.yml");
  ASSERT_FALSE(error.empty()) << "8 coefficients were read as 5";
  EXPECT_NE(error.find("rational.yml"), std::string::npos) << error;
  EXPECT_NE(error.find("'distortion_coefficients'"), std::string::npos);
  EXPECT_NE(error.find("k4"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << "one line: " << error;
}

TEST(Camera, RationalFileWithZeroExtraTermsLoadsAndRoundTrips) {
  // calibrateCamera with CALIB_RATIONAL_MODEL off but an 8-vector output
  // (k4..k6 = 0) is the 5-coefficient model: it must load and project back.
  testing::TempDir dir("camera");
  testing::WriteText(
      dir / "rational0.yml",
      CameraYaml("", "-0.2, 0.05, 0.001, -0.001, 0.01, 0., 0., 0.", 8));
  Camera camera = Camera::Load(dir / "rational0.yml");
  EXPECT_DOUBLE_EQ(camera.distortion[4], 0.01);
  for (double x : {-0.6, 0.0, 0.5}) {
    for (double y : {-0.3, 0.2}) {
      Eigen::Vector2d back =
          camera.NormalisedFromPixel(camera.PixelFromNormalised({x, y}));
      EXPECT_NEAR(back.x(), x, 1e-9);
      EXPECT_NEAR(back.y(), y, 1e-9);
    }
  }
}

TEST(Camera, FisheyeFilesAreRefusedNamingTheKey) {
  testing::TempDir dir("camera");
  // OpenCV's calibration sample: 4 coefficients (k1..k4 of the fisheye
  // model) that would otherwise read as k1 k2 p1 p2.
  testing::WriteText(
      dir / "fisheye.yml",
      CameraYaml("fisheye_model: 1\n", "0.1, -0.02, 0.003, 0.", 4));
  std::string error = LoadError(dir / "fisheye.yml");
  EXPECT_NE(error.find("fisheye.yml"), std::string::npos) << error;
  EXPECT_NE(error.find("'fisheye_model'"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  // The same sample's standard-model output (fisheye_model: 0) loads.
  testing::WriteText(
      dir / "standard.yml",
      CameraYaml("fisheye_model: 0\n", "0.1, -0.02, 0.003, 0.", 4));
  EXPECT_EQ(LoadError(dir / "standard.yml"), "");
  // The ROS / Kalibr spelling.
  testing::WriteText(dir / "equidistant.yml",
                     CameraYaml("distortion_model: equidistant\n",
                                "0.1, -0.02, 0.003, 0.", 4));
  error = LoadError(dir / "equidistant.yml");
  EXPECT_NE(error.find("'distortion_model'"), std::string::npos) << error;
  EXPECT_NE(error.find("equidistant"), std::string::npos) << error;
}

TEST(Camera, DistortionVectorOfAnUnknownLengthIsRefused) {
  testing::TempDir dir("camera");
  testing::WriteText(dir / "six.yml",
                     CameraYaml("", "0.1, 0., 0., 0., 0., 0.", 6));
  std::string error = LoadError(dir / "six.yml");
  EXPECT_NE(error.find("6 values"), std::string::npos) << error;
}

TEST(Camera, HorizontalFovGivesFocal) {
  Camera camera = Camera::FromHorizontalFov(1280, 720, 90.0);
  EXPECT_NEAR(camera.fx, 640.0, 1e-9);
  EXPECT_DOUBLE_EQ(camera.cx, 640.0);
}

}  // namespace
}  // namespace coplanar
