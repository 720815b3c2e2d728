// Right-hand side of the first-order system d/dt (u, v) = (v, M^-1 f) and the
// force evaluation behind it (METHOD.md Sec. 2, 6).
#include "core/fdem_impl.hh"

#include <cmath>

namespace fdem {

// Accelerations of prescribed and clamped dofs are zero; the work their
// reactions do (R = -f on a node held at its velocity) is external work.
// One point of n dofs per field at offset o (N > 0: n == N, a loop of fixed length).
template <int dim, int N>
static inline void pointwise_rhs_point(PetscInt o, PetscInt n, const PetscReal *gravity, const PetscScalar *U, const PetscScalar *F, const PetscScalar *M,
                                       const char *code, PetscScalar *G, PetscReal &P)
{
  const PetscInt m = N > 0 ? N : n;
  for (PetscInt i = 0; i < m; ++i) {
    const PetscReal f = F[o + i] + M[o + i] * gravity[i % dim];
    G[o + i]          = U[o + m + i];
    if (code[o + i]) {
      G[o + m + i] = 0;
      P -= f * U[o + m + i];
    } else G[o + m + i] = f / M[o + i];
  }
}

template <int dim>
static void pointwise_rhs(FDem fd, const PetscScalar *U, const PetscScalar *F, const PetscScalar *M, PetscScalar *G, PetscReal *reaction_power)
{
  PetscReal       P = 0;
  const size_t    np = fd->gpoint_off.size();
  const char     *code = fd->gdof_constrained.data();
  const PetscInt *off = fd->gpoint_off.data(), *dofs = fd->gpoint_n.data();
  PetscReal       gravity[dim];
  for (int d = 0; d < dim; ++d) gravity[d] = fd->gravity[d];
  for (size_t p = 0; p < np; ++p) { // the usual point sizes (a cell: dim (dim+1) dofs per field, a vertex: dim) unrolled
    const PetscInt o = off[p], n = dofs[p];
    if (n == dim * (dim + 1)) pointwise_rhs_point<dim, dim *(dim + 1)>(o, n, gravity, U, F, M, code, G, P);
    else if (n == dim) pointwise_rhs_point<dim, dim>(o, n, gravity, U, F, M, code, G, P);
    else pointwise_rhs_point<dim, 0>(o, n, gravity, U, F, M, code, G, P);
  }
  *reaction_power = P;
}

static void pointwise_rhs(FDem fd, const PetscScalar *U, const PetscScalar *F, const PetscScalar *M, PetscScalar *G, PetscReal *reaction_power)
{
  if (fd->dim == 3) pointwise_rhs<3>(fd, U, F, M, G, reaction_power);
  else pointwise_rhs<2>(fd, U, F, M, G, reaction_power);
}

PetscErrorCode ComputeInternalForces(FDem fd, Vec U, Vec F)
{
  PetscFunctionBeginUser;
  if (fd->alias_local) PetscCall(AssembleForcesLocal(fd, U, F, &fd->last_damping_power));
  else {
    PetscCall(DMGlobalToLocal(fd->dm, U, INSERT_VALUES, fd->Uloc));
    PetscCall(AssembleForcesLocal(fd, fd->Uloc, fd->Floc, &fd->last_damping_power));
    PetscCall(VecZeroEntries(F));
    PetscCall(DMLocalToGlobal(fd->dm, fd->Floc, ADD_VALUES, F));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ApplyVelocitySchedules(FDem fd, Vec U, PetscReal t)
{
  PetscFunctionBeginUser;
  bool change = false;
  for (const Boundary &b : fd->boundaries) change = change || (b.kind == BoundaryKind::velocity && b.factor_at(t) != b.factor);
  if (!change) PetscFunctionReturn(0); // (the same on every rank: the schedules are global)
  PetscScalar       *u;
  const PetscScalar *m, *f;
  PetscReal          dke = 0, dpower = 0;
  PetscCall(VecGetArray(U, &u));
  PetscCall(VecGetArrayRead(fd->mass, &m));
  PetscCall(VecGetArrayRead(fd->Fglob, &f)); // the forces at this state (the post-step's last evaluation)
  for (size_t p = 0; p < fd->gpoint_off.size(); ++p) {
    const PetscInt o = fd->gpoint_off[p], n = fd->gpoint_n[p];
    for (PetscInt i = 0; i < n; ++i) {
      const int code = fd->gdof_constrained[o + i];
      if (code < 2) continue;
      const Boundary &b    = fd->boundaries[code - 2];
      const PetscReal vnew = b.factor_at(t) * b.velocity[i % fd->dim], vold = u[o + n + i];
      dke += 0.5 * m[o + n + i] * (vnew * vnew - vold * vold); // the impulse of the reaction does this work
      dpower -= (f[o + i] + m[o + i] * fd->gravity[i % fd->dim]) * (vnew - vold); // the reaction's power R . v at the new velocity
      u[o + n + i] = vnew;
    }
  }
  PetscCall(VecRestoreArrayRead(fd->Fglob, &f));
  PetscCall(VecRestoreArrayRead(fd->mass, &m));
  fd->prev_external_power += dpower; // the next step's trapezoid starts from the new velocity
  PetscCall(VecRestoreArray(U, &u));
  fd->external_work += dke;
  for (Boundary &b : fd->boundaries) b.factor = b.factor_at(t);
  PetscFunctionReturn(0);
}

} // namespace fdem

using namespace fdem;

PetscErrorCode FDemComputeForces(FDem fd, PetscReal t, Vec U, Vec F)
{
  PetscFunctionBeginUser;
  // The interlayer's internal variables advance from their committed time to t (decision 26);
  // an evaluation without a time (the critical-step probe) does not advance them.
  fd->interlayer.dt = fd->has_interlayer ? std::max<PetscReal>(0, t - fd->interlayer.committed_time) : 0;
  PetscCall(ComputeInternalForces(fd, U, F));
  fd->interlayer.dt = 0;
  PetscReal user_power = 0;
  if (fd->external_force) {
    // The host's forces, kept apart for their work W = integral f . v dt (the
    // post-step evaluates f . v again with the step's final velocity).
    if (!fd->Fext) PetscCall(DMCreateGlobalVector(fd->dm, &fd->Fext));
    Vec Fext = fd->Fext;
    PetscCall(VecZeroEntries(Fext));
    PetscCall(fd->external_force(fd, t, U, Fext, fd->external_ctx));
    const PetscScalar *fe, *u;
    PetscCall(VecGetArrayRead(Fext, &fe));
    PetscCall(VecGetArrayRead(U, &u));
    for (size_t p = 0; p < fd->gpoint_off.size(); ++p) {
      const PetscInt o = fd->gpoint_off[p], n = fd->gpoint_n[p];
      for (PetscInt i = 0; i < n; ++i) user_power += fe[o + i] * u[o + n + i];
    }
    PetscCall(VecRestoreArrayRead(U, &u));
    PetscCall(VecRestoreArrayRead(Fext, &fe));
    PetscCall(VecAXPY(F, 1.0, Fext));
  }
  fd->last_external_power = fd->last_user_power = user_power;
  PetscFunctionReturn(0);
}

PetscErrorCode FDemComputeRHS(FDem fd, PetscReal t, Vec U, Vec G)
{
  const PetscScalar *u, *f, *m;
  PetscScalar       *g;
  PetscReal          reaction_power;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_RHS, 0, 0, 0, 0));
  PetscCall(FDemComputeForces(fd, t, U, fd->Fglob));
  PetscCall(VecGetArrayRead(U, &u));
  PetscCall(VecGetArrayRead(fd->Fglob, &f));
  PetscCall(VecGetArrayRead(fd->mass, &m));
  PetscCall(VecGetArray(G, &g));
  pointwise_rhs(fd, u, f, m, g, &reaction_power);
  PetscCall(VecRestoreArray(G, &g));
  PetscCall(VecRestoreArrayRead(fd->mass, &m));
  PetscCall(VecRestoreArrayRead(fd->Fglob, &f));
  PetscCall(VecRestoreArrayRead(U, &u));
  fd->last_external_power += reaction_power;
  PetscCall(PetscLogEventEnd(EV_RHS, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// Initial state: zero displacement, the regions' initial velocities, the
// prescribed boundary velocities; clamped and fixed nodes at rest. Velocities
// are mass-weighted over the owned elements and summed over ranks, so a shared
// vertex gets its value whichever rank holds its elements.
PetscErrorCode FDemCreateState(FDem fd, Vec *U)
{
  Vec          Ul;
  PetscScalar *ul;
  PetscFunctionBeginUser;
  PetscCheck(fd->setup_called, PetscObjectComm((PetscObject)fd), PETSC_ERR_ARG_WRONGSTATE, "Call FDemSetUp before FDemCreateState");
  PetscCall(DMCreateGlobalVector(fd->dm, U));
  PetscCall(PetscObjectSetName((PetscObject)*U, "state"));
  PetscCall(DMGetLocalVector(fd->dm, &Ul));
  PetscCall(VecZeroEntries(Ul));
  PetscCall(VecGetArray(Ul, &ul));
  // Clamped-clamped beam, first mode: beta L = 4.730040745, sigma = (cosh - cos)/(sinh - sin).
  const PetscReal beta = 4.730040744862704, sig = (std::cosh(beta) - std::cos(beta)) / (std::sinh(beta) - std::sin(beta));
  auto mode = [&](PetscReal xi) { return std::cosh(beta * xi) - std::cos(beta * xi) - sig * (std::sinh(beta * xi) - std::sin(beta * xi)); };
  // Clamped circular plate, first mode (thin plate): W = J0(lambda rho) - J0(lambda)/I0(lambda) I0(lambda rho),
  // lambda the first root of J0 I1 + I0 J1 = 0 (lambda^2 = 10.2158).
  const PetscReal lambda = 3.1962206165825413, ratio = std::cyl_bessel_j(0.0, lambda) / std::cyl_bessel_i(0.0, lambda);
  auto plate_mode = [&](PetscReal rho) { return std::cyl_bessel_j(0.0, lambda * rho) - ratio * std::cyl_bessel_i(0.0, lambda * rho); };
  const PetscInt dim = fd->dim;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) {
    const Region   &r  = fd->regions[fd->elem_region[e]];
    const PetscReal me = r.density * fd->elem_volume[e] / (dim + 1);
    for (int k = 0; k <= dim; ++k) {
      const PetscInt n = fd->elem_nodes[(dim + 1) * e + k];
      PetscReal      v[kMaxDim];
      for (int d = 0; d < dim; ++d) {
        v[d] = r.initial_velocity[d];
        for (int c = 0; c < dim; ++c) v[d] += r.initial_velocity_gradient[dim * d + c] * fd->node_X[dim * n + c];
      }
      if (r.has_mode_profile) {
        const PetscReal xi = (fd->node_X[dim * n] - r.mode_profile[0]) / (r.mode_profile[1] - r.mode_profile[0]);
        v[1] += (xi >= 0 && xi <= 1) ? r.mode_profile[2] * mode(xi) / mode(0.5) : 0.0;
      }
      if (r.has_plate_mode) {
        const PetscReal dx = fd->node_X[dim * n] - r.plate_mode[0], dy = fd->node_X[dim * n + 1] - r.plate_mode[1];
        const PetscReal rho = std::sqrt(dx * dx + dy * dy) / r.plate_mode[2];
        v[2] += rho <= 1 ? r.plate_mode[3] * plate_mode(rho) / plate_mode(0) : 0.0;
      }
      for (int d = 0; d < dim; ++d) ul[fd->node_v[n] + d] += me * v[d];
    }
  }
  PetscCall(VecRestoreArray(Ul, &ul));
  PetscCall(VecZeroEntries(*U));
  PetscCall(DMLocalToGlobal(fd->dm, Ul, ADD_VALUES, *U));
  PetscCall(DMRestoreLocalVector(fd->dm, &Ul));
  {
    const PetscScalar *m;
    PetscScalar       *u;
    PetscCall(VecGetArrayRead(fd->mass, &m));
    PetscCall(VecGetArray(*U, &u));
    for (size_t p = 0; p < fd->gpoint_off.size(); ++p) {
      const PetscInt o = fd->gpoint_off[p], n = fd->gpoint_n[p];
      for (PetscInt i = 0; i < n; ++i) u[o + n + i] = m[o + n + i] > 0 ? u[o + n + i] / m[o + n + i] : 0.0;
    }
    PetscCall(VecRestoreArray(*U, &u));
    PetscCall(VecRestoreArrayRead(fd->mass, &m));
  }
  PetscScalar *u;
  PetscCall(VecGetArray(*U, &u));
  for (size_t p = 0; p < fd->gpoint_off.size(); ++p) {
    const PetscInt o = fd->gpoint_off[p], n = fd->gpoint_n[p];
    for (PetscInt i = 0; i < n; ++i) {
      const int code = fd->gdof_constrained[o + i];
      if (code == 1) u[o + n + i] = 0;
      else if (code >= 2) u[o + n + i] = fd->boundaries[code - 2].factor_at(0) * fd->boundaries[code - 2].velocity[i % fd->dim];
    }
  }
  PetscCall(VecRestoreArray(*U, &u));
  for (Boundary &b : fd->boundaries) b.factor = b.factor_at(0);
  PetscCall(VecDestroy(&fd->U_initial));
  PetscCall(VecDuplicate(*U, &fd->U_initial));
  PetscCall(VecCopy(*U, fd->U_initial));
  PetscFunctionReturn(0);
}
