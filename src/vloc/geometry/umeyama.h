#pragma once

// Least-squares rigid or similarity alignment of two corresponding point sets, after
// S. Umeyama, "Least-Squares Estimation of Transformation Parameters Between Two Point Patterns",
// IEEE TPAMI 13(4), 1991, eq. 40-42. Numerically the same as evo's `umeyama_alignment`:
//   mu_src, mu_dst        means of the points,
//   sigma_src^2           mean squared norm of the centred src points,
//   Sigma = 1/n sum (dst_i - mu_dst)(src_i - mu_src)^T = U D V^T   (SVD),
//   S = I, or diag(1, 1, -1) when det(U) det(V) < 0   (no reflections),
//   R = U S V^T,  scale = trace(D S) / sigma_src^2 (1 when not estimated),
//   t = mu_dst - scale R mu_src.
// Degeneracy: evo raises when fewer than 2 singular values of Sigma exceed machine epsilon
// (absolute); here the second must exceed 1e-10 times the first (relative, so independent of the
// units). Inputs that both accept give the same result up to rounding.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "vloc/geometry/sim3d.h"

namespace vloc {

// Returns dst_from_src minimising sum_i ||dst_i - (s R src_i + t)||^2; scale fixed to 1 when
// !estimate_scale. nullopt when fewer than 3 points, src and dst differ in size, or the points are
// degenerate (collinear/coincident, in src or dst).
std::optional<Sim3d> EstimateSim3dUmeyama(const std::vector<Eigen::Vector3d>& src,
                                          const std::vector<Eigen::Vector3d>& dst,
                                          bool estimate_scale);

}  // namespace vloc
