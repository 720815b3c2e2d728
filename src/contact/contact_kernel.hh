// Potential-function penalty contact between two linear triangles
// (METHOD.md Sec. 5; Munjiza, "The Combined Finite-Discrete Element Method",
// Wiley 2004, ch. 2 "potential contact force", ch. 3 "2D contact interaction").
//
// Each triangle carries phi = 3 * min barycentric coordinate (0 on its
// boundary, 1 at its centroid). For an overlap Omega of contactor c and
// target t (METHOD Sec. 5, paper Eqs. 3-4):
//
//   f_c = Ep * int_Omega (grad phi_c - grad phi_t) dA = -f_t.
//
// Because phi_c = 0 on the boundary of c and phi_t = 0 on the boundary of t,
// the divergence theorem turns the two area integrals into boundary integrals
// (Munjiza's "integration over the edges"):
//
//   -int_Omega grad phi_t dA = -int_{dc inside t} phi_t n_c ds
//
// i.e. every edge of c inside t is pushed along its inward normal by the
// traction Ep*phi_t, and symmetrically for t inside c. phi_t is linear on the
// three sub-triangles (centroid, edge) of t, so the edge integrals are exact.
// Nodal distribution (as in the Y code): the edge traction goes to the edge's
// two nodes by the linear shape functions; its reaction goes to the other
// triangle's nodes by that triangle's barycentric coordinates of the same
// contactor node, so action and reaction act at the same point: total force
// and total torque of the six nodal forces vanish to round-off.
//
// Conservativeness (checked in test_contact_kernel.cxx):
// with E_ct = Ep*int_Omega phi_t dA and E_tc = Ep*int_Omega phi_c dA,
//
//   F_Munjiza = -d(E_ct + E_tc)/dx  +  E_ct * d(ln A_t)/dx  +  E_tc * d(ln A_c)/dx
//
// (A_t, A_c: element areas). The contactor-side nodal forces of each half are
// exact shape derivatives of the corresponding E (Reynolds transport of the
// moving edge); the reaction on the target misses the change of phi_t under
// deformation of the target at fixed x, which is E_ct * grad(lambda_b) on
// node b: self-equilibrated (no net force, no torque), does no work in any
// rigid motion, proportional to the element's area change. So
//  - E = Ep*int_Omega (phi_c + phi_t) dA is the exact potential for all rigid
//    motions of either triangle (resultant force and torque), and
//  - for general (deforming) nodal motions the force is not the gradient of
//    any function: its Jacobian is not symmetric. Measured for a face pushed
//    flat into a face by depth d (contactor height h): max nodal-force
//    mismatch against -dE/dx = 0.64 d/h of the max force, |J - J^T|/|J|
//    (Frobenius) = 1.5 d/h, for 1e-4 <= d/h <= 0.1. The power of the non-conservative part is
//    E_ct * (dA_t/dt)/A_t + E_tc * (dA_c/dt)/A_c: contact energy times the
//    elements' volumetric strain rate, negligible at glass strains.
// triangle_contact_conservative() returns the exact -dE/dx instead (finite
// differences agree to ~4e-9 of the force).
//
// Limitation of phi = 3 min lambda (any penalty): the resultant grows with
// depth only until a face reaches the other element's centroid (d = h/3),
// then stays flat and falls; Ep must keep penetrations well below that.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <utility>

namespace fdem::contact {

using Vec2 = Eigen::Matrix<double, 2, 1>;
using Tri = Eigen::Matrix<double, 2, 3>;  // columns = node coordinates (or velocities)

struct ContactResult {
  Eigen::Matrix<double, 2, 3> force_c = Eigen::Matrix<double, 2, 3>::Zero();  // nodal forces on c
  Eigen::Matrix<double, 2, 3> force_t = Eigen::Matrix<double, 2, 3>::Zero();  // nodal forces on t
  double energy = 0.0;        // Ep * int_Omega (phi_c + phi_t) dA (per unit thickness)
  double overlap_area = 0.0;  // area of Omega = c intersect t
  bool touching = false;      // overlap_area > 0
  Vec2 centroid = Vec2::Zero();  // centroid of Omega (lies in both triangles)
  Vec2 normal = Vec2::Zero();    // unit direction of the total penalty force on c (t -> c)
  double normal_force = 0.0;     // |sum of penalty force on c|
  double friction_power = 0.0;   // sum f.v of friction forces (<= 0: dissipated)
};

namespace detail {

using Mat3 = Eigen::Matrix<double, 3, 3>;

inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

inline double twice_area(const Tri& x) { return cross2(x.col(1) - x.col(0), x.col(2) - x.col(0)); }

// Gradients of the barycentric coordinates of a CCW triangle: grad lambda_k is
// the inward normal of the opposite edge divided by 2A (columns k = 0,1,2).
inline Tri bary_gradients(const Tri& x) {
  const double inv2a = 1.0 / twice_area(x);
  Tri g;
  for (int k = 0; k < 3; ++k) {
    const Vec2 e = x.col((k + 2) % 3) - x.col((k + 1) % 3);
    g.col(k) = Vec2(-e.y(), e.x()) * inv2a;
  }
  return g;
}

// lambda_k(p) evaluated from a node on the opposite edge (lambda_k = 0 there):
// no cancellation against a large constant near the triangle.
inline double bary(const Tri& x, const Tri& g, int k, const Vec2& p) {
  return g.col(k).dot(p - x.col((k + 1) % 3));
}

inline Eigen::Matrix<double, 3, 1> bary3(const Tri& x, const Tri& g, const Vec2& p) {
  return {bary(x, g, 0, p), bary(x, g, 1, p), bary(x, g, 2, p)};
}

// Convex polygon with fixed capacity: a triangle clipped by 3 half-planes has
// at most 6 vertices, by 2 more at most 8 (the guard only matters for
// round-off on degenerate input).
struct Polygon {
  static constexpr int capacity = 12;
  Vec2 v[capacity];
  int n = 0;
};

// Keep the part where the affine function f(p) = a.(p - p0) >= 0
// (Sutherland-Hodgman against one line).
inline Polygon clip(const Polygon& in, const Vec2& a, const Vec2& p0) {
  Polygon out;
  if (in.n == 0) return out;
  double fprev = a.dot(in.v[in.n - 1] - p0);
  Vec2 prev = in.v[in.n - 1];
  for (int i = 0; i < in.n; ++i) {
    const Vec2& cur = in.v[i];
    const double fcur = a.dot(cur - p0);
    if ((fcur >= 0.0) != (fprev >= 0.0)) {
      const double s = fprev / (fprev - fcur);
      if (out.n < Polygon::capacity) out.v[out.n++] = prev + s * (cur - prev);
    }
    if (fcur >= 0.0 && out.n < Polygon::capacity) out.v[out.n++] = cur;
    prev = cur;
    fprev = fcur;
  }
  return out;
}

// Area and first moment (area * centroid) of a polygon; vertices taken
// relative to the first one to avoid cancellation far from the origin.
inline void area_moment(const Polygon& p, double& area, Vec2& moment) {
  area = 0.0;
  moment.setZero();
  if (p.n < 3) return;
  const Vec2& o = p.v[0];
  Vec2 m = Vec2::Zero();
  for (int i = 1; i + 1 < p.n; ++i) {
    const Vec2 a = p.v[i] - o, b = p.v[i + 1] - o;
    const double w = 0.5 * cross2(a, b);
    area += w;
    m += w * (a + b) / 3.0;
  }
  moment = m + area * o;
}

// Omega = a intersect b (a clipped by the three edges of b).
inline Polygon intersect(const Tri& xa, const Tri& xb, const Tri& gb) {
  Polygon p;
  p.n = 3;
  for (int i = 0; i < 3; ++i) p.v[i] = xa.col(i);
  for (int k = 0; k < 3; ++k) p = clip(p, gb.col(k), xb.col((k + 1) % 3));
  return p;
}

// int_Omega phi_b dA with Omega inside b: on the sub-triangle (centroid,
// x_{k+1}, x_{k+2}) the minimum barycentric coordinate is lambda_k, so phi_b
// is the linear 3*lambda_k and its integral is area * value at the centroid.
inline double potential_integral(const Polygon& omega, const Tri& xb, const Tri& gb) {
  const Vec2 cb = xb.rowwise().sum() / 3.0;
  double integral = 0.0;
  for (int k = 0; k < 3; ++k) {
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    Polygon sub = clip(omega, gb.col(k1) - gb.col(k), cb);  // lambda_k <= lambda_k1
    sub = clip(sub, gb.col(k2) - gb.col(k), cb);           // lambda_k <= lambda_k2
    double a;
    Vec2 m;
    area_moment(sub, a, m);
    if (a > 0.0) integral += 3.0 * a * bary(xb, gb, k, m / a);
  }
  return integral;
}

// One half of Munjiza's interaction: contactor a's edges inside target b.
// lam(k, i) = lambda^b_k(x^a_i). Adds the edge tractions to fa and their
// reactions (same points of application) to fb.
inline void edge_pass(const Tri& xa, const Mat3& lam, double penalty, Tri& fa, Tri& fb) {
  for (int e = 0; e < 3; ++e) {
    const int i0 = e, i1 = (e + 1) % 3;
    const Eigen::Matrix<double, 3, 1> l0 = lam.col(i0), dl = lam.col(i1) - lam.col(i0);
    // Part of the edge (parameter s in [0,1]) with all lambda^b_k >= 0.
    double smin = 0.0, smax = 1.0;
    bool empty = false;
    for (int k = 0; k < 3 && !empty; ++k) {
      const double a = l0[k], b = l0[k] + dl[k];
      if (a <= 0.0 && b <= 0.0)
        empty = true;
      else if (a < 0.0)
        smin = std::max(smin, a / (a - b));
      else if (b < 0.0)
        smax = std::min(smax, a / (a - b));
    }
    if (empty || smax <= smin) continue;
    // min_k lambda_k(s) is concave piecewise linear; its kinks are where two
    // lambdas cross. With those as breakpoints it is linear in between.
    double s[5];
    int ns = 0;
    s[ns++] = smin;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const double den = dl[i] - dl[j];
      if (den != 0.0) {
        const double sx = (l0[j] - l0[i]) / den;
        if (sx > smin && sx < smax) s[ns++] = sx;
      }
    }
    s[ns++] = smax;
    for (int a = 1; a < ns; ++a)  // insertion sort of at most 5 values
      for (int b = a; b > 0 && s[b] < s[b - 1]; --b) std::swap(s[b], s[b - 1]);
    auto gmin = [&](double t) { return std::max(0.0, (l0 + t * dl).minCoeff()); };
    double i0int = 0.0, i1int = 0.0;  // int g ds, int g s ds (g = min lambda)
    double gs0 = gmin(s[0]);
    for (int q = 0; q + 1 < ns; ++q) {
      const double a = s[q], b = s[q + 1], ga = gs0, gb = gmin(b);
      i0int += 0.5 * (ga + gb) * (b - a);
      i1int += (b - a) / 6.0 * (ga * (2.0 * a + b) + gb * (a + 2.0 * b));
      gs0 = gb;
    }
    // phi = 3g; outward normal of a CCW edge scaled by its length turns ds
    // (parameter) into dl (length).
    const Vec2 t = xa.col(i1) - xa.col(i0);
    const Vec2 n_out(t.y(), -t.x());
    const Vec2 f0 = -3.0 * penalty * (i0int - i1int) * n_out;
    const Vec2 f1 = -3.0 * penalty * i1int * n_out;
    fa.col(i0) += f0;
    fa.col(i1) += f1;
    for (int k = 0; k < 3; ++k) fb.col(k) -= lam(k, i0) * f0 + lam(k, i1) * f1;
  }
}

// Barycentric coordinates of all nodes of a with respect to b.
inline Mat3 bary_of_nodes(const Tri& xa, const Tri& xb, const Tri& gb) {
  Mat3 lam;
  for (int i = 0; i < 3; ++i) lam.col(i) = bary3(xb, gb, xa.col(i));
  return lam;
}

// Separating axis test on the 6 edge lines: a lies on the outer side of some
// edge of b (all three lambda^b_k <= 0 for one k).
inline bool separated(const Mat3& lam) {
  for (int k = 0; k < 3; ++k)
    if (lam(k, 0) <= 0.0 && lam(k, 1) <= 0.0 && lam(k, 2) <= 0.0) return true;
  return false;
}

// Reorder a clockwise triangle to counter-clockwise (swap nodes 1 and 2), so
// that a flipped element still repels; perm maps local to caller columns.
inline Tri ccw(const Tri& x, int perm[3]) {
  perm[0] = 0;
  perm[1] = 1;
  perm[2] = 2;
  if (twice_area(x) >= 0.0) return x;
  perm[1] = 2;
  perm[2] = 1;
  Tri y;
  y << x.col(0), x.col(2), x.col(1);
  return y;
}

// The full computation; conservative = true adds the correction that makes the
// nodal forces the exact -dE/dx (see the header comment). The energy costs
// about as much as the forces: skip it (energy = 0) when not wanted.
inline ContactResult contact(const Tri& xc_in, const Tri& xt_in, double penalty, bool conservative,
                             bool compute_energy) {
  ContactResult r;
  int pc[3], pt[3];
  const Tri xc = ccw(xc_in, pc), xt = ccw(xt_in, pt);
  const double a2c = twice_area(xc), a2t = twice_area(xt);
  if (!(a2c > 0.0) || !(a2t > 0.0)) return r;  // degenerate: no potential defined
  const Tri gc = bary_gradients(xc), gt = bary_gradients(xt);
  const Mat3 lam_ct = bary_of_nodes(xc, xt, gt);  // c's nodes in t
  const Mat3 lam_tc = bary_of_nodes(xt, xc, gc);  // t's nodes in c
  if (separated(lam_ct) || separated(lam_tc)) return r;

  const Polygon omega = intersect(xc, xt, gt);
  Vec2 moment;
  area_moment(omega, r.overlap_area, moment);
  if (!(r.overlap_area > 0.0)) {
    r.overlap_area = 0.0;
    return r;
  }
  r.touching = true;
  r.centroid = moment / r.overlap_area;

  Tri fc = Tri::Zero(), ft = Tri::Zero();
  edge_pass(xc, lam_ct, penalty, fc, ft);  // c's edges inside t: phi_t
  edge_pass(xt, lam_tc, penalty, ft, fc);  // t's edges inside c: phi_c

  if (compute_energy || conservative) {
    const double e_ct = penalty * potential_integral(omega, xt, gt);
    const double e_tc = penalty * potential_integral(omega, xc, gc);
    r.energy = e_ct + e_tc;
    if (conservative) {
      ft -= e_ct * gt;  // d(ln A)/dx_b = grad lambda_b
      fc -= e_tc * gc;
    }
  }
  for (int i = 0; i < 3; ++i) {
    r.force_c.col(pc[i]) = fc.col(i);
    r.force_t.col(pt[i]) = ft.col(i);
  }
  const Vec2 fsum = r.force_c.rowwise().sum();
  r.normal_force = fsum.norm();
  if (r.normal_force > 0.0) r.normal = fsum / r.normal_force;
  return r;
}

}  // namespace detail

// Munjiza's contact force (nodal distribution of the Y code). penalty = Ep in
// Pa (METHOD: 10-100 E); forces (N/m) and energy (J/m) are per unit
// out-of-plane thickness: multiply by the thickness.
// compute_energy = false halves the cost (energy left 0) for steps that do
// not report energy.
inline ContactResult triangle_contact(const Tri& xc, const Tri& xt, double penalty, bool compute_energy = true) {
  return detail::contact(xc, xt, penalty, false, compute_energy);
}

// Same resultant force and torque, but nodal forces = -d(energy)/dx exactly
// (Munjiza's force plus the self-equilibrated term -E_ct grad lambda^t,
// -E_tc grad lambda^c). Use where the energy balance must close exactly.
inline ContactResult triangle_contact_conservative(const Tri& xc, const Tri& xt, double penalty) {
  return detail::contact(xc, xt, penalty, true, true);
}

// Regularised Coulomb friction on top of a penalty result r (METHOD Sec. 5).
// The relative velocity is taken at the overlap centroid (inside both
// triangles, so both interpolations are convex), its part tangential to
// r.normal is opposed by
//   f = -mu * |F_n| * v_tau / sqrt(|v_tau|^2 + slip_velocity_scale^2),
// |f| < mu |F_n| (= when slip_velocity_scale = 0, plain Coulomb with
// f = 0 at v_tau = 0). f acts on c at the centroid and -f on t at the same
// point: momentum and angular momentum are kept; friction_power = f.v_rel <= 0.
// Below slip_velocity_scale the law is a viscous drag of coefficient
// mu |F_n| / slip_velocity_scale, which an explicit step must resolve.
inline void add_friction(ContactResult& r, const Tri& xc, const Tri& xt, const Tri& vc, const Tri& vt,
                         double mu, double slip_velocity_scale) {
  if (!r.touching || !(r.normal_force > 0.0) || !(mu > 0.0)) return;
  int pc[3], pt[3];
  const Tri yc = detail::ccw(xc, pc), yt = detail::ccw(xt, pt);
  const Tri gc = detail::bary_gradients(yc), gt = detail::bary_gradients(yt);
  const Eigen::Matrix<double, 3, 1> lc = detail::bary3(yc, gc, r.centroid);
  const Eigen::Matrix<double, 3, 1> lt = detail::bary3(yt, gt, r.centroid);
  Vec2 v_rel = Vec2::Zero();
  for (int i = 0; i < 3; ++i) v_rel += lc[i] * vc.col(pc[i]) - lt[i] * vt.col(pt[i]);
  const Vec2 v_tau = v_rel - v_rel.dot(r.normal) * r.normal;
  const double speed = v_tau.norm();
  const double denom = std::sqrt(speed * speed + slip_velocity_scale * slip_velocity_scale);
  if (!(denom > 0.0)) return;
  const Vec2 f = -mu * r.normal_force / denom * v_tau;
  for (int i = 0; i < 3; ++i) {
    r.force_c.col(pc[i]) += lc[i] * f;
    r.force_t.col(pt[i]) -= lt[i] * f;
  }
  r.friction_power = f.dot(v_rel);
}

// Munjiza penalty contact plus regularised Coulomb friction (see add_friction).
inline ContactResult triangle_contact_friction(const Tri& xc, const Tri& xt, const Tri& vc, const Tri& vt,
                                               double penalty, double mu, double slip_velocity_scale,
                                               bool compute_energy = true) {
  ContactResult r = triangle_contact(xc, xt, penalty, compute_energy);
  add_friction(r, xc, xt, vc, vt, mu, slip_velocity_scale);
  return r;
}

}  // namespace fdem::contact
