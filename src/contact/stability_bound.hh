// Upper bound of the contact term of the stability estimate (METHOD.md Sec. 2, 5;
// decision 14): the largest eigenvalue of M^-1 K_contact of a contact pair, valid
// for any triangle shape, from the smallest altitudes and the lumped masses.
//
// Derivation (block Gershgorin: |lambda(M^-1 K)| <= max_a (1/m_a) sum_b ||K_ab||_2,
// an induced norm, so it holds for the non-symmetric Munjiza Jacobian too).
// The kernel (contact_kernel.hh) pushes every part of the boundary of one
// triangle that lies inside the other along its normal with the traction
// Ep phi, phi = 3 min_k lambda_k of the other triangle, distributed to the
// nodes by the linear shape functions; the reaction goes to the other
// triangle's nodes by its barycentric coordinates at the same points. So the
// force on node a of triangle c from a pair (c, t) is
//   f_a = -Ep [ int_{dc in t} phi_t lambda^c_a n dl  +  int_{dt in c} phi_c lambda^c_a n' dl ].
// |grad phi| = 3 |grad lambda_k| = 3 / h_k <= 3 / h_min: moving a point of the
// segment by delta changes phi by at most 3 |delta| / h_min. A point of the
// segment moves with its own triangle's nodes by the shape functions (sum 1),
// and phi at a fixed point changes with the other triangle's nodes by
// d lambda_k / d x_b = -lambda_b grad lambda_k (sum of |lambda_b| = 1 inside):
// together at most 2 x 3 / h per unit of nodal displacement, summed over all
// twelve dofs. The rest (the turning of n, the moving ends of the segments,
// the conservative form's -E grad lambda) is proportional to phi itself, i.e.
// to the penetration over the element size, and is left out: the kernel needs
// penetrations well below h/3 anyway (contact_kernel.hh). With lambda^c_a <= 1:
//   sum_b ||K_ab|| <= 6 Ep [ (1/h_min,t) int_{dc in t} lambda^c_a dl + (1/h_min,c) int_{dt in c} lambda^c_a dl ].
// At small penetration both boundary parts lie along one face of c at node a
// (two faces of c at a cannot both lie along the convex t: the angle at a is
// below 180 degrees; what else enters is of the length of the penetration),
// where lambda^c_a is that face's shape function, whose integral is
// l_face/2 <= l_max,c/2. So, per unit thickness,
//   sum_b ||K_ab|| <= 3 Ep l_max,c (1/h_min,c + 1/h_min,t).
// Measured (tests/unit/test_stability_bound.cxx): 1.4 times the largest
// eigenvalue for two near-equilateral triangles face on face, 2.3 times for a
// flat one (l/h = 10) on a regular one. The old flat-face closed form, 9 Ep/m
// whatever the shape, is exceeded 1.7 times by that flat pair.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace fdem::contact {

// Longest edge and smallest altitude of a triangle (columns = node coordinates).
inline void triangle_extent(const Eigen::Matrix<double, 2, 3> &x, double *lmax, double *hmin)
{
  const Eigen::Vector2d a = x.col(1) - x.col(0), b = x.col(2) - x.col(0);
  const double          area2 = std::abs(a.x() * b.y() - a.y() * b.x());
  double                l = 0;
  for (int i = 0; i < 3; ++i) l = std::max(l, (x.col((i + 1) % 3) - x.col(i)).norm());
  *lmax = l;
  *hmin = area2 / l;
}

// Bound of omega^2 through a node of mass m of an element with longest edge
// lmax and smallest altitude hmin, touching an element whose smallest
// altitude is hmin_partner; penalty_thickness = Ep * thickness (N/m per m).
inline double contact_omega2_bound(double penalty_thickness, double lmax, double hmin, double hmin_partner, double m)
{
  return 3.0 * penalty_thickness * lmax * (1.0 / hmin + 1.0 / hmin_partner) / m;
}

} // namespace fdem::contact
