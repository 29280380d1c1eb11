#include "coplanar/core/camera.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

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

// The same camera in the three forms users bring: OpenCV's calibration
// sample writes XML by default, ROS's camera_info YAML has no directive and
// plain maps for matrices, OpenCV also writes JSON.
TEST(Camera, LoadsOpenCvXmlRosYamlAndJson) {
  testing::TempDir dir("camera-forms");
  testing::WriteText(
      dir / "cam.xml",
      "<?xml version=\"1.0\"?>\n<opencv_storage>\n"
      "<image_width>640</image_width><image_height>480</image_height>\n"
      "<camera_matrix type_id=\"opencv-matrix\"><rows>3</rows><cols>3</cols>"
      "<dt>d</dt><data>500. 0. 320. 0. 501. 240. 0. 0. 1.</data>"
      "</camera_matrix>\n"
      "<distortion_coefficients type_id=\"opencv-matrix\"><rows>1</rows>"
      "<cols>5</cols><dt>d</dt><data>-0.1 0.01 0. 0. 0.</data>"
      "</distortion_coefficients>\n</opencv_storage>\n");
  testing::WriteText(dir / "ros.yaml",
                     "image_width: 640\nimage_height: 480\n"
                     "camera_name: front\ncamera_matrix:\n  rows: 3\n"
                     "  cols: 3\n  data: [500, 0, 320, 0, 501, 240, 0, 0, 1]\n"
                     "distortion_model: plumb_bob\n"
                     "distortion_coefficients:\n  rows: 1\n  cols: 5\n"
                     "  data: [-0.1, 0.01, 0, 0, 0]\n");
  testing::WriteText(
      dir / "cam.json",
      "{\n  \"image_width\": 640,\n  \"image_height\": 480,\n"
      "  \"camera_matrix\": {\"type_id\": \"opencv-matrix\", \"rows\": 3, "
      "\"cols\": 3, \"dt\": \"d\", \"data\": [500.0, 0.0, 320.0, 0.0, 501.0, "
      "240.0, 0.0, 0.0, 1.0]},\n  \"distortion_coefficients\": {\"type_id\": "
      "\"opencv-matrix\", \"rows\": 1, \"cols\": 5, \"dt\": \"d\", \"data\": "
      "[-0.1, 0.01, 0.0, 0.0, 0.0]}\n}\n");
  for (const char* name : {"cam.xml", "ros.yaml", "cam.json"}) {
    SCOPED_TRACE(name);
    const Camera camera = Camera::Load(dir / name);
    EXPECT_EQ(camera.width, 640);
    EXPECT_EQ(camera.height, 480);
    EXPECT_DOUBLE_EQ(camera.fx, 500);
    EXPECT_DOUBLE_EQ(camera.fy, 501);
    EXPECT_DOUBLE_EQ(camera.cx, 320);
    EXPECT_DOUBLE_EQ(camera.cy, 240);
    EXPECT_DOUBLE_EQ(camera.distortion[0], -0.1);
    EXPECT_DOUBLE_EQ(camera.distortion[1], 0.01);
  }
}

// What the YAML reader refuses, each with the file and the line.
TEST(Camera, MalformedYamlIsRefusedNamingTheFileAndLine) {
  testing::TempDir dir("camera-bad-yaml");
  const std::string matrix =
      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"image_width: 640\nimage_width: 641\n" + matrix,
       "key 'image_width' appears twice (line 2)"},
      {"size: &a 640\nimage_width: *a\n" + matrix, "alias"},
      {matrix + "---\n" + matrix, "a second YAML document (line 6)"},
      {"image_width: [640\n" + matrix, "not valid YAML"},
      {std::string(100, '[') + "1" + std::string(100, ']') + "\n",
       "nested more than 64 levels"},
      {"- 1\n- 2\n", "not a map"},
      {"", "empty"},
      {"camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
       "   data: [ 500., 0., 320., 0., x, 240., 0., 0., 1. ]\n",
       "not a number (line 5)"},
  };
  int i = 0;
  for (const auto& [text, expected] : cases) {
    const std::string path = dir / ("bad" + std::to_string(i++) + ".yml");
    testing::WriteText(path, text);
    try {
      Camera::Load(path);
      ADD_FAILURE() << text << ": accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(expected), std::string::npos) << what;
    }
  }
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
