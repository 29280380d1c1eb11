#include "coplanar/core/camera.h"

#include <cctype>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "config_tree.h"
#include "coplanar/core/error.h"
#include "coplanar/core/lens_check.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

Camera Camera::FromFocal(int width, int height, double focal_px) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = focal_px;
  camera.cx = width / 2.0;
  camera.cy = height / 2.0;
  return camera;
}

Camera Camera::FromHorizontalFov(int width, int height, double hfov_deg) {
  double focal = (width / 2.0) / std::tan(hfov_deg * M_PI / 360.0);
  return FromFocal(width, height, focal);
}

namespace {

// Names of OpenCV's coefficients after k3, for error messages.
const char* const kExtraCoefficientNames[] = {"k4", "k5", "k6",    "s1",   "s2",
                                              "s3", "s4", "tau_x", "tau_y"};

// Camera files from OpenCV's calibration sample (`fisheye_model: 1`) or in
// the ROS/Kalibr convention (`distortion_model: equidistant`) store another
// model's coefficients under the same key: reading them as k1 k2 p1 p2 would
// be silently wrong, so they are refused with the key that says so.
void RefuseOtherDistortionModels(const ConfigNode& root,
                                 const std::string& path) {
  const ConfigNode& fisheye = root["fisheye_model"];
  if (fisheye.IsNumber() && fisheye.Number() != 0.0) {
    ThrowInputError(path,
                    "'fisheye_model' is set: OpenCV's fisheye model is not "
                    "supported; recalibrate with the standard model "
                    "(coplanar calibrate)");
  }
  const ConfigNode& model = root["distortion_model"];
  if (model.IsScalar() && !model.IsNumber()) {
    std::string name = model.text;
    for (char& c : name) c = static_cast<char>(std::tolower(c));
    if (name != "plumb_bob" && name != "radtan" &&
        name != "radial-tangential" && name != "opencv" && name != "pinhole" &&
        !name.empty()) {
      ThrowInputError(path, "'distortion_model' is '" + model.text +
                                "': only the standard OpenCV model "
                                "(plumb_bob: k1 k2 p1 p2 k3) is supported");
    }
  }
}

// An !!opencv-matrix (or ROS's {rows, cols, data}) as rows x cols numbers,
// row-major; its declared size is checked before anything is allocated.
std::vector<double> ReadMatrix(const ConfigNode& m, const char* name,
                               const std::string& path, int* rows_out,
                               int* cols_out) {
  const ConfigNode &rows = m["rows"], &cols = m["cols"], &data = m["data"];
  auto small_count = [](const ConfigNode& n) {
    return n.IsNumber() && n.Number() >= 1 && n.Number() <= 16 &&
           n.Number() == std::floor(n.Number());
  };
  if (!m.IsMap() || !small_count(rows) || !small_count(cols) ||
      !data.IsSequence() ||
      data.size() != static_cast<size_t>(rows.Number() * cols.Number())) {
    ThrowInputError(path, std::string("'") + name +
                              "' is not an !!opencv-matrix of at most 16x16 "
                              "with rows x cols data values");
  }
  std::vector<double> values;
  for (const ConfigNode& v : data.items) {
    if (!v.IsNumber()) {
      ThrowInputError(path, std::string("'") + name + "' has a value '" +
                                v.text + "' that is not a number (line " +
                                std::to_string(v.line) + ")");
    }
    values.push_back(v.Number());
  }
  *rows_out = static_cast<int>(rows.Number());
  *cols_out = static_cast<int>(cols.Number());
  return values;
}

Camera ReadCameraFile(const std::string& path) {
  const ConfigNode root = ReadConfigFile(path);
  // OpenCV's calibration sample writes Camera_Matrix; calibrate and ROS
  // write camera_matrix.
  auto node = [&](const char* a, const char* b) -> const ConfigNode& {
    const ConfigNode& n = root[a];
    return n.Missing() ? root[b] : n;
  };
  const ConfigNode& k_node = node("camera_matrix", "Camera_Matrix");
  if (k_node.Missing()) ThrowInputError(path, "no 'camera_matrix' entry");
  int rows = 0, cols = 0;
  const std::vector<double> K =
      ReadMatrix(k_node, "camera_matrix", path, &rows, &cols);
  if (rows != 3 || cols != 3) {
    ThrowInputError(path, "'camera_matrix' is not a 3x3 matrix");
  }
  Camera camera;
  camera.fx = K[0];
  camera.fy = K[4];
  camera.cx = K[2];
  camera.cy = K[5];
  camera.distortion = {0, 0, 0, 0, 0};
  RefuseOtherDistortionModels(root, path);
  const ConfigNode& d_node =
      node("distortion_coefficients", "Distortion_Coefficients");
  if (!d_node.Missing()) {
    const std::vector<double> dist =
        ReadMatrix(d_node, "distortion_coefficients", path, &rows, &cols);
    const int count = static_cast<int>(dist.size());
    if (count != 4 && count != 5 && count != 8 && count != 12 && count != 14) {
      ThrowInputError(path, "'distortion_coefficients' has " +
                                std::to_string(count) +
                                " values; OpenCV's model takes 4, 5, 8, 12 "
                                "or 14");
    }
    // Only k1 k2 p1 p2 k3 are modelled (here and in the solver's projection):
    // longer vectors load only when their extra terms are zero.
    for (int i = 5; i < count; ++i) {
      if (dist[i] != 0.0) {
        ThrowInputError(path, "'distortion_coefficients' has " +
                                  std::to_string(count) + " values with " +
                                  kExtraCoefficientNames[i - 5] +
                                  " non-zero (rational/thin-prism/tilted "
                                  "model); only k1 k2 p1 p2 k3 are supported: "
                                  "recalibrate with 5 coefficients");
      }
    }
    for (int i = 0; i < std::min(5, count); ++i) camera.distortion[i] = dist[i];
  }
  auto read_int = [&](const char* a, const char* b) {
    const ConfigNode& n = node(a, b);
    if (n.Missing()) return 0;
    const double v = n.Number();  // range-checked before the cast (fuzz/)
    if (!(v >= 0 && v <= 1e6) || v != std::floor(v)) {
      ThrowInputError(path, std::string(a) + " is not an image size in pixels");
    }
    return static_cast<int>(v);
  };
  camera.width = read_int("image_width", "Image_Width");
  camera.height = read_int("image_height", "Image_Height");
  camera.Check(path);
  return camera;
}
}  // namespace

Camera Camera::Load(const std::string& path) { return ReadCameraFile(path); }

void Camera::Save(const std::string& path) const {
  // In memory, then one checked write (FileStorage reports no write error).
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  cv::Mat K = (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
  cv::Mat dist(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) dist.at<double>(0, i) = distortion[i];
  fs << "image_width" << width << "image_height" << height;
  fs << "camera_matrix" << K << "distortion_coefficients" << dist;
  WriteTextFile(path, fs.releaseAndGetString());
}

void Camera::Check(const std::string& what) const {
  auto fail = [&](const std::string& problem) {
    ThrowInputError(what, problem);
  };
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    std::ostringstream s;
    s << "focal length must be > 0 (fx=" << fx << ", fy=" << fy << ")";
    fail(s.str());
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    fail("principal point is not finite");
  }
  for (double d : distortion) {
    if (!std::isfinite(d)) fail("distortion coefficient is not finite");
  }
  if (width < 0 || height < 0) fail("image size must be >= 0");
  CheckDistortionMonotonic(*this, what);
}

bool Camera::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d Camera::NormalisedFromPixel(
    const Eigen::Vector2d& pixel) const {
  if (!HasDistortion()) {
    return {(pixel.x() - cx) / fx, (pixel.y() - cy) / fy};
  }
  return NormalisedFromPixel(std::vector<Eigen::Vector2d>{pixel}).front();
}

std::vector<Eigen::Vector2d> Camera::NormalisedFromPixel(
    const std::vector<Eigen::Vector2d>& pixels) const {
  std::vector<Eigen::Vector2d> out(pixels.size());
  if (!HasDistortion()) {
    for (size_t i = 0; i < pixels.size(); ++i) {
      out[i] = {(pixels[i].x() - cx) / fx, (pixels[i].y() - cy) / fy};
    }
    return out;
  }
  std::vector<cv::Point2d> src(pixels.size()), dst;
  for (size_t i = 0; i < pixels.size(); ++i) {
    src[i] = {pixels[i].x(), pixels[i].y()};
  }
  if (src.empty()) return out;
  cv::Mat K = (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
  cv::Mat dist(1, 5, CV_64F, const_cast<double*>(distortion.data()));
  // More iterations than OpenCV's default 5: strong barrel distortion at the
  // image corners otherwise leaves sub-pixel bias.
  cv::undistortPoints(
      src, dst, K, dist, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50,
                       1e-12));
  for (size_t i = 0; i < pixels.size(); ++i) {
    out[i] = std::isfinite(pixels[i].x()) ? Eigen::Vector2d(dst[i].x, dst[i].y)
                                          : Eigen::Vector2d(NAN, NAN);
  }
  return out;
}

Eigen::Vector2d Camera::PixelFromNormalised(
    const Eigen::Vector2d& normalised) const {
  const double x = normalised.x(), y = normalised.y();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2],
               p2 = distortion[3], k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

Eigen::Vector2d Camera::PixelFromCamera(const Eigen::Vector3d& camera) const {
  return PixelFromNormalised(camera.head<2>() / camera.z());
}

}  // namespace coplanar
