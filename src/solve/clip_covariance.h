#pragma once
// The clip model's posterior covariance, the blocks the outputs need: the
// inverse of J^T J (every residual is in units of its sd) on the pattern of
// its Cholesky factor, by the Takahashi recursion. The frame blocks, in
// time order, touch only their neighbours (the temporal priors span three
// frames), so J^T J is banded apart from the clip's few shared parameters
// (link lengths, offsets, the pelvis width), which are ordered last: the
// factor has the band and those rows, and the recursion costs
// O(n (band + shared)^2) where ceres::Covariance, solving for every column
// it is asked for, took 6 s of a 600-frame clip's 12.
#include <ceres/ceres.h>

#include <unordered_map>
#include <vector>

namespace coplanar::clip {

class BandedCovariance {
 public:
  // `banded`: parameter blocks in time order (each coupled only to blocks
  // a bounded distance away in this order); `shared`: the rest. Together
  // every parameter block of `problem`. False when J^T J is not positive
  // definite (a direction the fit does not determine).
  bool Compute(const std::vector<double*>& banded,
               const std::vector<double*>& shared, ceres::Problem* problem);
  // The covariance of blocks a and b, row-major (size(a) x size(b)). Both
  // blocks in `banded` and further apart than the band (never needed by
  // the outputs), or Compute failed: false.
  bool GetBlock(const double* a, const double* b, double* out) const;

 private:
  // Element (i, j) of the inverse, i >= j, on the factor's pattern; NaN
  // off it.
  double At(int i, int j) const;
  // Compute's last steps: corner_ from the Schur complement of the band
  // (false when it is not positive definite), then band_ and border_ from
  // the factor's band L and border G (Takahashi's recursion).
  bool InvertCorner(const Eigen::MatrixXd& schur);
  void InvertBand(const std::vector<double>& L, const std::vector<double>& G);
  int n_band_ = 0, n_shared_ = 0, width_ = 0;
  std::vector<double> band_;    // band_[j * (width_ + 1) + (i - j)]
  std::vector<double> border_;  // border_[g * n_band_ + j]: row nb + g
  std::vector<double> corner_;  // corner_[g * n_shared_ + h], full
  std::unordered_map<const double*, std::pair<int, int>> blocks_;  // offset,
                                                                   // size
  bool ok_ = false;
};

}  // namespace coplanar::clip
