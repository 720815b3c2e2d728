// 2D joint element (METHOD.md Sec. 4): two coincident edges A = (A0,A1) and
// B = (B0,B1) of neighbouring triangles, Ai and Bi from the same mesh vertex.
// Opening and slip are measured in the current mean joint direction at the
// two end points (nodal, Lobatto, integration: no spurious traction
// oscillation for stiff penalties), each with weight L0/2 * thickness.
#pragma once
#include "kernels/cohesive_law.hh"
#include <Eigen/Dense>

namespace fdem::kernels {

using Vec2 = Eigen::Vector2d;

struct Joint2DResult {
  double opening[2] = {0, 0}, slip[2] = {0, 0};
  double damage[2]  = {0, 0}; // trial damage of each point
  double energy     = 0;      // recoverable energy of the joint
};

// x: current coordinates of A0, A1, B0, B1. A is the side for which A0->A1 runs
// counter-clockwise around its cell, so its outward normal is t rotated by -90 degrees.
// Forces are added to f (same node order).
template <bool kEnergy = true>
inline Joint2DResult joint_forces_2d(const Vec2 x[4], double area_weight, const double committed[2], const CohesiveProperties &m,
                                     const JointScales &j, Vec2 f[4])
{
  Joint2DResult r;
  Vec2 t = 0.5 * ((x[1] - x[0]) + (x[3] - x[2]));
  t.normalize();
  const Vec2 n(t.y(), -t.x());
  for (int i = 0; i < 2; ++i) {
    const Vec2 gap = x[2 + i] - x[i];
    r.opening[i]   = gap.dot(n);
    r.slip[i]      = gap.dot(t);
    const JointTraction tr = joint_traction<kEnergy>(r.opening[i], r.slip[i], committed[i], m, j);
    r.damage[i] = tr.damage;
    if constexpr (kEnergy) r.energy += area_weight * tr.energy;
    const Vec2 fi = area_weight * (tr.normal * n + tr.shear * t); // pulls B back to A
    f[i] += fi;
    f[2 + i] -= fi;
  }
  return r;
}

// Trial damage only (used when committing after an accepted step).
inline void joint_damage_2d(const Vec2 x[4], const double committed[2], const CohesiveProperties &m, const JointScales &j, double damage[2])
{
  Vec2 t = 0.5 * ((x[1] - x[0]) + (x[3] - x[2]));
  t.normalize();
  const Vec2 n(t.y(), -t.x());
  for (int i = 0; i < 2; ++i) {
    const Vec2 gap = x[2 + i] - x[i];
    damage[i]      = joint_traction(gap.dot(n), gap.dot(t), committed[i], m, j).damage;
  }
}

} // namespace fdem::kernels
