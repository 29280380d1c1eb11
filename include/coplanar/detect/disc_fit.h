#pragma once
// Model fit of a partly covered marker's disc to its colour weights
// (issue 11). The outline's contour points on H.264 video scatter by
// 0.3-1.3 px (4:2:0 chroma, compression blocks), so a circle through them
// is off by 0.5-1.2 px at 10-50 % covered. Every pixel of the blob's box
// carries information instead: its weight is predicted by a disc of
// centre c, radius R and edge blur s (the weight mapping of the detector
// applied to the disc's coverage, Phi((R - d) / s)). Occlusion only ever
// removes the marker's colour, never adds it, so the residuals are
// asymmetric: colour the disc does not explain (observed > predicted)
// costs fully (Huber), colour missing where the disc predicts it (the
// occluder, the image border) weighs nothing (Tukey's biweight). The radius is
// tied to the marker's recent size: the weight area the model predicts
// for the whole disc must match the tracker's running area.
#include <Eigen/Core>
#include <vector>

namespace coplanar {

struct DiscFitOptions {
  // sd of the prior on the whole disc's area-equivalent radius, as a
  // fraction of the prior radius (a marker's size changes by ~1-2 % a
  // frame; the tracker's running radius lags a little).
  double radius_prior_fraction = 0.04;
  // The prior counts as this many pixel residuals of the fit's noise. With
  // the tracker's running radius as the prior, 48 gives 0.30 / 0.28 px
  // RMSE at 10-25 / 25-50 % covered on the 20 deg coverage clip, 4 gives
  // 0.55 / 0.70 px.
  double radius_prior_weight = 48.0;
  // Tukey biweight cut-off of the weight residuals below the model
  // (occlusion), weight units (0..1): a pixel the occluder covers
  // (residual ~ -1) weighs 0.
  double occlusion_scale = 0.5;
  // Huber threshold of the residuals above the model, weight units.
  double colour_huber = 0.3;
  // Edge blur (Gaussian sd) to start from and its bounds, pixels.
  double blur_px = 1.0;
  double min_blur_px = 0.3, max_blur_px = 3.0;
  int iterations = 12;
  // Pixels per independent residual: neighbouring pixels' residuals are
  // correlated by the blur and the codec's chroma subsampling; the
  // covariance is scaled by it (calibrated on H.264 synth clips).
  double correlated_pixels = 48.0;
};

struct DiscFit {
  bool ok = false;
  Eigen::Vector2d centre{0, 0};  // in the weight image's coordinates
  double radius = 0;             // the disc's edge (half coverage), pixels
  double area_radius = 0;        // sqrt(model weight area / pi), pixels
  double blur_px = 0;
  double sd_px = 0;    // centre sd per axis, pixels
  double covered = 0;  // 1 - observed / model weight area, 0..1
};

// `weight`: row-major width x height, its pixel (0, 0) at image pixel
// (origin_x, origin_y) (chroma blocks lie at even image coordinates), the
// detector's weights (0..1) with `floor` the weight floor as a fraction of the
// interior chroma (weights are (coverage - floor) / (1 - floor), clamped).
// `init_*`: a first guess (e.g. the outline's circle). `prior_area_radius` > 0
// ties the radius to sqrt(whole marker's weight area / pi); <= 0 leaves it
// free.
DiscFit FitDisc(const std::vector<float>& weight, int width, int height,
                int origin_x, int origin_y, double floor,
                const Eigen::Vector2d& init_centre, double init_radius,
                double prior_area_radius, const DiscFitOptions& options = {});

// The disc fit with the occluder modelled (issue 11): the disc's visible
// part is the disc less a half-plane (the occluder's edge, blurred as
// the disc's), and colour missing where the model predicts it costs as
// much as colour it does not explain (Huber both ways). FitDisc's
// Tukey weights let a disc cut by more than about a quarter slide into the
// background it then calls covered (the 25-50 % covered bin: 0.80 px RMSE,
// 2.2 px worst on the coverage clips, 0.29 / 0.47 px with the half-plane).
DiscFit FitOccludedDisc(const std::vector<float>& weight, int width, int height,
                        int origin_x, int origin_y, double floor,
                        const Eigen::Vector2d& init_centre, double init_radius,
                        double prior_area_radius,
                        const DiscFitOptions& options = {});

// Weight area of a whole disc of edge radius R and blur s under the
// detector's weight mapping with `floor`, pixels^2.
double DiscWeightArea(double radius, double blur_px, double floor);

}  // namespace coplanar
