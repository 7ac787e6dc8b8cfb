#include "recover/corners.h"

#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>

#include "featline/types.h"

namespace featline {

CornerFit quadric_corner(const std::vector<Plane>& planes, const Eigen::Vector3d& reference,
                         const std::vector<double>* weights) {
  FEATLINE_CHECK(weights == nullptr || weights->size() == planes.size(),
                 "quadric_corner: weights must have one value per plane");
  CornerFit fit;
  fit.position = reference;
  // The quadric about the reference, x = reference + y: sum w (n . y - e)^2
  // with e = d - n . reference, whose normal equations are Q y = g (Sec. 4.2).
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (std::size_t j = 0; j < planes.size(); ++j) {
    const double w = weights != nullptr ? (*weights)[j] : 1.0;
    assert(w >= 0.0);
    const Eigen::Vector3d& n = planes[j].normal;
    q.noalias() += w * n * n.transpose();
    g += (w * (planes[j].offset - n.dot(reference))) * n;
    total += w;
  }
  if (!(total > 0.0)) return fit;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(q);
  const Eigen::Vector3d& lambda = eig.eigenvalues();  // ascending
  if (!(lambda[2] > 0.0)) return fit;
  // Truncated pseudo-inverse: directions the planes do not constrain stay
  // at the reference (the limit of a vanishing regularization).
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  for (int k = 2; k >= 0; --k) {
    if (lambda[k] <= kCornerRankThreshold * lambda[2]) break;
    const Eigen::Vector3d v = eig.eigenvectors().col(k);
    y += (v.dot(g) / lambda[k]) * v;
    ++fit.rank;
  }
  fit.position = reference + y;
  double sum = 0.0;
  for (std::size_t j = 0; j < planes.size(); ++j) {
    const double w = weights != nullptr ? (*weights)[j] : 1.0;
    const double dist = planes[j].signed_distance(fit.position);
    sum += w * dist * dist;
  }
  fit.rms = std::sqrt(sum / total);
  return fit;
}

}  // namespace featline
