#pragma once
// Measures the centre of a rendered marker blob in a decoded frame,
// independently of the renderer: colour weights along the direction from
// the local background colour to the paint colour, centroid of the weights.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

namespace coplanar::testing {

// `centre` is where to look (the truth), `radius` the drawn radius; the
// background is the median colour of the ring r+3..r+5 around it.
inline Eigen::Vector2d BlobCentroid(const cv::Mat& bgr,
                                    const Eigen::Vector2d& centre,
                                    double radius, const cv::Scalar& paint) {
  std::vector<int> ring[3];
  const int x0 = static_cast<int>(std::floor(centre.x() - radius - 6));
  const int x1 = static_cast<int>(std::ceil(centre.x() + radius + 6));
  const int y0 = static_cast<int>(std::floor(centre.y() - radius - 6));
  const int y1 = static_cast<int>(std::ceil(centre.y() + radius + 6));
  for (int y = std::max(0, y0); y <= std::min(bgr.rows - 1, y1); ++y) {
    for (int x = std::max(0, x0); x <= std::min(bgr.cols - 1, x1); ++x) {
      const double d = std::hypot(x - centre.x(), y - centre.y());
      if (d >= radius + 3 && d <= radius + 5) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) ring[k].push_back(p[k]);
      }
    }
  }
  double bg[3];
  for (int k = 0; k < 3; ++k) {
    auto& v = ring[k];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    bg[k] = v.empty() ? 0 : v[v.size() / 2];
  }
  double dir[3], norm = 0;
  for (int k = 0; k < 3; ++k) {
    dir[k] = paint[k] - bg[k];
    norm += dir[k] * dir[k];
  }
  norm = std::sqrt(norm);
  double sw = 0, sx = 0, sy = 0;
  const double reach = radius + 2.0;
  for (int y = std::max(0, y0); y <= std::min(bgr.rows - 1, y1); ++y) {
    for (int x = std::max(0, x0); x <= std::min(bgr.cols - 1, x1); ++x) {
      if (std::hypot(x - centre.x(), y - centre.y()) > reach) continue;
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      double w = 0;
      for (int k = 0; k < 3; ++k) w += (p[k] - bg[k]) * dir[k];
      w /= norm;
      if (w <= 0) continue;
      sw += w, sx += w * x, sy += w * y;
    }
  }
  if (sw <= 0) return Eigen::Vector2d(std::nan(""), std::nan(""));
  return Eigen::Vector2d(sx / sw, sy / sw);
}

}  // namespace coplanar::testing
