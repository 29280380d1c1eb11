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

TEST(Camera, HorizontalFovGivesFocal) {
  Camera camera = Camera::FromHorizontalFov(1280, 720, 90.0);
  EXPECT_NEAR(camera.fx, 640.0, 1e-9);
  EXPECT_DOUBLE_EQ(camera.cx, 640.0);
}

}  // namespace
}  // namespace coplanar
