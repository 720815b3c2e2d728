// Configuring a caller's TS (METHOD.md Sec. 2): RHS, default scheme, the
// time-step check, damage commit and energy accounting once per accepted step.
#include "contact/contact_assembly.hh"
#include "core/fdem_impl.hh"

#include <petsc/private/tsimpl.h>

using namespace fdem;

static PetscErrorCode rhs_callback(TS ts, PetscReal t, Vec U, Vec G, void *ctx)
{
  FDem fd = (FDem)ctx;
  PetscFunctionBeginUser;
  PetscCall(FDemComputeRHS(fd, t, U, G));
  if (!fd->have_prev_power) { // the first evaluation is at the initial state for every scheme
    fd->prev_damping_power  = fd->last_damping_power;
    fd->prev_external_power = fd->last_external_power;
    fd->have_prev_power     = PETSC_TRUE;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode get_fdem(TS ts, FDem *fd)
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectQuery((PetscObject)ts, "FDem", (PetscObject *)fd));
  PetscCheck(*fd, PetscObjectComm((PetscObject)ts), PETSC_ERR_ARG_WRONGSTATE, "This TS was not configured by FDemSetUpTS()");
  PetscFunctionReturn(0);
}

// Refuse a step above the critical one (METHOD Sec. 2) unless -fdem_allow_unstable_dt.
static PetscErrorCode pre_step(TS ts)
{
  FDem      fd;
  PetscReal dt;
  PetscFunctionBeginUser;
  PetscCall(get_fdem(ts, &fd));
  PetscCall(TSGetTimeStep(ts, &dt));
  if (dt > fd->critical_dt * (1 + 1e-12)) {
    char courant[128];
    PetscCall(DescribeCourantEstimates(fd, courant, sizeof courant));
    PetscCheck(fd->allow_unstable_dt, PetscObjectComm((PetscObject)ts), PETSC_ERR_USER_INPUT,
               "-ts_dt %g s exceeds the critical time step %g s of this model (Courant estimates: %s): give -ts_dt %.3g or smaller%s, or "
               "-fdem_allow_unstable_dt to run anyway",
               (double)dt, (double)fd->critical_dt, courant, (double)fd->critical_dt, fd->n_joints_global > 0 ? ", a lower joint penalty" : "");
    if (!fd->warned_dt) {
      PetscCall(PetscPrintf(PetscObjectComm((PetscObject)ts), "WARNING: -ts_dt %g s exceeds the critical time step %g s (-fdem_allow_unstable_dt given)\n",
                            (double)dt, (double)fd->critical_dt));
      fd->warned_dt = PETSC_TRUE;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FDemPostStep(TS ts)
{
  FDem      fd;
  PetscReal t, tprev;
  PetscBool cd;
  Vec       U;
  PetscFunctionBeginUser;
  PetscCall(get_fdem(ts, &fd));
  PetscCall(TSGetTime(ts, &t));
  PetscCall(TSGetPrevTime(ts, &tprev));
  PetscCall(TSGetSolution(ts, &U));
  PetscCall(PetscObjectTypeCompare((PetscObject)ts, TSFDEMCD, &cd));
  // Central differences evaluated the forces at the new positions already; other
  // schemes' last evaluation was a stage: evaluate the powers at the accepted state.
  if (!cd && (fd->has_damping || fd->has_power || (fd->contact && fd->contact->enabled))) PetscCall(FDemComputeRHS(fd, t, U, fd->Gwork));
  if (cd && fd->external_force && fd->Fext) {
    // The last evaluation saw the half-step velocity; the host's power is
    // f(n+1) . v(n+1), so the trapezoidal work is exact for a constant force.
    const PetscScalar *fe, *u;
    PetscReal          P = 0;
    PetscCall(VecGetArrayRead(fd->Fext, &fe));
    PetscCall(VecGetArrayRead(U, &u));
    for (size_t p = 0; p < fd->gpoint_off.size(); ++p) {
      const PetscInt o = fd->gpoint_off[p], n = fd->gpoint_n[p];
      for (PetscInt i = 0; i < n; ++i) P += fe[o + i] * u[o + n + i];
    }
    PetscCall(VecRestoreArrayRead(U, &u));
    PetscCall(VecRestoreArrayRead(fd->Fext, &fe));
    fd->last_external_power += P - fd->last_user_power;
    fd->last_user_power = P;
  }
  const PetscReal h = t - tprev;
  fd->damping_dissipated += 0.5 * h * (fd->prev_damping_power + fd->last_damping_power);
  fd->external_work += 0.5 * h * (fd->prev_external_power + fd->last_external_power);
  fd->prev_damping_power  = fd->last_damping_power;
  fd->prev_external_power = fd->last_external_power;
  if (fd->contact && fd->contact->enabled) { // friction power <= 0: dissipation
    fd->friction_dissipated -= 0.5 * h * (fd->prev_friction_power + fd->contact->friction_power);
    fd->prev_friction_power = fd->contact->friction_power;
  }
  PetscCall(CommitDamage(fd, U, cd || fd->has_damping || fd->has_power || (fd->contact && fd->contact->enabled))); // the last RHS saw these positions
  PetscCall(CheckStopSignal(fd, ts)); // SIGINT/SIGTERM (FDemCatchSignals): stop here with a checkpoint
  PetscFunctionReturn(0);
}

static PetscErrorCode post_step(TS ts)
{
  PetscFunctionBeginUser;
  PetscCall(FDemPostStep(ts));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemSetUpTS(FDem fd, TS ts)
{
  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(fd, FDEM_CLASSID, 1);
  PetscCall(FDemSetUp(fd));
  PetscCheck(fd->dm, PetscObjectComm((PetscObject)fd), PETSC_ERR_ARG_WRONGSTATE, "FDemSetUpTS: no mesh (give -fdem_mesh)");
  PetscCall(PetscObjectCompose((PetscObject)ts, "FDem", (PetscObject)fd));
  PetscCall(TSSetDM(ts, fd->dm));
  PetscCall(TSSetProblemType(ts, TS_NONLINEAR));
  PetscCall(TSSetType(ts, TSFDEMCD));
  PetscCall(TSSetRHSFunction(ts, nullptr, rhs_callback, fd));
  PetscCall(TSSetExactFinalTime(ts, TS_EXACTFINALTIME_STEPOVER));
  PetscCall(TSSetTimeStep(ts, DefaultTimeStepFraction(fd, nullptr) * fd->critical_dt));
  PetscCall(TSSetPreStep(ts, pre_step));
  PetscCall(TSSetPostStep(ts, post_step));
  PetscCall(TSMonitorSet(ts, OutputMonitor, fd, nullptr));
  PetscCall(VecDestroy(&fd->Gwork));
  PetscCall(DMCreateGlobalVector(fd->dm, &fd->Gwork));
  fd->has_damping = PETSC_FALSE;
  for (auto &r : fd->regions) fd->has_damping = (PetscBool)(fd->has_damping || r.viscosity > 0);
  fd->has_power = (PetscBool)(fd->external_force != nullptr);
  for (auto &b : fd->boundaries) fd->has_power = (PetscBool)(fd->has_power || b.kind == BoundaryKind::velocity);
  PetscFunctionReturn(0);
}
