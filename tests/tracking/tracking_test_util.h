#pragma once
// Helpers of the detection / tracking tests: exact anti-aliased discs,
// seeded noise, and the 2D scores of docs/reference.md "How quality is
// measured".
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>

#include "coplanar/core/tracks.h"
#include "coplanar/synth/synth.h"

namespace coplanar::testing {

// Filled disc with exact coverage anti-aliasing (16x16 supersampling on
// the edge), so that its coverage centroid is `centre` (pixel centres at
// integer coordinates, as in OpenCV).
inline void DrawDisc(cv::Mat* img, const Eigen::Vector2d& centre, double r,
                     const cv::Scalar& colour) {
  const int x0 = std::max(0, static_cast<int>(std::floor(centre.x() - r - 1)));
  const int x1 =
      std::min(img->cols - 1, static_cast<int>(std::ceil(centre.x() + r + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(centre.y() - r - 1)));
  const int y1 =
      std::min(img->rows - 1, static_cast<int>(std::ceil(centre.y() + r + 1)));
  constexpr int kSub = 16;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - centre.x(), dy = y - centre.y();
      const double d = std::hypot(dx, dy);
      double a;
      if (d <= r - 0.71) {
        a = 1;
      } else if (d >= r + 0.71) {
        continue;
      } else {
        int in = 0;
        for (int sy = 0; sy < kSub; ++sy) {
          for (int sx = 0; sx < kSub; ++sx) {
            const double px = dx + (sx + 0.5) / kSub - 0.5;
            const double py = dy + (sy + 0.5) / kSub - 0.5;
            in += px * px + py * py <= r * r;
          }
        }
        a = in / double(kSub * kSub);
      }
      cv::Vec3b& p = img->at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) {
        p[k] = cv::saturate_cast<uchar>(p[k] * (1 - a) + colour[k] * a);
      }
    }
  }
}

// Gaussian noise of `sigma` grey levels, seeded.
inline void AddNoise(cv::Mat* img, double sigma, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(img->size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  cv::Mat wide;
  img->convertTo(wide, CV_16SC3);
  wide += noise;
  wide.convertTo(*img, CV_8UC3);
}

// The walking clips of the coverage tests (issue 11): 60 frames of 720p,
// arms swinging 30 deg (the near arm passes over the near waist marker).
inline SynthOptions CoverageWalk(double direction_deg, std::uint64_t seed) {
  SynthOptions o;
  o.width = 1280;
  o.height = 720;
  o.frames = 60;
  o.walk_direction_deg = direction_deg;
  o.arm_swing_deg = 30;
  o.seed = seed;
  return o;
}

// 2D scores of estimated tracks against synth truth.
struct TrackScore {
  int visible = 0;            // marker-frames visible in the truth
  int recalled = 0;           // ... of them `detected`
  double rmse_px = 0;         // centroid error of the recalled ones
  double max_error_px = 0;    // largest error of any `detected` row
  int identity_switches = 0;  // detected rows nearer another joint's truth
  int far_rows = 0;           // detected rows > 2 px from the truth
  int hidden_detected = 0;    // hidden in the truth yet `detected`
  int hidden_covered_detected = 0;        // ... with part of the disc covered
  int hidden_fifth_covered_detected = 0;  // ... with >= 20 % covered
  // Of the recalled rows: those without a finite sd_px, the RMS of sd_px,
  // and the normalised error sqrt(mean(e^2 / (2 sd^2))) (e is the 2D
  // error, sd_px per axis: 1 when the sd is right).
  int without_sd = 0;
  // Issue 11: markers whose centre is visible in the image and at most
  // half covered (whole or partial), and those of them detected; partial
  // ones (covered > kHiddenCoverFraction) by covered fraction 0-10,
  // 10-25, 25-50 %: count, detected, RMSE and largest error.
  int centre_visible = 0, centre_recalled = 0;
  int partial[3] = {0, 0, 0}, partial_detected[3] = {0, 0, 0};
  double partial_rmse_px[3] = {0, 0, 0}, partial_max_px[3] = {0, 0, 0};
  // Detected rows of markers (nearly) wholly hidden: < 10 % of the disc
  // visible, or the centre outside the image.
  int gone_detected = 0;
  double centre_recall() const {
    return centre_visible ? double(centre_recalled) / centre_visible : 1;
  }
  double sd_rms_px = 0;
  double normalised_error = 0;
  double recall() const { return visible ? double(recalled) / visible : 0; }
  std::string ToString() const {
    std::ostringstream s;
    s << "visible " << visible << ", recall " << recall() << ", rmse "
      << rmse_px << " px, max error " << max_error_px << " px, switches "
      << identity_switches << ", rows > 2 px " << far_rows
      << ", hidden detected " << hidden_detected << " (covered "
      << hidden_covered_detected << ", >= 20% covered "
      << hidden_fifth_covered_detected << "), sd_px rms " << sd_rms_px
      << " (error / sd " << normalised_error << ", rows without sd "
      << without_sd << "); centre visible " << centre_visible << ", recall "
      << centre_recall() << "; partial 0-10/10-25/25-50 %: ";
    for (int b = 0; b < 3; ++b) {
      s << (b ? " | " : "") << partial_detected[b] << "/" << partial[b]
        << " rmse " << partial_rmse_px[b] << " max " << partial_max_px[b];
    }
    s << "; wholly hidden detected " << gone_detected;
    return s.str();
  }
};

inline TrackScore ScoreTracks(const SynthTruth& truth, const Tracks2D& est) {
  TrackScore score;
  double sum2 = 0, sd2 = 0, z2 = 0, psum2[3] = {0, 0, 0};
  int with_sd = 0;
  const Tracks2D& t2 = truth.truth2d;
  for (size_t m = 0; m < t2.markers.size(); ++m) {
    const MarkerTrack& tm = t2.markers[m];
    const MarkerTrack* em = est.Find(tm.leg, tm.joint);
    if (!em) continue;
    for (int f = 0; f < t2.num_frames() && f < est.num_frames(); ++f) {
      const bool visible = tm.status[f] == MarkerStatus::kDetected;
      const bool detected = em->status[f] == MarkerStatus::kDetected;
      score.visible += visible;
      const double covered = 1 - truth.visible_fraction[m][f];
      const bool centre =
          !truth.centre_visible.empty() && truth.centre_visible[m][f];
      const bool measurable = centre && covered <= 0.5;
      const int bin = visible || !measurable ? -1
                      : covered < 0.10       ? 0
                      : covered < 0.25       ? 1
                                             : 2;
      score.centre_visible += measurable;
      score.centre_recalled += measurable && detected;
      if (bin >= 0) {
        ++score.partial[bin];
        if (detected) {
          const double e = (em->pixel[f] - tm.pixel[f]).norm();
          ++score.partial_detected[bin];
          psum2[bin] += e * e;
          score.partial_max_px[bin] = std::max(score.partial_max_px[bin], e);
        }
      }
      const bool inside = tm.pixel[f].x() >= 0 && tm.pixel[f].y() >= 0 &&
                          tm.pixel[f].x() <= t2.image_width - 1 &&
                          tm.pixel[f].y() <= t2.image_height - 1;
      score.gone_detected +=
          detected && (!inside || truth.visible_fraction[m][f] < 0.1);
      if (!detected) continue;
      const double e = (em->pixel[f] - tm.pixel[f]).norm();
      score.max_error_px = std::max(score.max_error_px, e);
      score.far_rows += e > 2.0;
      if (visible) {
        ++score.recalled;
        sum2 += e * e;
        const double sd = em->Sd(f);
        if (std::isfinite(sd) && sd > 0) {
          sd2 += sd * sd;
          z2 += e * e / (2 * sd * sd);
          ++with_sd;
        } else {
          ++score.without_sd;
        }
      } else {
        ++score.hidden_detected;
        score.hidden_covered_detected += truth.visible_fraction[m][f] < 1.0;
        score.hidden_fifth_covered_detected +=
            truth.visible_fraction[m][f] < 0.8;
      }
      for (size_t k = 0; k < t2.markers.size(); ++k) {
        if (k == m || t2.markers[k].leg != tm.leg) continue;
        if ((em->pixel[f] - t2.markers[k].pixel[f]).norm() < e) {
          ++score.identity_switches;
          break;
        }
      }
    }
  }
  score.rmse_px = score.recalled ? std::sqrt(sum2 / score.recalled) : 0;
  score.sd_rms_px = with_sd ? std::sqrt(sd2 / with_sd) : 0;
  for (int b = 0; b < 3; ++b) {
    score.partial_rmse_px[b] =
        score.partial_detected[b]
            ? std::sqrt(psum2[b] / score.partial_detected[b])
            : 0;
  }
  score.normalised_error = with_sd ? std::sqrt(z2 / with_sd) : 0;
  return score;
}

// Prints the rows a coverage score depends on (set COVERAGE_DEBUG=1 when
// running the tests): markers measurable but not detected, detected ones
// partly covered or not measurable, and any more than 1 px off.
inline void DumpRows(const SynthTruth& truth, const Tracks2D& est) {
  const Tracks2D& t2 = truth.truth2d;
  for (size_t m = 0; m < t2.markers.size(); ++m) {
    const MarkerTrack& tm = t2.markers[m];
    const MarkerTrack* e = est.Find(tm.leg, tm.joint);
    if (!e) continue;
    for (int f = 0; f < t2.num_frames() && f < est.num_frames(); ++f) {
      const double covered = 1 - truth.visible_fraction[m][f];
      const bool measurable = truth.centre_visible[m][f] && covered <= 0.5;
      const bool detected = e->status[f] == MarkerStatus::kDetected;
      const bool partial = tm.status[f] != MarkerStatus::kDetected;
      const double error = detected ? (e->pixel[f] - tm.pixel[f]).norm() : 0.0;
      if (measurable == detected && !(detected && partial) && error <= 1.0) {
        continue;
      }
      std::printf("  %s %s frame %d covered %.3f %s error %.2f sd %.2f\n",
                  tm.leg.c_str(), tm.joint.c_str(), f, covered,
                  ToString(e->status[f]), error, e->Sd(f));
    }
  }
}

}  // namespace coplanar::testing
