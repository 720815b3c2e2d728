// FDem object: package registration, create/destroy, options, set-up, view.
#include "contact/contact_assembly.hh"
#include "core/fdem_impl.hh"
#include "timestepping/arkode.hh"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

PetscClassId FDEM_CLASSID = 0;

namespace fdem {
PetscLogEvent EV_SetUp, EV_Mesh, EV_Element, EV_Joint, EV_Commit, EV_Output, EV_Contact, EV_Detect, EV_RHS;
PetscLogStage STAGE_SetUp, STAGE_Run;
PetscErrorCode FDemComputeEnergiesImpl(FDem, Vec, FDemEnergies *);
} // namespace fdem

using namespace fdem;

static PetscBool FDemPackageInitialized = PETSC_FALSE;

static PetscErrorCode FDemFinalizePackage(void)
{
  PetscFunctionBeginUser;
  FDemPackageInitialized = PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode FDemInitializePackage(void)
{
  PetscFunctionBeginUser;
  if (FDemPackageInitialized) PetscFunctionReturn(0);
  FDemPackageInitialized = PETSC_TRUE;
  PetscCall(PetscClassIdRegister("FEM-DEM model", &FDEM_CLASSID));
  PetscCall(PetscLogEventRegister("FDemSetUp", FDEM_CLASSID, &EV_SetUp));
  PetscCall(PetscLogEventRegister("FDemMesh", FDEM_CLASSID, &EV_Mesh));
  PetscCall(PetscLogEventRegister("FDemRHS", FDEM_CLASSID, &EV_RHS));
  PetscCall(PetscLogEventRegister("FDemElements", FDEM_CLASSID, &EV_Element));
  PetscCall(PetscLogEventRegister("FDemJoints", FDEM_CLASSID, &EV_Joint));
  PetscCall(PetscLogEventRegister("FDemDamageCommit", FDEM_CLASSID, &EV_Commit));
  PetscCall(PetscLogEventRegister("FDemContact", FDEM_CLASSID, &EV_Contact));
  PetscCall(PetscLogEventRegister("FDemDetection", FDEM_CLASSID, &EV_Detect));
  PetscCall(PetscLogEventRegister("FDemOutput", FDEM_CLASSID, &EV_Output));
  PetscCall(PetscLogStageRegister("FDem set-up", &STAGE_SetUp));
  PetscCall(PetscLogStageRegister("FDem time loop", &STAGE_Run));
  PetscCall(RegisterCentralDifference());
  PetscCall(RegisterArkode());
  PetscCall(PetscRegisterFinalize(FDemFinalizePackage));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemCreate(MPI_Comm comm, FDem *out)
{
  FDem fd;
  PetscFunctionBeginUser;
  PetscValidPointer(out, 2);
  PetscCall(FDemInitializePackage());
  PetscCall(PetscHeaderCreate(fd, FDEM_CLASSID, "FDem", "FEM-DEM model", "FDem", comm, FDemDestroy, FDemView));
  // PetscHeaderCreate allocates plain zeroed memory: construct the C++ members
  // in place and put the PETSc header back (FDemDestroy runs the destructor).
  const _p_PetscObject hdr = fd->hdr;
  const _FDemOps       ops = fd->ops[0];
  new (fd) _p_FDem();
  fd->hdr = hdr;
  fd->ops[0] = ops;
  *out    = fd;
  PetscFunctionReturn(0);
}

PetscErrorCode FDemDestroy(FDem *fd)
{
  PetscFunctionBeginUser;
  if (!fd || !*fd) PetscFunctionReturn(0);
  PetscValidHeaderSpecific(*fd, FDEM_CLASSID, 1);
  if (--((PetscObject)(*fd))->refct > 0) {
    *fd = nullptr;
    PetscFunctionReturn(0);
  }
  PetscCall(OutputClose(*fd));
  if ((*fd)->signal_request != MPI_REQUEST_NULL) PetscCallMPI(MPI_Wait(&(*fd)->signal_request, MPI_STATUS_IGNORE));
  PetscCall(VecDestroy(&(*fd)->restart_rhs));
  PetscCall(VecDestroy(&(*fd)->mass));
  PetscCall(VecDestroy(&(*fd)->Uloc));
  PetscCall(VecDestroy(&(*fd)->Floc));
  PetscCall(VecDestroy(&(*fd)->Fglob));
  PetscCall(VecDestroy(&(*fd)->U_initial));
  PetscCall(VecDestroy(&(*fd)->Gwork));
  PetscCall(VecDestroy(&(*fd)->Fext));
  PetscCall(PetscSectionDestroy(&(*fd)->interlayer.section));
  PetscCall(DMDestroy(&(*fd)->dm));
  PetscCall(ContactDestroy(*fd));
  (*fd)->~_p_FDem();
  PetscCall(PetscHeaderDestroy(fd));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemSetOptionsPrefix(FDem fd, const char p[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectSetOptionsPrefix((PetscObject)fd, p));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemAppendOptionsPrefix(FDem fd, const char p[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectAppendOptionsPrefix((PetscObject)fd, p));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemGetOptionsPrefix(FDem fd, const char *p[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)fd, p));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemSetMeshFile(FDem fd, const char file[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(fd->mesh_file, file, sizeof fd->mesh_file));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemSetDM(FDem fd, DM dm)
{
  PetscFunctionBeginUser;
  PetscCheck(!fd->setup_called, PetscObjectComm((PetscObject)fd), PETSC_ERR_ARG_WRONGSTATE, "FDemSetDM must come before FDemSetUp");
  PetscCall(PetscObjectReference((PetscObject)dm));
  PetscCall(DMDestroy(&fd->dm));
  fd->dm = dm;
  PetscFunctionReturn(0);
}

PetscErrorCode FDemGetDM(FDem fd, DM *dm)
{
  PetscFunctionBeginUser;
  *dm = fd->dm;
  PetscFunctionReturn(0);
}

namespace fdem {

PetscErrorCode CheckRealOption(MPI_Comm comm, const char opt[], PetscReal value, bool in_range, const char range[])
{
  PetscFunctionBeginUser;
  char given[32];
  snprintf(given, sizeof given, "%g", (double)value); // as the user wrote it: "inf", "nan", "0" (PETSc's %g prints "inf.")
  PetscCheck(std::isfinite((double)value) && in_range, comm, PETSC_ERR_USER_INPUT, "%s %s is not a valid value: it must be %s", opt, given, range);
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsRealVector(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal values[], PetscInt count,
                                 const char *components, PetscBool *set, PetscInt min_count, PetscInt *n_given)
{
  if (min_count < 0) min_count = count;
  PetscReal given[16];
  PetscInt  n = count;
  PetscBool flg;
  MPI_Comm  comm = PetscOptionsObject->comm;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsRealArray(opt, text, man, values, &n, &flg)); // registers the option for -help with its default
  if (set) *set = flg;
  if (!flg) PetscFunctionReturn(0);
  // PETSc reads at most `count` values and ignores the rest: count them with a larger buffer.
  n = 16;
  PetscCall(PetscOptionsGetRealArray(PetscOptionsObject->options, PetscOptionsObject->prefix, opt, given, &n, nullptr));
  if (min_count == count) PetscCheck(n == count, comm, PETSC_ERR_USER_INPUT, "%s has %" PetscInt_FMT " component(s): give exactly %" PetscInt_FMT " (%s)", opt, n, count, components);
  else
    PetscCheck(n >= min_count && n <= count, comm, PETSC_ERR_USER_INPUT, "%s has %" PetscInt_FMT " component(s): give exactly %" PetscInt_FMT " or, on a 3D mesh, exactly %" PetscInt_FMT " (%s)",
               opt, n, min_count, count, components);
  if (n_given) *n_given = n;
  for (PetscInt i = 0; i < n; ++i)
    PetscCheck(std::isfinite((double)given[i]), comm, PETSC_ERR_USER_INPUT, "%s: component %" PetscInt_FMT " is %s, not a finite number", opt, i + 1,
               std::isnan((double)given[i]) ? "nan" : "infinite");
  PetscFunctionReturn(0);
}

PetscErrorCode OptionsRealList(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], std::vector<PetscReal> *values, PetscBool *set)
{
  const char *raw   = nullptr;
  PetscBool   found = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsFindPair(PetscOptionsObject->options, PetscOptionsObject->prefix, opt, &raw, &found));
  PetscInt count = 1;
  for (const char *c = raw; found && c && *c; ++c) count += *c == ',';
  std::vector<PetscReal> given(std::max<size_t>(values->size(), count));
  std::copy(values->begin(), values->end(), given.begin());
  PetscInt n = found ? count : (PetscInt)values->size();
  PetscCall(PetscOptionsRealArray(opt, text, man, given.data(), &n, set)); // also registers it for -help
  if (*set) values->assign(given.begin(), given.begin() + n);
  PetscFunctionReturn(0);
}

PetscErrorCode CheckListCapacity(MPI_Comm comm, const char opt[], PetscInt n, PetscInt capacity)
{
  PetscFunctionBeginUser;
  PetscCheck(n < capacity, comm, PETSC_ERR_USER_INPUT, "%s has %" PetscInt_FMT " or more entries: at most %" PetscInt_FMT " are read", opt, n, capacity - 1);
  PetscFunctionReturn(0);
}

} // namespace fdem

// PETSc's "Input string abc has no numeric value" names no option: find the
// options holding that value and say which (the rest is PETSc's traceback).
PetscErrorCode FDemOptionErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  std::string text = mess ? mess : "";
  const char *kinds[][2] = {{"Input string ", " has no numeric value"}, {"Input string ", " has no integer value"}, {"Unknown logical value: ", ""}};
  for (int i = 0; i < 3; ++i) {
    const char *const *k = kinds[i];
    const size_t a = text.find(k[0]), b = k[1][0] ? text.find(k[1]) : text.size();
    if (p != PETSC_ERROR_INITIAL || a != 0 || b == std::string::npos || b <= strlen(k[0])) continue;
    const std::string bad = text.substr(strlen(k[0]), b - strlen(k[0]));
    char *all = nullptr;
    if (PetscOptionsGetAll(nullptr, &all) || !all) break;
    // "-name value -name value ...": an option whose value (or a comma-separated component of it) is the bad string
    std::istringstream is(all);
    std::string tok, name, found;
    while (is >> tok) {
      if (tok[0] == '-' && !std::isdigit((unsigned char)tok[1]) && tok[1] != '.') {
        name = tok;
        continue;
      }
      std::istringstream parts(tok);
      std::string part;
      bool hit = false;
      while (std::getline(parts, part, ',')) hit = hit || part == bad;
      if (hit && !name.empty()) found += (found.empty() ? "" : ", ") + name + " " + tok;
    }
    PetscFree(all);
    if (found.empty()) break;
    text = "Option " + found + ": '" + bad + "' is not " + (i == 0 ? "a number" : i == 1 ? "an integer" : "true or false (or 1, 0, yes, no)");
    break;
  }
  return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, text.empty() && !mess ? nullptr : text.c_str(), ctx);
}

PetscErrorCode FDemSetFromOptions(FDem fd)
{
  PetscBool set;
  char     *names[32];
  PetscInt  n = 32;
  MPI_Comm  comm = PetscObjectComm((PetscObject)fd);

  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(fd, FDEM_CLASSID, 1);
  PetscCall(PetscPushErrorHandler(FDemOptionErrorHandler, nullptr));
  PetscObjectOptionsBegin((PetscObject)fd);
  PetscCall(PetscOptionsString("-fdem_mesh", "Mesh: gmsh .geo (meshed at set-up) or .msh file", "FDemSetMeshFile", fd->mesh_file, fd->mesh_file, sizeof fd->mesh_file, nullptr));
  PetscCall(PetscOptionsReal("-fdem_mesh_size_factor", "Scale every mesh size of a .geo (gmsh Mesh.MeshSizeFactor) (-)", "FDemSetUp", fd->mesh_size_factor, &fd->mesh_size_factor, nullptr));
  PetscCall(CheckRealOption(comm, "-fdem_mesh_size_factor", fd->mesh_size_factor, fd->mesh_size_factor > 0, "positive"));
  PetscCall(PetscOptionsReal("-fdem_mesh_size_max", "Largest element size of a .geo, 0: as the file says (m)", "FDemSetUp", fd->mesh_size_max, &fd->mesh_size_max, nullptr));
  PetscCall(CheckRealOption(comm, "-fdem_mesh_size_max", fd->mesh_size_max, fd->mesh_size_max >= 0, ">= 0 (m; 0: as the file says)"));
  {
    char    *kv[32];
    PetscInt nkv = 32;
    PetscCall(PetscOptionsStringArray("-fdem_mesh_parameters", "name=value,...: values of the .geo's DefineConstant parameters", "FDemSetUp", kv, &nkv, &set));
    if (set) PetscCall(CheckListCapacity(comm, "-fdem_mesh_parameters", nkv, 32));
    if (set) {
      fd->mesh_parameters.clear();
      for (PetscInt i = 0; i < nkv; ++i) {
        fd->mesh_parameters.push_back(kv[i]);
        PetscCall(PetscFree(kv[i]));
      }
    }
  }
  PetscCall(PetscOptionsBool("-fdem_plane_strain", "2D plane strain instead of plane stress", "FDemSetUp", fd->plane_strain, &fd->plane_strain, nullptr));
  PetscCall(PetscOptionsReal("-fdem_thickness", "Out-of-plane thickness t of the 2D model (m)", "FDemSetUp", fd->thickness, &fd->thickness, nullptr));
  PetscCall(CheckRealOption(comm, "-fdem_thickness", fd->thickness, fd->thickness > 0, "positive (m)"));
  // Vectors read before the mesh: 2 or 3 components, checked against the mesh's dimension at set-up.
  PetscCall(OptionsRealVector(PetscOptionsObject, "-fdem_gravity", "Gravity acceleration gx,gy (gx,gy,gz on a 3D mesh) (m/s^2)", "FDemSetUp", fd->gravity, 3, "gx,gy or gx,gy,gz in m/s^2",
                              nullptr, 2, &fd->gravity_components));
  PetscCall(PetscOptionsReal("-fdem_softening_a", "Default softening curve a of z(D) for every region (-)", "FDemSetUp", fd->softening.a, &fd->softening.a, nullptr));
  PetscCall(PetscOptionsReal("-fdem_softening_b", "Default softening curve b of z(D) (-)", "FDemSetUp", fd->softening.b, &fd->softening.b, nullptr));
  PetscCall(PetscOptionsReal("-fdem_softening_c", "Default softening curve c of z(D) (-)", "FDemSetUp", fd->softening.c, &fd->softening.c, nullptr));
  PetscCall(CheckRealOption(comm, "-fdem_softening_a", fd->softening.a, true, "a finite number"));
  PetscCall(CheckRealOption(comm, "-fdem_softening_b", fd->softening.b, true, "a finite number"));
  PetscCall(CheckRealOption(comm, "-fdem_softening_c", fd->softening.c, true, "a finite number"));
  PetscCall(PetscOptionsBool("-fdem_allow_unstable_dt", "Run even if -ts_dt exceeds the estimated critical time step (warns instead)", "FDemSetUpTS", fd->allow_unstable_dt, &fd->allow_unstable_dt, nullptr));
  PetscCall(PetscOptionsBool("-fdem_allow_unused_options", "Run even if an option given is read by nothing (a misspelling): warn instead of stopping at the start", "FDemCheckTS",
                             fd->allow_unused_options, &fd->allow_unused_options, nullptr));
  PetscCall(PetscOptionsInt("-fdem_critical_dt_iterations", "Most Lanczos iterations for the critical time step (each one force evaluation)", "FDemSetUp", fd->critical_dt_max_iterations, &fd->critical_dt_max_iterations, nullptr));
  PetscCheck(fd->critical_dt_max_iterations >= 1, comm, PETSC_ERR_USER_INPUT, "-fdem_critical_dt_iterations %" PetscInt_FMT " is not a valid value: the critical time step needs at least 1 Lanczos iteration (default 1000)",
             fd->critical_dt_max_iterations);
  PetscCall(PetscOptionsReal("-fdem_dt_fraction", "Time step as a fraction of the estimated critical step, when -ts_dt is not given; 0 (default): 0.35 if joints can break, else 0.9 (-)",
                             "FDemSetUpTS", fd->dt_fraction, &fd->dt_fraction, &set));
  if (set) PetscCall(CheckRealOption(comm, "-fdem_dt_fraction", fd->dt_fraction, fd->dt_fraction > 0, "positive"));
  PetscCall(PetscOptionsString("-fdem_output_dir", "Directory for history.csv, probes.csv, fields.h5/.xdmf", "FDemSetUp", fd->output_dir, fd->output_dir, sizeof fd->output_dir, nullptr));
  PetscCall(PetscOptionsInt("-fdem_history_interval", "Steps between rows of history.csv and probes.csv", "FDemSetUpTS", fd->history_interval, &fd->history_interval, nullptr));
  PetscCheck(fd->history_interval > 0, comm, PETSC_ERR_USER_INPUT, "-fdem_history_interval %" PetscInt_FMT " is not a valid value: it must be a positive number of steps", fd->history_interval);
  PetscCall(PetscOptionsInt("-fdem_progress_interval", "Steps between progress lines (0: none)", "FDemSetUpTS", fd->progress_interval, &fd->progress_interval, nullptr));
  PetscCheck(fd->progress_interval >= 0, comm, PETSC_ERR_USER_INPUT, "-fdem_progress_interval %" PetscInt_FMT " is not a valid value: it must be >= 0 steps (0: no progress lines)", fd->progress_interval);
  PetscCall(PetscOptionsReal("-fdem_energy_tolerance",
                             "Stop with an error (fields written) when the total energy departs from its initial value by this fraction of the energy that has changed form "
                             "(or of the largest energy seen, if smaller), checked at history rows; 0: never (-)",
                             "FDemSetUpTS", fd->energy_tolerance, &fd->energy_tolerance, nullptr));
  PetscCall(CheckRealOption(comm, "-fdem_energy_tolerance", fd->energy_tolerance, fd->energy_tolerance >= 0, ">= 0 (0: no check)"));
  PetscCall(PetscOptionsReal("-fdem_output_interval", "Time between field outputs to fields.h5, 0: first and last step only (s)", "FDemSetUpTS", fd->output_interval, &fd->output_interval, nullptr));
  PetscCall(CheckRealOption(comm, "-fdem_output_interval", fd->output_interval, fd->output_interval >= 0, ">= 0 (s; 0: first and last step only)"));
  {
    std::vector<PetscReal> times;
    PetscCall(OptionsRealList(PetscOptionsObject, "-fdem_output_times", "Times of field outputs t1,t2,... (s), besides -fdem_output_interval", "FDemSetUpTS", &times, &set));
    if (set) {
      for (PetscReal t : times) PetscCall(CheckRealOption(comm, "-fdem_output_times", t, t >= 0, "a list of times >= 0 (s)"));
      fd->output_times = times;
    }
  }
  PetscCall(PetscOptionsBool("-fdem_write_fields", "Write fields.h5 (off: CSV files only)", "FDemSetUpTS", fd->write_fields, &fd->write_fields, nullptr));
  PetscCall(PetscOptionsInt("-fdem_output_compression", "Deflate level 0-9 of the datasets of fields.h5 (0: none; the default 1 is fast and stores about a third, higher levels gain 2% more, docs/OUTPUT.md)", "FDemSetUpTS",
                            fd->output_compression, &fd->output_compression, nullptr));
  PetscCheck(fd->output_compression >= 0 && fd->output_compression <= 9, comm, PETSC_ERR_USER_INPUT,
             "-fdem_output_compression %" PetscInt_FMT " is not a valid value: give a deflate level from 0 (none) to 9", fd->output_compression);
  PetscCall(ContactSetFromOptions(fd, PetscOptionsObject));
  PetscCall(CheckpointSetFromOptions(fd, PetscOptionsObject));
  PetscCall(PetscOptionsStringArray("-fdem_probes", "Names of probe points; each needs -fdem_probe_<name> x,y", "FDemSetUp", names, &n, &set));
  if (set) PetscCall(CheckListCapacity(comm, "-fdem_probes", n, 32));
  if (set) {
    fd->probes.clear();
    for (PetscInt i = 0; i < n; ++i) {
      Probe p;
      p.name = names[i];
      for (const Probe &q : fd->probes)
        PetscCheck(q.name != p.name, comm, PETSC_ERR_USER_INPUT, "-fdem_probes names probe '%s' twice: give each probe once", names[i]);
      char opt[256];
      PetscCall(PetscSNPrintf(opt, sizeof opt, "-fdem_probe_%s", names[i]));
      PetscCall(OptionsRealVector(PetscOptionsObject, opt, "Reference position x,y (x,y,z on a 3D mesh) of the probe (m)", "FDemSetUp", p.X, 3, "x,y or x,y,z in m", &set, 2,
                                  &p.components));
      PetscCheck(set, comm, PETSC_ERR_USER_INPUT, "Probe '%s' (in -fdem_probes) needs %s x,y (x,y,z on a 3D mesh)", names[i], opt);
      fd->probes.push_back(p);
      PetscCall(PetscFree(names[i]));
    }
  }
  PetscOptionsEnd();
  PetscCall(PetscPopErrorHandler());
  PetscFunctionReturn(0);
}

namespace {

// Lumped mass (METHOD Sec. 2): rho V/(d+1) per node of every owned element,
// summed over ranks into the global vector (a shared vertex gets all its cells).
PetscErrorCode compute_mass(FDem fd)
{
  Vec          ml;
  PetscScalar *m;
  PetscFunctionBeginUser;
  PetscCall(DMCreateGlobalVector(fd->dm, &fd->mass));
  PetscCall(DMGetLocalVector(fd->dm, &ml));
  PetscCall(VecZeroEntries(ml));
  PetscCall(VecGetArray(ml, &m));
  const PetscInt dim = fd->dim;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) {
    const PetscReal me = fd->regions[fd->elem_region[e]].density * fd->elem_volume[e] / (dim + 1);
    for (int k = 0; k <= dim; ++k) {
      const PetscInt n = fd->elem_nodes[(dim + 1) * e + k];
      for (int d = 0; d < dim; ++d) {
        m[fd->node_u[n] + d] += me;
        m[fd->node_v[n] + d] += me;
      }
    }
  }
  PetscCall(VecRestoreArray(ml, &m));
  PetscCall(VecZeroEntries(fd->mass));
  PetscCall(DMLocalToGlobal(fd->dm, ml, ADD_VALUES, fd->mass));
  PetscCall(DMRestoreLocalVector(fd->dm, &ml));
  PetscCall(PetscObjectSetName((PetscObject)fd->mass, "lumped_mass"));
  PetscFunctionReturn(0);
}

// Smallest altitude of element e in the reference configuration (its Courant length).
template <int dim> PetscReal smallest_altitude_of(FDem fd, PetscInt e)
{
  kernels::NodeMat<dim> X;
  for (int k = 0; k <= dim; ++k)
    for (int d = 0; d < dim; ++d) X(d, k) = fd->node_X[dim * fd->elem_nodes[(dim + 1) * e + k] + d];
  return kernels::smallest_altitude<dim>(X);
}

// Courant-type estimates reported beside the critical step: elements alone
// dt = h/c (h the smallest altitude), joints alone 2/omega with the joint
// springs k = (p/h_j) * area on each node, sum k (1/m_i + 1/m_j) (Gershgorin).
PetscErrorCode courant_estimates(FDem fd)
{
  Vec                ml;
  const PetscScalar *m;
  PetscFunctionBeginUser;
  PetscCall(DMGetLocalVector(fd->dm, &ml));
  PetscCall(DMGlobalToLocal(fd->dm, fd->mass, INSERT_VALUES, ml));
  PetscCall(VecGetArrayRead(ml, &m));
  const PetscInt     nn = (PetscInt)fd->node_u.size();
  std::vector<PetscReal> omega2_joint(nn, 0.0);
  const Joints &J = fd->joints;
  for (PetscInt j = 0; j < J.size(); ++j) {
    if (!J.owned[j]) continue; // the other copy is counted by the face's owner
    const PetscReal k = J.scales[j].stiffness * J.area[j];
    for (int i = 0; i < fd->dim; ++i) {
      const PetscInt a = J.nodes[2 * fd->dim * j + i], b = J.nodes[2 * fd->dim * j + fd->dim + i];
      const PetscReal w = k * (1.0 / m[fd->node_u[a]] + 1.0 / m[fd->node_u[b]]);
      omega2_joint[a] += w;
      omega2_joint[b] += w;
    }
  }
  // A ghost node's springs are computed by the neighbour rank; the element
  // bound below uses owned elements only, whose nodes all have their joints here
  // except those across a rank boundary: sum them through the state layout.
  Vec wl, wg;
  PetscScalar *wa;
  PetscCall(DMGetLocalVector(fd->dm, &wl));
  PetscCall(DMGetGlobalVector(fd->dm, &wg));
  PetscCall(VecZeroEntries(wl));
  PetscCall(VecGetArray(wl, &wa));
  for (PetscInt n = 0; n < nn; ++n) wa[fd->node_u[n]] = omega2_joint[n];
  PetscCall(VecRestoreArray(wl, &wa));
  PetscCall(VecZeroEntries(wg));
  PetscCall(DMLocalToGlobal(fd->dm, wl, ADD_VALUES, wg));
  PetscCall(DMGlobalToLocal(fd->dm, wg, INSERT_VALUES, wl));
  const PetscScalar *wr;
  PetscCall(VecGetArrayRead(wl, &wr));
  PetscReal dt = PETSC_MAX_REAL, dte = PETSC_MAX_REAL, dtj = PETSC_MAX_REAL;
  const PetscInt dim = fd->dim;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) {
    PetscReal wj = 0, h;
    for (int k = 0; k <= dim; ++k) wj = std::max(wj, (PetscReal)wr[fd->node_u[fd->elem_nodes[(dim + 1) * e + k]]]);
    if (dim == 3) h = smallest_altitude_of<3>(fd, e);
    else h = smallest_altitude_of<2>(fd, e);
    const Region &r   = fd->regions[fd->elem_region[e]];
    const PetscReal c = r.material == Material::neo_hookean ? kernels::interlayer_p_wave_speed(r.interlayer, r.density) : kernels::p_wave_speed(r.elastic, r.density);
    const PetscReal we = 4.0 * c * c / (h * h);
    dte = std::min(dte, h / c);
    if (wj > 0) dtj = std::min(dtj, 2.0 / std::sqrt(wj));
    dt = std::min(dt, 2.0 / std::sqrt(we + wj));
  }
  PetscCall(VecRestoreArrayRead(wl, &wr));
  PetscCall(DMRestoreLocalVector(fd->dm, &wl));
  PetscCall(DMRestoreGlobalVector(fd->dm, &wg));
  PetscCall(VecRestoreArrayRead(ml, &m));
  PetscCall(DMRestoreLocalVector(fd->dm, &ml));
  PetscReal loc[3] = {dt, dte, dtj}, glob[3];
  PetscCall(MPIU_Allreduce(loc, glob, 3, MPIU_REAL, MPIU_MIN, PetscObjectComm((PetscObject)fd)));
  fd->critical_dt_element = glob[1];
  fd->critical_dt_joint   = glob[2];
  PetscFunctionReturn(0);
}

// Every fdem_ option given must have been read: a misspelt property or an
// unknown region name is an error, not silently ignored.
PetscErrorCode check_unused_options(FDem fd)
{
  PetscInt    N;
  char      **names, **values;
  const char *prefix;
  MPI_Comm    comm = PetscObjectComm((PetscObject)fd);

  PetscFunctionBeginUser;
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)fd, &prefix));
  std::string want = std::string(prefix ? prefix : "") + "fdem_";
  PetscCall(PetscOptionsLeftGet(((PetscObject)fd)->options, &N, &names, &values));
  std::string bad;
  for (PetscInt i = 0; i < N; ++i)
    if (!strncmp(names[i], want.c_str(), want.size())) bad += std::string(" -") + names[i];
  PetscCall(PetscOptionsLeftRestore(((PetscObject)fd)->options, &N, &names, &values));
  if (!bad.empty()) {
    std::string known;
    for (auto &r : fd->regions) known += " " + r.name;
    for (auto &b : fd->boundaries) known += " " + b.name;
    PetscCheck(fd->allow_unused_options, comm, PETSC_ERR_USER_INPUT,
               "Unknown option(s)%s: no such option, or no region/boundary of that name in %s (physical names as options spell them, spaces become underscores:%s); see -help",
               bad.c_str(), fd->mesh_file, known.c_str());
    PetscCall(PetscPrintf(comm, "WARNING: unknown option(s)%s (-fdem_allow_unused_options given)\n", bad.c_str()));
  }
  PetscFunctionReturn(0);
}

} // namespace

namespace {

// Region and boundary names of a caller's DM (FDemSetDM): the values of its
// "Cell Sets" and "Face Sets" labels (gmsh physical tags, as DMPlex imports
// them). A value v is named after a label holding exactly that stratum if the
// DM has one (-dm_plex_gmsh_use_regions makes one per physical name), else
// "cells<v>" / "faces<v>".
PetscErrorCode names_of_label(DM dm, const char *label, const char *prefix, std::vector<std::pair<int, std::string>> *names)
{
  DMLabel         l;
  IS              vis;
  const PetscInt *vals;
  PetscInt        nv, nlabels;
  PetscFunctionBeginUser;
  PetscCall(DMGetLabel(dm, label, &l));
  if (!l) PetscFunctionReturn(0);
  PetscCall(DMLabelGetValueIS(l, &vis));
  PetscCall(ISGetLocalSize(vis, &nv));
  PetscCall(ISGetIndices(vis, &vals));
  PetscCall(DMGetNumLabels(dm, &nlabels));
  for (PetscInt i = 0; i < nv; ++i) {
    std::string name = std::string(prefix) + std::to_string(vals[i]);
    PetscInt    n0;
    PetscCall(DMLabelGetStratumSize(l, vals[i], &n0));
    for (PetscInt k = 0; k < nlabels; ++k) {
      const char *lname;
      DMLabel     other;
      PetscInt    n1;
      PetscCall(DMGetLabelName(dm, k, &lname));
      if (!strcmp(lname, label) || !strcmp(lname, "depth") || !strcmp(lname, "celltype") || strstr(lname, " Sets")) continue;
      PetscCall(DMGetLabelByNum(dm, k, &other));
      PetscCall(DMLabelGetStratumSize(other, vals[i], &n1));
      if (n1 == n0 && n0 > 0) name = lname;
    }
    names->push_back({(int)vals[i], name});
  }
  PetscCall(ISRestoreIndices(vis, &vals));
  PetscCall(ISDestroy(&vis));
  PetscFunctionReturn(0);
}

PetscErrorCode NamesFromDM(FDem fd, std::vector<std::pair<int, std::string>> *cells, std::vector<std::pair<int, std::string>> *faces)
{
  PetscInt dim;
  PetscFunctionBeginUser;
  PetscCall(DMGetDimension(fd->dm, &dim));
  PetscCheck(dim == 2 || dim == 3, PetscObjectComm((PetscObject)fd), PETSC_ERR_SUP, "FDemSetDM: the DM is %" PetscInt_FMT "D; FDem assembles triangles (2D) and tetrahedra (3D)", dim);
  PetscCall(names_of_label(fd->dm, "Cell Sets", "cells", cells));
  PetscCall(names_of_label(fd->dm, "Face Sets", "faces", faces));
  PetscCheck(!cells->empty(), PetscObjectComm((PetscObject)fd), PETSC_ERR_USER_INPUT, "FDemSetDM: the DM has no \"Cell Sets\" label to name its regions by");
  if (!fd->mesh_file[0]) PetscCall(PetscStrncpy(fd->mesh_file, "(caller's DM)", sizeof fd->mesh_file));
  PetscFunctionReturn(0);
}

// Physical names become parts of option names (-fdem_<name>_density): PETSc
// options cannot hold white space, so "glass pane" is spelt glass_pane. Two
// names that would give the same option name are refused.
PetscErrorCode OptionNamesOfRegions(FDem fd, std::vector<std::pair<int, std::string>> *cells, std::vector<std::pair<int, std::string>> *faces)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  for (auto *names : {cells, faces}) {
    std::vector<std::pair<std::string, std::string>> seen; // option name, physical name
    for (auto &p : *names) {
      const std::string physical = p.second;
      for (char &ch : p.second)
        if (std::isspace((unsigned char)ch)) ch = '_';
      for (auto &q : seen)
        PetscCheck(q.first != p.second, comm, PETSC_ERR_USER_INPUT,
                   "Mesh %s has two physical groups named \"%s\" and \"%s\", which give the same option name %s (spaces become underscores): rename one", fd->mesh_file,
                   q.second.c_str(), physical.c_str(), p.second.c_str());
      seen.push_back({p.second, physical});
    }
  }
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode FDemSetUp(FDem fd)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  std::vector<std::pair<int, std::string>> cells, faces;
  PetscBool help;

  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(fd, FDEM_CLASSID, 1);
  if (fd->setup_called) PetscFunctionReturn(0);
  PetscCall(PetscOptionsHasHelp(((PetscObject)fd)->options, &help));
  PetscCall(PetscLogStagePush(STAGE_SetUp));
  PetscCall(PetscLogEventBegin(EV_SetUp, 0, 0, 0, 0));
  if (!fd->dm) {
    if (help && !fd->mesh_file[0]) {
      // -help without a mesh: list the per-region options with a generic name.
      PetscOptionsBegin(comm, ((PetscObject)fd)->prefix, "FEM-DEM regions and boundaries (per physical name of the mesh, a space in it spelt _)", "FDem");
      PetscCall(SetRegionsFromOptions(fd, PetscOptionsObject, cells, faces));
      PetscOptionsEnd();
      PetscCall(PetscLogEventEnd(EV_SetUp, 0, 0, 0, 0));
      PetscCall(PetscLogStagePop());
      PetscFunctionReturn(0);
    }
    PetscCall(LoadMesh(fd, &fd->dm, &cells, &faces));
  } else {
    PetscCall(NamesFromDM(fd, &cells, &faces));
  }
  {
    // The dimension comes from the mesh (decision 27); vectors read before it must match it.
    const char *mesh = fd->mesh_file[0] ? fd->mesh_file : "given by FDemSetDM";
    PetscCall(DMGetDimension(fd->dm, &fd->dim));
    PetscCheck(fd->dim == 2 || fd->dim == 3, comm, PETSC_ERR_SUP, "Mesh %s (option -fdem_mesh) is %" PetscInt_FMT "D: give a 2D mesh of triangles or a 3D mesh of tetrahedra", mesh, fd->dim);
    PetscCheck(fd->gravity_components == 0 || fd->gravity_components == fd->dim, comm, PETSC_ERR_USER_INPUT,
               "-fdem_gravity has %" PetscInt_FMT " components but mesh %s is %" PetscInt_FMT "D: give exactly %" PetscInt_FMT " (%s)", fd->gravity_components, mesh, fd->dim, fd->dim,
               fd->dim == 3 ? "gx,gy,gz" : "gx,gy");
    for (const Probe &p : fd->probes)
      PetscCheck(p.components == fd->dim, comm, PETSC_ERR_USER_INPUT, "-fdem_probe_%s has %" PetscInt_FMT " coordinates but mesh %s is %" PetscInt_FMT "D: give exactly %" PetscInt_FMT " (%s)",
                 p.name.c_str(), p.components, mesh, fd->dim, fd->dim, fd->dim == 3 ? "x,y,z" : "x,y");
    PetscCheck(fd->dim == 2 || fd->thickness == 1.0, comm, PETSC_ERR_USER_INPUT, "-fdem_thickness %g: the thickness of a 2D model; mesh %s is 3D (its volumes are volumes): remove the option",
               (double)fd->thickness, mesh);
    PetscCheck(fd->dim == 2 || !fd->plane_strain, comm, PETSC_ERR_USER_INPUT, "-fdem_plane_strain: plane strain is a 2D model; mesh %s is 3D: remove the option", mesh);
  }
  PetscCall(OptionNamesOfRegions(fd, &cells, &faces));
  PetscCall(PetscPushErrorHandler(FDemOptionErrorHandler, nullptr));
  PetscOptionsBegin(comm, ((PetscObject)fd)->prefix, "FEM-DEM regions and boundaries (per physical name of the mesh, a space in it spelt _)", "FDem");
  PetscCall(SetRegionsFromOptions(fd, PetscOptionsObject, cells, faces));
  PetscCall(SetInterfacesFromOptions(fd, PetscOptionsObject));
  PetscOptionsEnd();
  PetscCall(PetscPopErrorHandler());
  PetscCall(BuildDiscretisation(fd));
  PetscCall(compute_mass(fd));
  PetscCall(ContactSetUp(fd));
  PetscCall(courant_estimates(fd));
  PetscCall(ComputeCriticalTimeStep(fd, fd->critical_dt_max_iterations));
  PetscCheck(fd->critical_dt > 0 && fd->critical_dt < PETSC_MAX_REAL && std::isfinite((double)fd->critical_dt), comm, PETSC_ERR_USER_INPUT,
             "The critical time step of mesh %s could not be computed (%g s after %" PetscInt_FMT " Lanczos iterations): check the material options and -fdem_critical_dt_iterations",
             fd->mesh_file, (double)fd->critical_dt, fd->critical_dt_iterations);
  PetscCall(LocateProbes(fd));
  PetscCall(check_unused_options(fd));
  fd->setup_called = PETSC_TRUE;
  PetscCall(PetscLogEventEnd(EV_SetUp, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

PetscErrorCode FDemView(FDem fd, PetscViewer viewer)
{
  PetscBool ascii;
  PetscFunctionBeginUser;
  if (!viewer) PetscCall(PetscViewerASCIIGetStdout(PetscObjectComm((PetscObject)fd), &viewer));
  PetscCall(PetscObjectTypeCompare((PetscObject)viewer, PETSCVIEWERASCII, &ascii));
  if (!ascii) PetscFunctionReturn(0);
  const char *prefix;
  PetscCall(PetscObjectGetOptionsPrefix((PetscObject)fd, &prefix));
  PetscCall(PetscViewerASCIIPrintf(viewer, "FDem (FEM-DEM model)%s%s:\n", prefix ? ", options prefix " : "", prefix ? prefix : ""));
  PetscCall(PetscViewerASCIIPushTab(viewer));
  if (fd->dim == 3)
    PetscCall(PetscViewerASCIIPrintf(viewer, "mesh %s: %" PetscInt_FMT " tetrahedra, %" PetscInt_FMT " triangular joints, 3D\n", fd->mesh_file, fd->n_cells_global, fd->n_joints_global));
  else
    PetscCall(PetscViewerASCIIPrintf(viewer, "mesh %s: %" PetscInt_FMT " elements, %" PetscInt_FMT " joints, %s, thickness %g m\n", fd->mesh_file,
                                     fd->n_cells_global, fd->n_joints_global, fd->plane_strain ? "plane strain" : "plane stress", (double)fd->thickness));
  for (auto &r : fd->regions) {
    PetscCall(PetscViewerASCIIPrintf(viewer, "region %s: %s%s, rho %g kg/m^3, E %g Pa, nu %g", r.name.c_str(),
                                     r.discretisation == Discretisation::fdem ? "FEM-DEM" : "shared-node FEM", r.fixed ? " (fixed)" : "", (double)r.density,
                                     (double)r.youngs_modulus, (double)r.poisson_ratio));
    if (r.viscosity > 0) PetscCall(PetscViewerASCIIPrintf(viewer, ", eta %g Pa s", (double)r.viscosity));
    PetscCall(PetscViewerASCIIPrintf(viewer, "\n"));
    if (r.material == Material::neo_hookean) {
      const kernels::InterlayerMaterial &m = r.interlayer;
      PetscCall(PetscViewerASCIIPrintf(viewer, "  neo-Hookean: K %g Pa, long-term G_inf %g Pa, instantaneous G0 %g Pa, %d Prony term(s)%s%s\n", (double)m.bulk_modulus,
                                       (double)m.shear_modulus_equilibrium, (double)kernels::instantaneous_shear_modulus(m), m.terms, m.terms ? ":" : "",
                                       r.averaged_pressure ? "" : (fd->plane_strain ? " (plain cell pressure)" : "")));
      for (int i = 0; i < m.terms; ++i)
        PetscCall(PetscViewerASCIIPrintf(viewer, "    G_%d %g Pa, tau_%d %g s\n", i + 1, (double)m.shear_modulus[i], i + 1, (double)m.relaxation_time[i]));
      if (r.averaged_pressure) PetscCall(PetscViewerASCIIPrintf(viewer, "    average nodal pressure (plane strain, decision 23)\n"));
    }
    const kernels::CohesiveProperties &c = r.cohesive;
    if (r.discretisation == Discretisation::fdem) {
      if (c.fracture())
        PetscCall(PetscViewerASCIIPrintf(viewer, "  joints: ft %g Pa, Gf %g J/m^2, fs %g Pa, penalty %g Pa, z(a=%g,b=%g,c=%g) integral %.6f, joints no longer than %.4g m allowed (decision 4)\n",
                                         (double)c.tensile_strength, (double)c.fracture_energy, (double)c.shear_strength, (double)c.penalty, (double)c.curve.a,
                                         (double)c.curve.b, (double)c.curve.c, (double)c.z_integral, (double)c.largest_joint_length()));
      else PetscCall(PetscViewerASCIIPrintf(viewer, "  joints: unbreakable elastic glue, penalty %g Pa\n", (double)c.penalty));
    }
  }
  for (size_t i = 0; i < fd->interfaces.size() && fd->n_interface_joints_global > 0; ++i) {
    const Interface                   &I = fd->interfaces[i];
    const kernels::CohesiveProperties &c = I.cohesive;
    PetscInt                           n = 0; // this interface's joints (owned copies)
    for (PetscInt j = 0; j < fd->joints.size(); ++j) n += fd->joints.owned[j] && fd->joints.law[j] == (PetscInt)(fd->regions.size() + i);
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &n, 1, MPIU_INT, MPI_SUM, PetscObjectComm((PetscObject)fd)));
    if (n == 0) continue;
    if (I.bonded)
      PetscCall(PetscViewerASCIIPrintf(viewer, "interface %s-%s: %" PetscInt_FMT " joints, perfectly bonded (unbreakable), penalty %g Pa\n", fd->regions[I.a].name.c_str(),
                                       fd->regions[I.b].name.c_str(), n, (double)c.penalty));
    else
      PetscCall(PetscViewerASCIIPrintf(viewer, "interface %s-%s: %" PetscInt_FMT " joints, cohesive: ft %g Pa, Gf %g J/m^2, fs %g Pa, penalty %g Pa\n", fd->regions[I.a].name.c_str(),
                                       fd->regions[I.b].name.c_str(), n, (double)c.tensile_strength, (double)c.fracture_energy, (double)c.shear_strength, (double)c.penalty));
  }
  for (auto &b : fd->boundaries) {
    if (b.kind == BoundaryKind::clamped) PetscCall(PetscViewerASCIIPrintf(viewer, "boundary %s: clamped\n", b.name.c_str()));
    if (b.kind == BoundaryKind::fix_x || b.kind == BoundaryKind::fix_y || b.kind == BoundaryKind::fix_z)
      PetscCall(PetscViewerASCIIPrintf(viewer, "boundary %s: %s displacement held\n", b.name.c_str(), b.kind == BoundaryKind::fix_x ? "x" : b.kind == BoundaryKind::fix_y ? "y" : "z"));
    if (b.kind == BoundaryKind::velocity && fd->dim == 3)
      PetscCall(PetscViewerASCIIPrintf(viewer, "boundary %s: velocity (%g, %g, %g) m/s\n", b.name.c_str(), (double)b.velocity[0], (double)b.velocity[1], (double)b.velocity[2]));
    else if (b.kind == BoundaryKind::velocity)
      PetscCall(PetscViewerASCIIPrintf(viewer, "boundary %s: velocity (%g, %g) m/s\n", b.name.c_str(), (double)b.velocity[0], (double)b.velocity[1]));
  }
  char courant[128];
  PetscCall(DescribeCourantEstimates(fd, courant, sizeof courant));
  PetscCall(PetscViewerASCIIPrintf(viewer, "critical time step %.6e s (Lanczos on M^-1 K, %" PetscInt_FMT " iterations, residual %.1e of omega_max^2; Courant estimates: %s)\n",
                                   (double)fd->critical_dt, fd->critical_dt_iterations, (double)fd->critical_dt_residual, courant));
  const char     *why;
  const PetscReal fraction = DefaultTimeStepFraction(fd, &why);
  PetscCall(PetscViewerASCIIPrintf(viewer, "time step without -ts_dt: %.6e s, %g of the critical step (%s)\n", (double)(fraction * fd->critical_dt), (double)fraction, why));
  PetscCall(PetscViewerASCIIPopTab(viewer));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemViewFromOptions(FDem fd, PetscObject obj, const char name[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscObjectViewFromOptions((PetscObject)fd, obj, name));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemGetCriticalTimeStep(FDem fd, PetscReal *dt)
{
  PetscFunctionBeginUser;
  *dt = fd->critical_dt;
  PetscFunctionReturn(0);
}

PetscErrorCode FDemGetLumpedMass(FDem fd, Vec *m)
{
  PetscFunctionBeginUser;
  *m = fd->mass;
  PetscFunctionReturn(0);
}

PetscErrorCode FDemGetNumElements(FDem fd, PetscInt *cells, PetscInt *joints)
{
  PetscFunctionBeginUser;
  if (cells) *cells = fd->n_cells_global;
  if (joints) *joints = fd->n_joints_global;
  PetscFunctionReturn(0);
}

PetscErrorCode FDemComputeEnergies(FDem fd, Vec U, FDemEnergies *E)
{
  PetscFunctionBeginUser;
  PetscCall(FDemComputeEnergiesImpl(fd, U, E));
  PetscFunctionReturn(0);
}

PetscErrorCode FDemSetExternalForce(FDem fd, FDemExternalForceFn fn, void *ctx)
{
  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(fd, FDEM_CLASSID, 1);
  fd->external_force = fn;
  fd->external_ctx   = ctx;
  // A force set after FDemSetUpTS: schemes other than TSFDEMCD must still evaluate its power at the accepted state.
  if (fn) fd->has_power = PETSC_TRUE;
  PetscFunctionReturn(0);
}

// The faces of a boundary set on owned cells, for a host's tractions: end nodes from the
// face's cone matched to the cell's nodes by their reference coordinates (node_X holds
// copies of the vertex coordinates), ordered counter-clockwise around the cell so that
// (dy, -dx)/L is the outward normal, with global indices through the DM's local-to-global map.
PetscErrorCode FDemGetBoundaryFaces(FDem fd, const char name[], PetscInt *n, FDemFace **faces)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  PetscValidHeaderSpecific(fd, FDEM_CLASSID, 1);
  PetscCheck(fd->setup_called && fd->dm, comm, PETSC_ERR_ARG_WRONGSTATE, "FDemGetBoundaryFaces needs the mesh: call FDemSetUp first");
  const Boundary *B = nullptr;
  std::string     known;
  for (const Boundary &b : fd->boundaries) {
    if (b.name == name) B = &b;
    known += " " + b.name;
  }
  PetscCheck(fd->dim == 2, comm, PETSC_ERR_SUP, "FDemGetBoundaryFaces: the boundary faces of a 3D mesh (%s) are not listed yet (issue 13): this call is for 2D hosts", fd->mesh_file);
  PetscCheck(B, comm, PETSC_ERR_USER_INPUT, "FDemGetBoundaryFaces: mesh %s has no boundary set named '%s' (its physical curves:%s)", fd->mesh_file, name,
             known.empty() ? " none" : known.c_str());
  DM       dm = fd->dm;
  DMLabel  faceSets;
  PetscInt cStart, cEnd;
  PetscCall(DMGetLabel(dm, "Face Sets", &faceSets));
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cStart, &cEnd));
  std::vector<PetscInt> cell_elem(cEnd - cStart, -1);
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) cell_elem[fd->elem_point[e] - cStart] = e;
  ISLocalToGlobalMapping ltog;
  Vec                    coords;
  PetscSection           cs;
  const PetscScalar     *xv;
  PetscCall(DMGetLocalToGlobalMapping(dm, &ltog));
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMGetCoordinateSection(dm, &cs));
  PetscCall(VecGetArrayRead(coords, &xv));
  std::vector<FDemFace> list;
  IS                    is = nullptr;
  if (faceSets) PetscCall(DMLabelGetStratumIS(faceSets, B->tag, &is));
  if (is) {
    PetscInt        nf;
    const PetscInt *pts;
    PetscCall(ISGetLocalSize(is, &nf));
    PetscCall(ISGetIndices(is, &pts));
    for (PetscInt i = 0; i < nf; ++i) {
      const PetscInt f = pts[i];
      PetscInt       ns, depth;
      const PetscInt *supp, *cone;
      PetscCall(DMPlexGetPointDepth(dm, f, &depth));
      if (depth != 1) continue; // an edge: 2D only (above)
      PetscCall(DMPlexGetSupportSize(dm, f, &ns));
      PetscCall(DMPlexGetSupport(dm, f, &supp));
      PetscCall(DMPlexGetCone(dm, f, &cone));
      for (PetscInt s = 0; s < ns; ++s) {
        const PetscInt e = cell_elem[supp[s] - cStart];
        if (e < 0) continue; // a ghost cell: its owner lists the face
        PetscInt node[2] = {-1, -1};
        for (int k = 0; k < 2; ++k) {
          PetscInt off;
          PetscCall(PetscSectionGetOffset(cs, cone[k], &off));
          for (int a = 0; a <= 2; ++a) {
            const PetscInt m = fd->elem_nodes[(2 + 1) * e + a];
            if (fd->node_X[2 * m] == xv[off] && fd->node_X[2 * m + 1] == xv[off + 1]) node[k] = m;
          }
          PetscCheck(node[k] >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Face %" PetscInt_FMT " has a vertex that is not a node of its cell", f);
        }
        FDemFace F;
        const PetscReal *X0 = &fd->node_X[2 * node[0]], *X1 = &fd->node_X[2 * node[1]];
        const PetscReal  dx = X1[0] - X0[0], dy = X1[1] - X0[1], L = std::hypot(dx, dy);
        const PetscReal  mx = 0.5 * (X0[0] + X1[0]) - fd->elem_key[2 * e], my = 0.5 * (X0[1] + X1[1]) - fd->elem_key[2 * e + 1];
        if (dy * mx - dx * my < 0) std::swap(node[0], node[1]); // (dy, -dx) points into the cell: go the other way round
        PetscInt lu[2] = {fd->node_u[node[0]], fd->node_u[node[1]]}, lv[2] = {fd->node_v[node[0]], fd->node_v[node[1]]};
        PetscCall(ISLocalToGlobalMappingApply(ltog, 2, lu, F.u));
        PetscCall(ISLocalToGlobalMappingApply(ltog, 2, lv, F.v));
        for (int k = 0; k < 2; ++k)
          for (int d = 0; d < 2; ++d) F.X[k][d] = fd->node_X[2 * node[k] + d];
        const PetscReal ex = F.X[1][0] - F.X[0][0], ey = F.X[1][1] - F.X[0][1];
        F.normal[0] = ey / L;
        F.normal[1] = -ex / L;
        F.length    = L;
        F.area      = L * fd->thickness;
        list.push_back(F);
      }
    }
    PetscCall(ISRestoreIndices(is, &pts));
    PetscCall(ISDestroy(&is));
  }
  PetscCall(VecRestoreArrayRead(coords, &xv));
  *n = (PetscInt)list.size();
  PetscCall(PetscMalloc1(list.size(), faces));
  for (size_t i = 0; i < list.size(); ++i) (*faces)[i] = list[i];
  PetscFunctionReturn(0);
}
