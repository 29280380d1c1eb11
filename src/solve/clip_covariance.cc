#include "clip_covariance.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

namespace coplanar::clip {

namespace {

// The Cholesky factor of J^T J, split as the band (n_band x n_band, lower,
// width `width`), its border rows (the shared parameters against the band)
// and the corner (shared against shared; after the factorisation, the
// Schur complement of the band).
struct BandedFactor {
  int width = 0, nb = 0, m = 0;
  std::vector<double> band;    // band[j * (width + 1) + (i - j)]
  std::vector<double> border;  // border[g * nb + j]
  Eigen::MatrixXd corner;      // lower triangle

  // Copies the lower triangle of H, whose band part has bandwidth `width`.
  void Load(const Eigen::SparseMatrix<double>& H) {
    const int w = width + 1, n = nb + m;
    band.assign(size_t(nb) * w, 0.0);
    border.assign(size_t(m) * nb, 0.0);
    corner = Eigen::MatrixXd::Zero(m, m);
    for (int j = 0; j < n; ++j) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(H, j); it; ++it) {
        const int i = int(it.row());
        if (i < j) continue;
        if (j >= nb) {
          corner(i - nb, j - nb) = it.value();
        } else if (i >= nb) {
          border[size_t(i - nb) * nb + j] = it.value();
        } else {
          band[size_t(j) * w + (i - j)] = it.value();
        }
      }
    }
  }

  // Cholesky, right-looking: the band, its border rows, then the corner.
  // False when a pivot is not positive.
  bool Factorise() {
    const int w = width + 1;
    for (int j = 0; j < nb; ++j) {
      double* col = &band[size_t(j) * w];
      if (!(col[0] > 0.0)) return false;
      const double d = std::sqrt(col[0]);
      col[0] = d;
      const int rows = std::min(width, nb - 1 - j);
      for (int k = 1; k <= rows; ++k) col[k] /= d;
      for (int g = 0; g < m; ++g) border[size_t(g) * nb + j] /= d;
      for (int k1 = 1; k1 <= rows; ++k1) {
        double* target = &band[size_t(j + k1) * w];
        const double l1 = col[k1];
        if (l1 == 0.0) continue;
        for (int k2 = k1; k2 <= rows; ++k2) target[k2 - k1] -= col[k2] * l1;
        for (int g = 0; g < m; ++g) {
          border[size_t(g) * nb + j + k1] -= border[size_t(g) * nb + j] * l1;
        }
      }
      for (int g = 0; g < m; ++g) {
        const double lg = border[size_t(g) * nb + j];
        if (lg == 0.0) continue;
        for (int h = 0; h <= g; ++h)
          corner(g, h) -= lg * border[size_t(h) * nb + j];
      }
    }
    return true;
  }
};

// J^T J of `problem` at its parameters, blocks in `order`.
bool Information(const std::vector<double*>& order, int n,
                 ceres::Problem* problem, Eigen::SparseMatrix<double>* H) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = order;
  evaluate.apply_loss_function = true;
  evaluate.num_threads = 1;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(evaluate, nullptr, nullptr, nullptr, &crs)) {
    return false;
  }
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
      entries.emplace_back(r, crs.cols[k], crs.values[k]);
    }
  }
  Eigen::SparseMatrix<double> J(crs.num_rows, n);
  J.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SparseMatrix<double> JT = J.transpose();
  *H = JT * J;
  return true;
}

// The band part's bandwidth of H (its first nb rows and columns).
int BandWidth(const Eigen::SparseMatrix<double>& H, int nb) {
  int width = 0;
  for (int j = 0; j < nb; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, j); it; ++it) {
      if (it.row() < nb) width = std::max(width, int(it.row()) - j);
    }
  }
  return width;
}

}  // namespace

bool BandedCovariance::Compute(const std::vector<double*>& banded,
                               const std::vector<double*>& shared,
                               ceres::Problem* problem) {
  ok_ = false;
  blocks_.clear();
  std::vector<double*> order = banded;
  order.insert(order.end(), shared.begin(), shared.end());
  int offset = 0;
  for (size_t b = 0; b < order.size(); ++b) {
    const int size = problem->ParameterBlockSize(order[b]);
    blocks_[order[b]] = {offset, size};
    offset += size;
    if (b + 1 == banded.size()) n_band_ = offset;
  }
  if (banded.empty()) n_band_ = 0;
  n_shared_ = offset - n_band_;

  Eigen::SparseMatrix<double> H;
  if (!Information(order, offset, problem, &H)) return false;
  width_ = BandWidth(H, n_band_);
  BandedFactor factor;
  factor.width = width_;
  factor.nb = n_band_;
  factor.m = n_shared_;
  factor.Load(H);
  if (!factor.Factorise()) return false;
  if (!InvertCorner(factor.corner)) return false;
  InvertBand(factor.band, factor.border);
  ok_ = true;
  return true;
}

bool BandedCovariance::InvertCorner(const Eigen::MatrixXd& schur) {
  // The shared parameters' covariance: the inverse of what remains of
  // their block (the Schur complement of the band).
  const int m = n_shared_;
  const Eigen::MatrixXd S = schur.selfadjointView<Eigen::Lower>();
  corner_.assign(size_t(m) * m, 0.0);
  if (m == 0) return true;
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::MatrixXd inverse = llt.solve(Eigen::MatrixXd::Identity(m, m));
  for (int g = 0; g < m; ++g) {
    for (int h = 0; h < m; ++h) corner_[size_t(g) * m + h] = inverse(g, h);
  }
  return true;
}

void BandedCovariance::InvertBand(const std::vector<double>& L,
                                  const std::vector<double>& G) {
  // Takahashi, band columns last to first: for i in the pattern of column
  // j, Sigma(i, j) = -(1 / L(j, j)) sum_k L(k, j) Sigma(k, i), and
  // Sigma(j, j) = 1 / L(j, j)^2 - (1 / L(j, j)) sum_k L(k, j) Sigma(k, j).
  const int w = width_ + 1, nb = n_band_, m = n_shared_;
  band_.assign(size_t(nb) * w, 0.0);
  border_.assign(size_t(m) * nb, 0.0);
  auto sigma = [&](int a, int b) {  // both in the pattern already computed
    if (a < b) std::swap(a, b);
    if (b >= nb) return corner_[size_t(a - nb) * m + (b - nb)];
    if (a >= nb) return border_[size_t(a - nb) * nb + b];
    return band_[size_t(b) * w + (a - b)];
  };
  std::vector<int> pattern;
  std::vector<double> l;
  for (int j = nb - 1; j >= 0; --j) {
    pattern.clear();
    l.clear();
    const double* col = &L[size_t(j) * w];
    const int rows = std::min(width_, nb - 1 - j);
    for (int k = 1; k <= rows; ++k) {
      if (col[k] != 0.0) pattern.push_back(j + k), l.push_back(col[k]);
    }
    for (int g = 0; g < m; ++g) {
      const double lg = G[size_t(g) * nb + j];
      if (lg != 0.0) pattern.push_back(nb + g), l.push_back(lg);
    }
    const double d = col[0];
    double diagonal = 1.0 / (d * d);
    // Every row of the band within the width gets its value (zero entries
    // of the factor inside the band included), so later columns find them.
    for (int k = 1; k <= rows; ++k) {
      double s = 0.0;
      for (size_t p = 0; p < pattern.size(); ++p) {
        s += l[p] * sigma(pattern[p], j + k);
      }
      band_[size_t(j) * w + k] = -s / d;
    }
    for (int g = 0; g < m; ++g) {
      double s = 0.0;
      for (size_t p = 0; p < pattern.size(); ++p) {
        s += l[p] * sigma(pattern[p], nb + g);
      }
      border_[size_t(g) * nb + j] = -s / d;
    }
    for (size_t p = 0; p < pattern.size(); ++p) {
      diagonal -= l[p] * sigma(pattern[p], j) / d;
    }
    band_[size_t(j) * w] = diagonal;
  }
}

double BandedCovariance::At(int i, int j) const {
  if (i < j) std::swap(i, j);
  const int nb = n_band_, m = n_shared_;
  if (j >= nb) return corner_[size_t(i - nb) * m + (j - nb)];
  if (i >= nb) return border_[size_t(i - nb) * nb + j];
  if (i - j > width_) return NAN;
  return band_[size_t(j) * (width_ + 1) + (i - j)];
}

bool BandedCovariance::GetBlock(const double* a, const double* b,
                                double* out) const {
  if (!ok_) return false;
  const auto pa = blocks_.find(a), pb = blocks_.find(b);
  if (pa == blocks_.end() || pb == blocks_.end()) return false;
  const auto [oa, sa] = pa->second;
  const auto [ob, sb] = pb->second;
  for (int r = 0; r < sa; ++r) {
    for (int c = 0; c < sb; ++c) {
      const double v = At(oa + r, ob + c);
      if (std::isnan(v)) return false;
      out[r * sb + c] = v;
    }
  }
  return true;
}

}  // namespace coplanar::clip
