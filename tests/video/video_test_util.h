#pragma once
// Frames made in memory for encode/decode tests.
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace coplanar::testing {

// A smooth colour gradient with a bright square that moves with `index`
// (smooth content compresses well, so the decoded error bound is tight).
inline cv::Mat TestFrame(int width, int height, int index) {
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      row[x] =
          cv::Vec3b(static_cast<uchar>(40 + 150 * x / width),
                    static_cast<uchar>(60 + 120 * y / height),
                    static_cast<uchar>(90 + 60 * std::sin(0.02 * (x + y))));
    }
  }
  const int s = std::max(8, height / 6);
  const int x0 = (index * 7) % std::max(1, width - s);
  cv::rectangle(img, cv::Rect(x0, height / 3, s, s), cv::Scalar(230, 230, 230),
                cv::FILLED);
  return img;
}

inline double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

}  // namespace coplanar::testing
