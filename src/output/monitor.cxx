// TS monitor: history.csv, probes.csv, field outputs, progress lines and the
// final summary (docs/OUTPUT.md). Rank 0 writes the CSV files.
#include "contact/contact_assembly.hh"
#include "core/fdem_impl.hh"

#include <petsctime.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace fdem {

namespace {

PetscErrorCode open_csv(FDem fd, const char *name, FILE **fp)
{
  char path[PETSC_MAX_PATH_LEN];
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/%s", fd->output_dir, name));
  PetscCall(PetscFOpen(PetscObjectComm((PetscObject)fd), path, "w", fp));
  PetscFunctionReturn(0);
}

PetscErrorCode write_rows(FDem fd, PetscInt step, PetscReal t, Vec U, const FDemEnergies &E)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(comm, fd->history, "%" PetscInt_FMT ",%.15e,%.15e,%.15e,%.15e,%.15e,%.15e,%.15e,%.15e,%" PetscInt_FMT ",%" PetscInt_FMT ",%.15e,%.15e", step,
                         (double)t, (double)E.kinetic, (double)E.elastic, (double)E.joint_elastic, (double)E.fracture_dissipated, (double)E.damping_dissipated,
                         (double)E.external_work, (double)E.total, E.broken_joints, E.damaged_joints, (double)E.contact, (double)E.friction_dissipated));
  if (fd->contact && fd->contact->enabled) { // total contact force of region a on region b, a < b
    const size_t n = fd->regions.size();
    std::vector<PetscReal> pf(fd->contact->pair_force);
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, pf.data(), (PetscMPIInt)pf.size(), MPIU_REAL, MPIU_SUM, comm));
    for (size_t a = 0; a < n; ++a)
      for (size_t b = a + 1; b < n; ++b) PetscCall(PetscFPrintf(comm, fd->history, ",%.15e,%.15e", (double)pf[2 * (a * n + b)], (double)pf[2 * (a * n + b) + 1]));
  }
  PetscCall(PetscFPrintf(comm, fd->history, "\n"));
  if (!fd->probes.empty()) {
    const PetscScalar *ul;
    PetscCall(DMGlobalToLocal(fd->dm, U, INSERT_VALUES, fd->Uloc));
    PetscCall(VecGetArrayRead(fd->Uloc, &ul));
    PetscCall(PetscFPrintf(comm, fd->probes_csv, "%.15e", (double)t));
    for (const Probe &p : fd->probes) {
      PetscReal u[kDim], v[kDim];
      PetscCall(ProbeValues(fd, p, ul, u, v));
      PetscCall(PetscFPrintf(comm, fd->probes_csv, ",%.15e,%.15e,%.15e,%.15e", (double)u[0], (double)u[1], (double)v[0], (double)v[1]));
    }
    PetscCall(PetscFPrintf(comm, fd->probes_csv, "\n"));
    PetscCall(VecRestoreArrayRead(fd->Uloc, &ul));
  }
  PetscFunctionReturn(0);
}

} // namespace

// Creates the output directory and its parents (rank 0), then waits for it.
PetscErrorCode MakeOutputDir(FDem fd)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)fd);
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int ok = 1;
  if (rank == 0) {
    const std::string dir = fd->output_dir;
    for (size_t i = 1; i <= dir.size() && ok; ++i) {
      if (i < dir.size() && dir[i] != '/') continue;
      PetscBool exists;
      const std::string part = dir.substr(0, i);
      PetscCall(PetscTestDirectory(part.c_str(), 'w', &exists));
      if (!exists && PetscMkdir(part.c_str())) ok = 0;
    }
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_FILE_OPEN, "Cannot create the output directory %s (option -fdem_output_dir)", fd->output_dir);
  PetscFunctionReturn(0);
}

PetscErrorCode OutputOpen(FDem fd)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  if (fd->output_opened) PetscFunctionReturn(0); // (the FILE pointers are set on rank 0 only)
  fd->output_opened = PETSC_TRUE;
  PetscCall(MakeOutputDir(fd));
  PetscCall(open_csv(fd, "history.csv", &fd->history));
  PetscCall(PetscFPrintf(comm, fd->history,
                         "step,time,kinetic,elastic,joint_elastic,fracture_dissipated,damping_dissipated,external_work,total_energy,broken_joints,damaged_joints,contact,friction_dissipated"));
  if (fd->contact && fd->contact->enabled)
    for (size_t a = 0; a < fd->regions.size(); ++a)
      for (size_t b = a + 1; b < fd->regions.size(); ++b) {
        const char *A = fd->regions[a].name.c_str(), *B = fd->regions[b].name.c_str();
        PetscCall(PetscFPrintf(comm, fd->history, ",force_%s_on_%s_x,force_%s_on_%s_y", A, B, A, B));
      }
  PetscCall(PetscFPrintf(comm, fd->history, "\n"));
  if (!fd->probes.empty()) {
    PetscCall(open_csv(fd, "probes.csv", &fd->probes_csv));
    PetscCall(PetscFPrintf(comm, fd->probes_csv, "time"));
    for (const Probe &p : fd->probes) {
      const char *n = p.name.c_str();
      PetscCall(PetscFPrintf(comm, fd->probes_csv, ",%s_ux,%s_uy,%s_vx,%s_vy", n, n, n, n));
    }
    PetscCall(PetscFPrintf(comm, fd->probes_csv, "\n"));
  }
  PetscCall(PetscTime(&fd->wall_start));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputClose(FDem fd)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  if (fd->history) PetscCall(PetscFClose(comm, fd->history));
  if (fd->probes_csv) PetscCall(PetscFClose(comm, fd->probes_csv));
  fd->history = fd->probes_csv = nullptr;
  PetscCall(CloseFields(fd));
  PetscFunctionReturn(0);
}

// The fastest node of state U: speed, reference and current position, on every rank (error path only).
static PetscErrorCode fastest_node(FDem fd, Vec U, PetscReal *speed, PetscReal X[], PetscReal x[])
{
  const PetscScalar *u;
  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocal(fd->dm, U, INSERT_VALUES, fd->Uloc));
  struct {
    double  v;
    int     rank;
  } local = {-1.0, 0}, global;
  PetscMPIInt rank;
  MPI_Comm    comm = PetscObjectComm((PetscObject)fd);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  local.rank = rank;
  double where[2 * kDim] = {0};
  PetscCall(VecGetArrayRead(fd->Uloc, &u));
  for (size_t n = 0; n < fd->node_v.size(); ++n) {
    double v2 = 0;
    for (int d = 0; d < kDim; ++d) v2 += u[fd->node_v[n] + d] * u[fd->node_v[n] + d];
    if (v2 > local.v) { // squared speed until the reduction
      local.v = v2;
      for (int d = 0; d < kDim; ++d) where[d] = fd->node_X[kDim * n + d], where[kDim + d] = fd->node_X[kDim * n + d] + u[fd->node_u[n] + d];
    }
  }
  PetscCall(VecRestoreArrayRead(fd->Uloc, &u));
  PetscCallMPI(MPI_Allreduce(&local, &global, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm));
  PetscCallMPI(MPI_Bcast(where, 2 * kDim, MPI_DOUBLE, global.rank, comm));
  *speed = std::sqrt(global.v);
  for (int d = 0; d < kDim; ++d) X[d] = where[d], x[d] = where[kDim + d];
  PetscFunctionReturn(0);
}

// Energy balance check at a history row (-fdem_energy_tolerance): a broken balance
// means a defect or an unstable step; stop there, with the fields written for a look.
// The error is measured against the energy that has changed form, the sum over the
// terms of the balance of |E_k - E_k(0)| (largest so far): an honest run moves energy
// between terms (their changes cancel in the total, not in this sum), an unstable one
// creates it in all of them at once, error / exchanged -> 1, however small it still is
// against the largest energy (a projectile's kinetic energy). Against the largest
// energy if that is smaller (it is for a vibration, which exchanges it twice a period).
// An error below 1e-4 of the largest energy, or below the energy of a strain of 1e-10
// (a body at rest), is round-off scale and never stops a run.
static PetscErrorCode check_energy_balance(FDem fd, PetscInt step, PetscReal t, Vec U, const FDemEnergies &E, bool fields_written)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  if (step == 0) {
    fd->energy_initial = E.total;
    fd->energy_start   = E;
  }
  const FDemEnergies &S = fd->energy_start;
  const PetscReal exchanged = std::abs(E.kinetic - S.kinetic) + std::abs(E.elastic - S.elastic) + std::abs(E.joint_elastic - S.joint_elastic) + std::abs(E.contact - S.contact) +
                              std::abs(E.fracture_dissipated - S.fracture_dissipated) + std::abs(E.damping_dissipated - S.damping_dissipated) +
                              std::abs(E.friction_dissipated - S.friction_dissipated) + std::abs(E.external_work - S.external_work);
  fd->energy_exchanged = std::max(fd->energy_exchanged, exchanged);
  fd->energy_scale = std::max({fd->energy_scale, std::abs(fd->energy_initial), (double)E.kinetic, (double)(E.elastic + E.joint_elastic), std::abs((double)E.external_work)});
  // Round-off scale of a body at rest: the elastic energy of a strain of 1e-10 in every element, sum of E V 1e-20.
  PetscReal stiffness_volume = 0;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) stiffness_volume += fd->regions[fd->elem_region[e]].youngs_modulus * fd->elem_volume[e];
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &stiffness_volume, 1, MPIU_REAL, MPIU_SUM, comm));
  const PetscReal scale = std::max({std::min(fd->energy_exchanged, fd->energy_scale), 1e-4 * fd->energy_scale, 1e-20 * stiffness_volume});
  const PetscReal error = E.total - fd->energy_initial;
  if (fd->energy_tolerance <= 0 || (std::isfinite((double)error) && std::abs(error) <= fd->energy_tolerance * scale)) PetscFunctionReturn(0);
  if (fd->write_fields && !fields_written) PetscCall(WriteFields(fd, step, t, U));
  PetscCall(OutputClose(fd)); // everything written so far is on disk
  PetscReal speed, X[kDim], x[kDim];
  PetscCall(fastest_node(fd, U, &speed, X, x));
  SETERRQ(comm, PETSC_ERR_NOT_CONVERGED,
          "Energy balance broken at step %" PetscInt_FMT ", t = %.6e s: total energy %.6e J against %.6e J at the start, off by %.3g of the energy that has changed form "
          "(%.4g J, or the largest energy %.4g J if smaller; -fdem_energy_tolerance %g). Fastest node: %.4g m/s at (%.6g, %.6g) m, reference (%.6g, %.6g) m. %s in %s. Try a smaller -ts_dt; "
          "-fdem_energy_tolerance 0 runs on",
          step, (double)t, (double)E.total, (double)fd->energy_initial, (double)(error / scale), (double)fd->energy_exchanged, (double)fd->energy_scale,
          (double)fd->energy_tolerance, (double)speed, (double)x[0], (double)x[1], (double)X[0], (double)X[1], fd->write_fields ? "Fields of this step written" : "History written",
          fd->output_dir);
}

PetscErrorCode OutputMonitor(TS ts, PetscInt step, PetscReal t, Vec U, void *ctx)
{
  FDem               fd = (FDem)ctx;
  MPI_Comm           comm = PetscObjectComm((PetscObject)fd);
  TSConvergedReason  reason;
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_Output, 0, 0, 0, 0));
  PetscCall(OutputOpen(fd));
  PetscCall(TSGetConvergedReason(ts, &reason));
  const bool last = reason != TS_CONVERGED_ITERATING;
  const bool history = step == 0 || step % fd->history_interval == 0 || last;
  const bool progress = fd->progress_interval > 0 && step > 0 && (step % fd->progress_interval == 0 || last);
  bool fields = fd->write_fields && (step == 0 || last);
  if (fd->write_fields && fd->output_interval > 0 && t >= fd->next_output_time * (1 - 1e-12)) {
    fields = true;
    while (fd->next_output_time <= t * (1 + 1e-12)) fd->next_output_time += fd->output_interval;
  }
  while (fd->next_output_index < (PetscInt)fd->output_times.size() && t >= fd->output_times[fd->next_output_index] * (1 - 1e-12)) {
    fields = fd->write_fields;
    fd->next_output_index++;
  }
  FDemEnergies E;
  if (history || progress) PetscCall(FDemComputeEnergies(fd, U, &E));
  if (history) PetscCall(write_rows(fd, step, t, U, E));
  if (fields) PetscCall(WriteFields(fd, step, t, U));
  if (history) PetscCall(check_energy_balance(fd, step, t, U, E, fields));
  if (progress) {
    PetscLogDouble now;
    PetscReal      tmax, dt;
    PetscInt       maxsteps;
    PetscCall(PetscTime(&now));
    PetscCall(TSGetMaxTime(ts, &tmax));
    PetscCall(TSGetMaxSteps(ts, &maxsteps));
    PetscCall(TSGetTimeStep(ts, &dt));
    const double wall = now - fd->wall_start;
    double frac = t / tmax;
    if (maxsteps < PETSC_MAX_INT) frac = std::max(frac, (double)step / maxsteps);
    const double left = frac > 0 ? wall * (1 - frac) / frac : 0;
    PetscCall(PetscPrintf(comm, "step %8" PetscInt_FMT "  t %.4e s  dt %.3e s  KE %.4e  EL %.4e  JE %.4e  FR %.4e  Etot %.6e J  broken %" PetscInt_FMT
                          "  wall %.1f s  left ~%.1f s\n",
                          step, (double)t, (double)dt, (double)E.kinetic, (double)E.elastic, (double)E.joint_elastic, (double)E.fracture_dissipated, (double)E.total,
                          E.broken_joints, wall, left));
  }
  if (last && fd->history) { // rank 0 holds the files; flush so a finished run is complete on disk
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(comm, &rank));
    if (rank == 0) {
      fflush(fd->history);
      if (fd->probes_csv) fflush(fd->probes_csv);
    }
  }
  PetscCall(PetscLogEventEnd(EV_Output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

} // namespace fdem

PetscErrorCode FDemWriteSummary(FDem fd, TS ts)
{
  PetscLogDouble now;
  PetscInt       steps;
  PetscReal      t;
  PetscMPIInt    size;
  MPI_Comm       comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  PetscCall(PetscTime(&now));
  PetscCall(TSGetStepNumber(ts, &steps));
  PetscCall(TSGetTime(ts, &t));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const double wall = now - fd->wall_start;
  const double ns = steps > 0 ? 1e9 * wall / ((double)steps * (double)fd->n_cells_global) : 0;
  PetscCall(PetscPrintf(comm, "Summary: %" PetscInt_FMT " steps to t = %.6e s, %" PetscInt_FMT " elements, %" PetscInt_FMT " joints, %d rank(s)\n", steps, (double)t,
                        fd->n_cells_global, fd->n_joints_global, size));
  PetscCall(PetscPrintf(comm, "Summary: wall time %.3f s, %.1f ns per element per step (%.1f ns x ranks)\n", wall, ns, ns * size));
  if (fd->contact && fd->contact->enabled) {
    const fdem::ContactState &C = *fd->contact;
    PetscInt touching = C.pairs_touching;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &touching, 1, MPIU_INT, MPI_SUM, comm));
    // Every rank searches the same gathered set, so the search count is global.
    PetscCall(PetscPrintf(comm, "Summary: contact detection %" PetscInt_FMT " searches (one per %.0f steps); at the end %" PetscInt_FMT " elements can touch, %" PetscInt_FMT " pairs touch\n",
                          C.searches, C.searches > 0 ? (double)steps / (double)C.searches : 0.0, (PetscInt)C.owner_local.size(), touching));
    // A pair that approaches within the search buffer starts at a depth of
    // about (approach speed x dt); a large first-touch energy means a pair
    // overlapped before contact saw it.
    PetscInt  met = C.first_touches;
    PetscReal met_energy[2] = {C.first_touch_energy, C.first_touch_largest};
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &met, 1, MPIU_INT, MPI_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &met_energy[0], 1, MPIU_REAL, MPIU_SUM, comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &met_energy[1], 1, MPIU_REAL, MPIU_MAX, comm));
    PetscCall(PetscPrintf(comm, "Summary: contact pairs met %" PetscInt_FMT " times, with %.3e J of contact energy at first touch (largest %.3e J; faces of broken joints and corner neighbours they unlinked not counted)\n", met,
                          (double)met_energy[0], (double)met_energy[1]));
  }
  PetscCall(PetscPrintf(comm, "Summary: output in %s/ (history.csv%s%s)\n", fd->output_dir, fd->probes.empty() ? "" : ", probes.csv",
                        fd->write_fields ? ", fields.h5, fields.xdmf, joints.xdmf" : ""));
  PetscFunctionReturn(0);
}
