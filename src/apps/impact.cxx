// impact: FEM-DEM simulation of glass under hard-body impact, a thin driver
// over the FDem library. Every parameter is a PETSc option; e.g.
//   impact -options_file examples/bar-spall/bar-spall.opts
//   impact -help   (lists every option with its default and unit)
#include <fdem/fdem.h>

#include <csignal>

static const char usage[] = "FEM-DEM simulation of glass breaking under hard-body impact.\n"
                           "Give the model with -fdem_mesh and per-region options -fdem_<region>_<property>; time stepping with -ts_*.\n\n";

int main(int argc, char **argv)
{
  FDem      fd;
  TS        ts;
  Vec       U;
  PetscBool help;

  PetscCall(PetscInitialize(&argc, &argv, nullptr, usage));
  PetscCall(PetscOptionsHasHelp(nullptr, &help));
  PetscCall(FDemCreate(PETSC_COMM_WORLD, &fd));
  // SIGINT/SIGTERM stop the run after the step under way with a checkpoint
  // (installed after PetscInitialize, replacing PETSc's handlers for these two).
  PetscCall(FDemCatchSignals(fd));
  PetscCall(FDemSetFromOptions(fd));
  PetscCall(FDemSetUp(fd));
  DM dm;
  PetscCall(FDemGetDM(fd, &dm));
  if (help && !dm) { // -help without a mesh: list the time-stepping options too, then stop
    PetscCall(TSCreate(PETSC_COMM_WORLD, &ts));
    PetscCall(TSSetType(ts, TSFDEMCD)); // the default scheme, as FDemSetUpTS sets it
    PetscCall(TSSetFromOptions(ts));
    PetscCall(TSDestroy(&ts));
    PetscCall(FDemDestroy(&fd));
    PetscCall(PetscFinalize());
    return 0;
  }
  PetscCall(FDemView(fd, PETSC_VIEWER_STDOUT_WORLD));
  PetscCall(TSCreate(PETSC_COMM_WORLD, &ts));
  PetscCall(FDemSetUpTS(fd, ts));
  PetscCall(PetscPushErrorHandler(FDemOptionErrorHandler, nullptr)); // "-ts_dt abc" names its option
  PetscCall(TSSetFromOptions(ts));
  PetscCall(PetscPopErrorHandler());
  PetscCall(FDemCheckTS(fd, ts)); // explicit type, step, end of the run, no misspelt option: refused before anything is written
  PetscCall(FDemCreateState(fd, &U));
  PetscCall(FDemLoadCheckpoint(fd, ts, U)); // -fdem_restart <file>
  PetscCall(TSSolve(ts, U));
  int         signal;
  const char *checkpoint;
  PetscCall(FDemGetStopSignal(fd, &signal, &checkpoint));
  PetscInt step;
  PetscCall(TSGetStepNumber(ts, &step));
  if (signal)
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "Stopped by %s at step %" PetscInt_FMT ": checkpoint %s (continue with -fdem_restart %s)\n", signal == SIGINT ? "SIGINT" : "SIGTERM", step,
                          checkpoint, checkpoint));
  else PetscCall(FDemWriteSummary(fd, ts));
  PetscCall(VecDestroy(&U));
  PetscCall(TSDestroy(&ts));
  PetscCall(FDemDestroy(&fd));
  PetscCall(PetscFinalize());
  return signal ? 128 + signal : 0;
}
