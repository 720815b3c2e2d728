// Probe points: a reference position, evaluated by barycentric interpolation
// in the element that holds it. Where several elements hold it (a node, an
// edge), the one with the smallest key is used on every partition.
#include "core/fdem_impl.hh"

#include <cstring>

namespace fdem {

PetscErrorCode LocateProbes(FDem fd)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)fd);
  PetscMPIInt size, rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  for (Probe &p : fd->probes) {
    p.element = -1;
    PetscReal best[kDim];
    for (int d = 0; d < kDim; ++d) best[d] = PETSC_MAX_REAL;
    for (PetscInt e = 0; e < fd->n_owned_cells; ++e) {
      kernels::NodeMat<kDim> X;
      for (int k = 0; k <= kDim; ++k)
        for (int d = 0; d < kDim; ++d) X(d, k) = fd->node_X[kDim * fd->elem_nodes[(kDim + 1) * e + k] + d];
      const Eigen::Map<const kernels::Mat<kDim>> inv(&fd->elem_X0inv[kDim * kDim * e]);
      Eigen::Matrix<double, kDim, 1> xi = inv * (Eigen::Map<const Eigen::Matrix<double, kDim, 1>>(p.X) - X.col(0));
      const PetscReal b0 = 1.0 - xi.sum();
      if (std::min(b0, xi.minCoeff()) < -1e-9) continue;
      const PetscReal *key = &fd->elem_key[kDim * e];
      if (std::lexicographical_compare(key, key + kDim, best, best + kDim)) {
        std::copy(key, key + kDim, best);
        p.element = e;
        p.bary[0] = b0;
        for (int d = 0; d < kDim; ++d) p.bary[d + 1] = xi[d];
      }
    }
    std::vector<PetscReal> all(kDim * size);
    PetscCallMPI(MPI_Allgather(best, kDim, MPIU_REAL, all.data(), kDim, MPIU_REAL, comm));
    int winner = 0;
    for (int r = 1; r < size; ++r)
      if (std::lexicographical_compare(&all[kDim * r], &all[kDim * r + kDim], &all[kDim * winner], &all[kDim * winner + kDim])) winner = r;
    PetscCheck(all[kDim * winner] < PETSC_MAX_REAL, comm, PETSC_ERR_USER_INPUT, "Probe '%s' at (%g, %g) (option -fdem_probe_%s) lies outside the mesh %s",
               p.name.c_str(), (double)p.X[0], (double)p.X[1], p.name.c_str(), fd->mesh_file);
    if (rank != winner) p.element = -1;
  }
  PetscFunctionReturn(0);
}

// Displacement and velocity at a probe for the state U (collective).
PetscErrorCode ProbeValues(FDem fd, const Probe &p, const PetscScalar *ul, PetscReal disp[], PetscReal vel[])
{
  PetscReal loc[2 * kDim] = {0}, glob[2 * kDim];
  PetscFunctionBeginUser;
  if (p.element >= 0) {
    for (int k = 0; k <= kDim; ++k) {
      const PetscInt n = fd->elem_nodes[(kDim + 1) * p.element + k];
      for (int d = 0; d < kDim; ++d) {
        loc[d] += p.bary[k] * ul[fd->node_u[n] + d];
        loc[kDim + d] += p.bary[k] * ul[fd->node_v[n] + d];
      }
    }
  }
  PetscCall(MPIU_Allreduce(loc, glob, 2 * kDim, MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)fd)));
  for (int d = 0; d < kDim; ++d) {
    disp[d] = glob[d];
    vel[d]  = glob[kDim + d];
  }
  PetscFunctionReturn(0);
}

} // namespace fdem

PetscErrorCode FDemGetProbe(FDem fd, const char name[], Vec U, PetscReal disp[], PetscReal vel[])
{
  const PetscScalar *ul;
  PetscFunctionBeginUser;
  for (const fdem::Probe &p : fd->probes) {
    if (p.name != name) continue;
    PetscCall(DMGlobalToLocal(fd->dm, U, INSERT_VALUES, fd->Uloc));
    PetscCall(VecGetArrayRead(fd->Uloc, &ul));
    PetscCall(fdem::ProbeValues(fd, p, ul, disp, vel));
    PetscCall(VecRestoreArrayRead(fd->Uloc, &ul));
    PetscFunctionReturn(0);
  }
  SETERRQ(PetscObjectComm((PetscObject)fd), PETSC_ERR_USER_INPUT, "No probe named '%s' (see -fdem_probes)", name);
}
