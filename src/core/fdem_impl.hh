// Internal representation of the FDem object. Only library sources include it.
#pragma once
#include <fdem/fdem.h>
#include <petsc/private/petscimpl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "kernels/cohesive_law.hh"
#include "kernels/elastic_simplex.hh"
#include "kernels/interlayer_material.hh"

namespace fdem {
struct ContactState;

// The dimension comes from the mesh (fd->dim, 2 or 3, read at set-up); the hot loops take it
// as a template parameter, dispatched once per call (decision 27). kMaxDim sizes fixed arrays.
constexpr int kMaxDim = 3;

enum class Discretisation { fdem, fem };
// Material law of a region's cells: elastic (St. Venant-Kirchhoff, decision 1) or the
// interlayer's finite-strain neo-Hookean with an optional Prony series (decision 23),
// shared-node regions only (decision 26).
enum class Material { elastic, neo_hookean };

// One material region: a gmsh physical surface (2D) or volume (3D).
struct Region {
  std::string name;
  PetscInt    tag = -1;               // gmsh physical tag ("Cell Sets" value)
  PetscReal   density = 0, youngs_modulus = 0, poisson_ratio = 0, viscosity = 0;
  Discretisation discretisation = Discretisation::fdem;
  bool        fixed = false;         // support body held at rest
  PetscReal   initial_velocity[3] = {0, 0, 0};
  PetscReal   initial_velocity_gradient[9] = {0}; // v = v0 + G X, row-major dim x dim
  // Optional first clamped-beam mode velocity profile: v_y = amp * phi1((x-x0)/(x1-x0)).
  PetscReal   mode_profile[3] = {0, 0, 0};
  bool        has_mode_profile = false;
  // Optional first clamped circular plate mode (3D): v_z = amp * W(r/a)/W(0) about (x0, y0), r <= a.
  PetscReal   plate_mode[4] = {0, 0, 0, 0};
  bool        has_plate_mode = false;
  kernels::ElasticConstants  elastic;
  kernels::CohesiveProperties cohesive;
  Material                    material = Material::elastic;
  kernels::InterlayerMaterial interlayer;              // neo_hookean: K, G_inf, Prony terms
  bool                        averaged_pressure = false; // neo_hookean in plane strain: average nodal pressure (decision 23)
};

// Interlayer cells (neo-Hookean regions, decision 26): owned cells of such regions in
// element order, with their internal variables (a cell field of their own, section
// `section`, field "interlayer_internal_variables") committed once per accepted step.
struct Interlayer {
  PetscSection           section = nullptr; // dofs per cell point: the internal variables of an interlayer cell
  std::vector<PetscInt>  elems;       // owned interlayer elements, ascending
  std::vector<PetscInt>  entry;       // per owned element: its index in elems, or -1
  std::vector<PetscInt>  iv_off;      // per entry of elems: offset of its internal variables in committed/trial
  std::vector<PetscReal> committed;   // internal variables at the last accepted step
  std::vector<PetscReal> trial;       // ... as the last force evaluation advanced them
  std::vector<PetscReal> dissipated;  // per entry of elems: viscous energy dissipated so far (J)
  std::vector<PetscReal> step_dissipated; // per entry: the last evaluation's dissipation over its step (J)
  std::vector<PetscReal> pressure;    // per entry: averaged nodal pressure of the last evaluation (plane strain), else unused
  PetscReal              committed_time = 0; // time of the committed internal variables
  PetscReal              dt = 0;      // step the next force evaluation advances the internal variables over (0: evaluate only)
  // Average nodal pressure: per local node its reference volume V_a and J_a - 1, both summed in
  // fixed point (2^-58 units, int64: exact, so the same bits on any partition, decision 26).
  std::vector<PetscReal> node_volume; // per local node: reference volume share V_a (0: not averaged)
  std::vector<PetscReal> node_bulk;   // per local node: its bulk modulus K
  std::vector<PetscReal> node_strain; // per local node: J_a - 1 of the last evaluation
  std::vector<int64_t>   node_fixed;  // per local node: fixed-point accumulator
  std::vector<int64_t>   sf_leaf, sf_root; // the sums over ranks, in the state section's dof layout
  PetscReal              volume_unit = 0; // largest averaged cell's volume: the unit of V_a's fixed point
  std::vector<PetscInt>  avg_nodes;   // local nodes with node_volume > 0
  std::vector<char>      avg_node_owned; // per entry of avg_nodes: this rank owns the vertex (counts its energy)
  bool                   any_averaged = false; // some region averages (same on every rank)
  PetscInt size() const { return (PetscInt)elems.size(); }
};

// The joint law between two regions a < b (mesh order) meeting at a conformal
// face, at least one of them FEM-DEM (decision 25): -fdem_interface_<A>_<B>_*.
struct Interface {
  PetscInt a = -1, b = -1;
  bool     bonded = true;            // unbreakable penalty glue (the paper's C5); else cohesive (delamination)
  kernels::CohesiveProperties cohesive;
};

// clamped: all components held; fix_x / fix_y / fix_z: one component held (symmetry planes, rollers).
enum class BoundaryKind { none, clamped, velocity, fix_x, fix_y, fix_z };

// A boundary set: a gmsh physical curve (2D) or surface (3D).
struct Boundary {
  std::string  name;
  PetscInt     tag = -1; // "Face Sets" value
  BoundaryKind kind = BoundaryKind::none;
  PetscReal    velocity[3] = {0, 0, 0};
  // -fdem_<name>_velocity_schedule t1,s1,t2,s2,...: from t_k on the velocity is s_k times the
  // given one (1 before t1): a ramp then a hold (s = 0), or a cyclic shear (+1, -1, ...).
  std::vector<PetscReal> schedule;
  PetscReal    factor = 1;           // the factor in force (set by the post-step)
  PetscReal factor_at(PetscReal t) const
  {
    PetscReal f = 1;
    for (size_t k = 0; k + 1 < schedule.size(); k += 2)
      if (t >= schedule[k] * (1 - 1e-12)) f = schedule[k + 1];
    return f;
  }
};

struct Probe {
  std::string name;
  PetscReal   X[3] = {0, 0, 0};
  PetscInt    components = 0;    // coordinates given (must be the mesh's dimension)
  PetscInt    element = -1;      // local element holding the probe on the rank that evaluates it, else -1
  PetscReal   bary[kMaxDim + 1] = {};
};

// Joint data, structure of arrays over the joints this rank computes: every
// face between two cells of one fracturing region, and every interface face
// between a cell of a fracturing region and a cell of another region (decision 25),
// of which at least one cell is owned. A joint across ranks is computed on both (identically), each rank
// adding only to its own cells, so no force crosses ranks and every node sums
// its contributions in the same order in serial and parallel; `owned` (the
// face's owner) says which copy counts for energies, counts and output.
struct Joints {
  // A joint joins face A of one cell to the coincident face B of its neighbour (an edge in 2D,
  // a triangle in 3D), with dim points, the face's vertex pairs (Ai, Bi) (decision 27).
  std::vector<PetscInt>  nodes;      // 2*dim per joint: A0..A(dim-1) B0..B(dim-1) (local node indices)
  std::vector<PetscInt>  slot;       // 2*dim per joint: each of those nodes' slot in its cell (A's, then B's)
  std::vector<PetscInt>  cells;      // 2 per joint: local element indices of A and B
  std::vector<PetscInt>  law;        // index into laws: its region's (glass joints) or its region pair's (interface joints)
  std::vector<kernels::CohesiveProperties> laws; // the regions' joint laws (region index), then the interfaces' (n_regions + interface index)
  std::vector<char>      is_interface; // an interface joint (between two regions), kept apart in energies, counts and output
  std::vector<PetscReal> area;       // weight of each point: 2D L0 * thickness / 2, 3D the face area / 3
  std::vector<PetscReal> length;     // the face's length scale h: 2D L0, 3D the mean of its edges (decision 22)
  std::vector<kernels::JointScales> scales;
  std::vector<PetscReal> damage;     // committed damage, dim per joint
  std::vector<PetscReal> trial;      // trial damage of the last force evaluation, dim per joint
  std::vector<PetscReal> trial_release; // elastic shear energy a point lets go if it breaks at that evaluation (J), dim per joint
  std::vector<PetscReal> released;   // elastic shear energy let go by broken points (J, dissipated), per joint
  // With fs > 0 in some region (decision 5): dissipation accumulated step by step, and the
  // opening and slip (its length in 3D) of every point at the last force evaluation and at the last accepted step.
  bool                   mixed_mode = false;
  std::vector<PetscReal> dissipated;    // J, per joint
  std::vector<PetscReal> gap_trial;     // delta0 s0 delta1 s1 ..., 2*dim per joint
  std::vector<PetscReal> gap_committed; // same, at the last accepted step
  std::vector<char>      owned;      // this rank owns the face
  std::vector<PetscReal> force;      // forces on A0.. B0.. of the last evaluation, 2*dim*dim per joint
  PetscInt n_broken = 0;             // joints with every point broken (decision 28), kept by CommitDamage
  PetscInt n_broken_points = 0;      // joint points with D = 1 (the contact set changes with it)
  // Hot-loop copies: local-vector offsets of the nodes' displacements and the
  // reference kinematics the joint adds displacement differences to (decision 19):
  // face A's edges Ai - A0 (i = 1..dim-1) and the gaps XBi - XAi (zero for coincident nodes).
  std::vector<PetscInt>  uoff;       // 2*dim per joint
  std::vector<PetscReal> ref;        // (2*dim-1)*dim per joint: face A's edges, then the dim gaps
  PetscInt size() const { return (PetscInt)law.size(); }
};

// Sorts the n (at most a simplex's dim + 1) values at first by less: insertion sort (std::sort on
// such short runs draws a false -Warray-bounds from GCC 12).
template <class T, class Less> void SortFew(T *first, int n, Less less)
{
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && less(first[j], first[j - 1]); --j) std::swap(first[j], first[j - 1]);
}

// A joint counts as broken (no force, its faces free for contact and output) when every one of
// its dim points is broken (decision 28).
inline bool JointBroken(const Joints &J, PetscInt j, PetscInt dim)
{
  for (PetscInt i = 0; i < dim; ++i)
    if (!(J.damage[dim * j + i] >= 1.0)) return false;
  return true;
}

// Some point of the joint broken: its faces have started to open fully somewhere (contact
// sees such a face as a surface, decision 28; fields.h5's joint damage is then 1).
inline bool JointOpened(const Joints &J, PetscInt j, PetscInt dim)
{
  for (PetscInt i = 0; i < dim; ++i)
    if (J.damage[dim * j + i] >= 1.0) return true;
  return false;
}

} // namespace fdem

struct _FDemOps {
  int dummy;
};

struct _p_FDem {
  PETSCHEADER(struct _FDemOps);
  // ---- options ----
  char      mesh_file[PETSC_MAX_PATH_LEN] = "";
  char      output_dir[PETSC_MAX_PATH_LEN] = "output";
  PetscReal mesh_size_factor = 1.0, mesh_size_max = 0.0;
  std::vector<std::string> mesh_parameters; // name=value for .geo DefineConstant parameters
  PetscBool plane_strain = PETSC_FALSE;
  PetscReal thickness = 1.0;
  PetscReal gravity[3] = {0, 0, 0};
  PetscInt  gravity_components = 0; // given with -fdem_gravity (0: none; else must be the mesh's dimension)
  PetscBool allow_unstable_dt = PETSC_FALSE;
  PetscBool allow_unused_options = PETSC_FALSE; // -fdem_allow_unused_options: an option nothing read is a warning, not an error
  PetscReal dt_fraction = 0;   // -fdem_dt_fraction; 0: DefaultTimeStepFraction()
  PetscInt  history_interval = 100, progress_interval = 1000;
  PetscReal energy_tolerance = 0.5; // stop when the energy balance is off by this fraction of the largest energy seen (0: never): catches blow-ups, not drift
  PetscReal output_interval = 0.0; // s; 0: no field output except at the end
  std::vector<PetscReal> output_times;
  PetscBool write_fields = PETSC_TRUE;
  PetscInt  output_compression = 1; // -fdem_output_compression: deflate level of fields.h5's datasets (0: none; docs/OUTPUT.md)
  fdem::kernels::SofteningCurve softening;
  std::vector<fdem::Region>   regions;
  std::vector<fdem::Boundary> boundaries;
  std::vector<fdem::Interface> interfaces; // every region pair with a FEM-DEM side
  std::vector<fdem::Probe>    probes;
  // ---- mesh (after set-up) ----
  DM        dm = nullptr;            // distributed DMPlex with the state section
  PetscBool setup_called = PETSC_FALSE;
  PetscBool alias_local = PETSC_FALSE; // one rank, local and global layouts equal: no scatter needed
  PetscInt  dim = 2;                 // of the mesh's cells (2: triangles, 3: tetrahedra), set by FDemSetUp
  PetscInt  n_cells = 0, n_owned_cells = 0, n_joints_global = 0, n_cells_global = 0, n_interface_joints_global = 0;
  PetscBool breakable_interfaces = PETSC_FALSE; // some interface joint is cohesive (decision 25)
  // Nodes: every local node (cell node of a fracturing region or shared vertex).
  std::vector<PetscInt>  node_u;     // local-vector offset of the node's displacement
  std::vector<PetscInt>  node_v;     // ... of its velocity
  std::vector<PetscReal> node_X;     // reference coordinates, dim per node
  // Elements (all local cells; owned ones first, n_owned_cells of them).
  std::vector<PetscInt>  elem_nodes; // dim+1 per element
  std::vector<PetscReal> elem_X0inv; // dim*dim per element (column major)
  std::vector<PetscReal> elem_volume;
  std::vector<PetscInt>  elem_region;
  std::vector<PetscInt>  elem_point; // DMPlex cell point
  std::vector<PetscReal> elem_key;   // reference centroid: partition-independent identity
  // Hot-loop copies: local-vector offsets of each node's displacement and velocity, reference
  // coordinates (contact and output; the element forces take displacements only, decision 19).
  std::vector<PetscInt>  elem_uoff, elem_voff; // dim+1 per element
  std::vector<PetscReal> elem_Xref;            // dim*(dim+1) per element
  // Per face k of an element: its dim nodes k, k+1, ..., k+dim-1 (mod dim+1), the face opposite
  // node k-1 (in 2D the edge of nodes k, k+1), dim+1 faces per element.
  std::vector<PetscInt>  elem_face_joint;      // per face: 2*joint + side (0 = A, 1 = B), or -1
  std::vector<char>      elem_face_free;       // per face: on the boundary or against another region without an interface joint (owned cells)
  std::vector<char>      elem_face_shared;     // per face: between two cells of one shared-node region (glued by their common nodes)
  fdem::ContactState    *contact = nullptr;    // contact between elements (src/contact/contact_assembly.cxx)
  fdem::Joints joints;
  fdem::Interlayer interlayer;       // cells of neo-Hookean regions (decision 26)
  bool      has_interlayer = false;  // some region is neo_hookean (history column viscous_dissipated, output stretch)
  // Owned points of the global vector: offset (into the local part of the global vector) and dofs per field.
  std::vector<PetscInt>  gpoint_off, gpoint_n;
  std::vector<char>      gdof_constrained; // per global (local part) displacement dof
  Vec       mass = nullptr;          // lumped mass, global layout (both slots)
  Vec       Uloc = nullptr, Floc = nullptr, Fglob = nullptr;
  PetscReal critical_dt = 0, critical_dt_element = 0, critical_dt_joint = 0;
  PetscInt  critical_dt_iterations = 0, critical_dt_max_iterations = 1000;
  PetscReal critical_dt_residual = 0; // of the Lanczos process, relative to omega_max^2 (decision 8)
  // ---- host forces ----
  FDemExternalForceFn external_force = nullptr;
  void     *external_ctx = nullptr;
  // ---- accounting of the last RHS evaluation and of accepted steps ----
  PetscReal last_damping_power = 0, last_external_power = 0;
  PetscReal prev_damping_power = 0, prev_external_power = 0;
  PetscBool have_prev_power = PETSC_FALSE, has_damping = PETSC_FALSE, has_power = PETSC_FALSE, warned_dt = PETSC_FALSE;
  Vec       Gwork = nullptr, Fext = nullptr; // Fext: the host's forces of the last evaluation
  PetscReal last_user_power = 0;
  PetscReal damping_dissipated = 0, external_work = 0, friction_dissipated = 0, prev_friction_power = 0;
  Vec       U_initial = nullptr;     // for the work of gravity
  // ---- output/monitor state ----
  FILE     *history = nullptr, *probes_csv = nullptr;
  PetscBool output_opened = PETSC_FALSE;
  PetscInt  next_output_index = 0;
  PetscReal next_output_time = 0;
  PetscInt  output_count = 0;
  PetscReal energy_initial = 0, energy_scale = 0; // total energy at step 0; largest energy seen (J), for the balance check
  FDemEnergies energy_start = {};      // every energy term at step 0, for the energy that has changed form
  PetscReal energy_exchanged = 0;      // largest sum over the terms of |E_k - E_k(0)| seen (J), for the balance check
  PetscLogDouble wall_start = 0;
  std::string xdmf_cells, xdmf_joints; // accumulated XDMF grid entries
  std::string history_path, probes_path, fields_path;
  PetscViewer h5 = nullptr;
  double    fields_mesh_bytes = 0, fields_step_bytes = 0; // stored bytes of /mesh and of this run's steps (the run summary)
  PetscInt  fields_steps_written = 0;  // field outputs written by this run
  PetscInt  cell_offset = 0;           // first global output cell of this rank
  std::vector<PetscReal> output_log;   // step, time, damaged joints of every field output so far (rebuilds the XDMF on restart)
  PetscInt  history_rows = 0, probes_rows = 0; // data rows written (restart keeps these many)
  // ---- checkpoint / restart (src/output/checkpoint.cxx) ----
  PetscReal checkpoint_interval = 0;   // s; 0: none
  PetscReal next_checkpoint_time = 0;
  char      restart_file[PETSC_MAX_PATH_LEN] = "";
  PetscInt  restart_step = -1;         // step of the checkpoint this run continued from (-1: fresh run)
  PetscReal progress_start_time = 0;   // time of the restart step (0: fresh run), for the time-left estimate
  PetscBool restart_monitor_pending = PETSC_FALSE; // the monitor call of the restart step is skipped (its rows are on disk)
  Vec       restart_rhs = nullptr;     // the central-difference scheme's cached [v; a] at the restart state
  PetscBool catch_signals = PETSC_FALSE; // FDemCatchSignals: SIGINT/SIGTERM stop at a step with a checkpoint
  int       stop_signal = 0;           // the signal that stopped the run (0: none)
  MPI_Request signal_request = MPI_REQUEST_NULL;
  int       signal_send = 0, signal_recv = 0; // buffers of the non-blocking reduction of the flag
  char      last_checkpoint[PETSC_MAX_PATH_LEN] = "";
};

namespace fdem {
// Log events, registered by FDemInitializePackage.
extern PetscLogEvent EV_SetUp, EV_Mesh, EV_Element, EV_Joint, EV_Commit, EV_Output, EV_Contact, EV_Detect, EV_RHS;
extern PetscLogStage STAGE_SetUp, STAGE_Run;

// Modules (one file each).
PetscErrorCode LoadMesh(FDem, DM *serial, std::vector<std::pair<int, std::string>> *cell_names,
                        std::vector<std::pair<int, std::string>> *face_names);
PetscErrorCode SetRegionsFromOptions(FDem, PetscOptionItems *, const std::vector<std::pair<int, std::string>> &cells,
                                     const std::vector<std::pair<int, std::string>> &faces);
// The joint law of every region pair with a FEM-DEM side (-fdem_interface_<A>_<B>_*, decision 25);
// after SetRegionsFromOptions, in the same options block.
PetscErrorCode SetInterfacesFromOptions(FDem, PetscOptionItems *);
PetscErrorCode BuildDiscretisation(FDem);
PetscErrorCode ComputeMass(FDem);
PetscErrorCode ComputeCriticalTimeStep(FDem, PetscInt max_iterations);
// The step taken when -ts_dt is not given, as a fraction of the critical one:
// -fdem_dt_fraction, else 0.35 if joints can break (a region's or a cohesive interface's), 0.9 if not (decision 17).
PetscReal DefaultTimeStepFraction(FDem, const char **why);
// "elements alone X s, joints alone Y s" (or "no joints"): the Courant estimates beside
// the critical step, for the view and for the refusal of a too-large step.
PetscErrorCode DescribeCourantEstimates(FDem, char text[], size_t len);
PetscErrorCode AssembleForcesLocal(FDem, Vec Uloc, Vec Floc, PetscReal *damping_power);
// Element, joint and contact forces of state U into the global F (no host force,
// no gravity): FDemComputeForces adds the host's; the critical step probes these alone.
PetscErrorCode ComputeInternalForces(FDem, Vec U, Vec F);
PetscErrorCode CommitDamage(FDem, Vec U, bool local_positions_current);
// After an accepted step ending at time t: the interlayer's internal variables and dissipation
// advance (decision 26), from the last force evaluation when it was at the accepted positions.
PetscErrorCode CommitInterlayer(FDem, Vec U, bool local_positions_current, PetscReal t);
// After an accepted step ending at t: prescribed velocities follow their schedules; the kinetic
// energy the held nodes gain or lose at a change is work of the boundary (external work).
PetscErrorCode ApplyVelocitySchedules(FDem, Vec U, PetscReal t);
// Averaged nodal pressures of the interlayer cells at local displacements u into
// fd->interlayer.pressure (plane strain; collective: sums over ranks); no-op without averaging.
PetscErrorCode InterlayerPressures(FDem, const PetscScalar *u);
// Completes per-local-node sums of owned cells' shares over the ranks (in place; no-op on one rank).
PetscErrorCode InterlayerSumOverRanks(FDem, int64_t *per_node);
// Cauchy stress (3x3) and largest principal stretch of owned element e at local state u (output).
Eigen::Matrix3d InterlayerCellStress(FDem, PetscInt e, PetscInt entry, const PetscScalar *u, PetscReal *stretch);
// Energy joint j has dissipated (J, for the model's thickness): both points' G(D)
// (decision 4) plus the shear energy let go at their breaks (decision 16).
PetscReal JointDissipatedEnergy(FDem, PetscInt j);
PetscErrorCode LocateProbes(FDem);
// Reads option opt (inside an options block) as exactly `count` finite components into values
// (left as they are when the option is not given): too few or too many is an error naming the option.
// With min_count >= 0, min_count to count components are accepted, their number in *n_given.
PetscErrorCode OptionsRealVector(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal values[], PetscInt count,
                                 const char *components, PetscBool *set, PetscInt min_count = -1, PetscInt *n_given = nullptr);
// Reads option opt (inside an options block) as a list of reals of any length into *values
// (left as it is when the option is not given): PETSc's array readers stop silently at their
// buffer's size, so the entries of the raw value are counted first.
PetscErrorCode OptionsRealList(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], std::vector<PetscReal> *values, PetscBool *set);
// Option opt, read by PETSc into a buffer of `capacity` entries, gave n: an error when it may have held more.
PetscErrorCode CheckListCapacity(MPI_Comm, const char opt[], PetscInt n, PetscInt capacity);
// A real option read into *value must be finite and in the range the predicate says: the error names the option.
PetscErrorCode CheckRealOption(MPI_Comm, const char opt[], PetscReal value, bool in_range, const char range[]);
PetscErrorCode ProbeValues(FDem, const Probe &, const PetscScalar *ulocal, PetscReal disp[], PetscReal vel[]);
PetscErrorCode MakeOutputDir(FDem);
PetscErrorCode OutputOpen(FDem);
PetscErrorCode OutputClose(FDem);
PetscErrorCode OutputMonitor(TS, PetscInt, PetscReal, Vec, void *);
PetscErrorCode WriteFields(FDem, PetscInt step, PetscReal t, Vec U);
PetscErrorCode CloseFields(FDem);
// Fragments (groups of elements still linked by unbroken joints) of state U: fragments_NNNNNNNN.csv.
PetscErrorCode WriteFragments(FDem, PetscInt step, PetscReal t, Vec U);
// The same, also giving (on every rank) the fragment number of each owned cell, n_owned_cells values.
PetscErrorCode WriteFragments(FDem, PetscInt step, PetscReal t, Vec U, std::vector<PetscReal> *cell_fragment);
PetscErrorCode RegisterCentralDifference();
// The central-difference scheme's [v; a] of the current state if it holds one (else nullptr).
PetscErrorCode CentralDifferenceCachedRHS(TS, Vec *);
// Checked output (a full disk is an error naming the file and the reason): rank 0 writes text to fp.
PetscErrorCode WriteText(FDem, FILE *fp, const char *path, const std::string &text);
PetscErrorCode OpenText(FDem, const char *path, const char *mode, FILE **fp);
PetscErrorCode CloseText(FDem, FILE **fp, const char *path);
// Whether the file exists, as rank 0 sees it, on every rank (a decision the ranks must share).
PetscErrorCode FileExists(FDem, const char *path, PetscBool *exists);
// An HDF5 call through PETSc (what: "write", "open", ...): a failure named with its file and the reason.
PetscErrorCode CheckedHDF5(MPI_Comm, const char *path, const char *what, const std::function<PetscErrorCode()> &call);
// Checkpoints (docs/OUTPUT.md): written by the monitor, read before the run.
PetscErrorCode CheckpointSetFromOptions(FDem, PetscOptionItems *);
PetscErrorCode WriteCheckpoint(FDem, TS, PetscInt step, PetscReal t, Vec U);
PetscErrorCode ReadCheckpoint(FDem, TS, Vec U);
// Per-step signal check of the post-step (non-blocking reduction, one step late).
PetscErrorCode CheckStopSignal(FDem, TS);
// Fresh run: clear an earlier run's files; restart: cut the outputs back to the checkpoint.
PetscErrorCode PrepareOutputDir(FDem);
// A restart's fields.h5: steps after the checkpoint removed, the XDMF files rebuilt from the checkpoint's output log.
PetscErrorCode ReopenFields(FDem);
} // namespace fdem
