// Contact between discrete elements (METHOD.md Sec. 5) inside the force
// evaluation: which elements take part, detection, pair forces.
#pragma once
#include "contact/contact_grid.hh"
#include "core/fdem_impl.hh"

#include <array>

namespace fdem {

// State of the contact phase. Active elements (owned ones on a free surface)
// of every rank are gathered on every rank each evaluation, in one global
// order (by element key), so that any two elements can meet whatever ranks
// they live on (fragments travel freely) and every rank computes the pairs
// touching its own elements in the same order as a serial run.
struct ContactState {
  bool      enabled = false;
  PetscReal penalty = 0, friction = 0, slip_velocity_scale = 1e-3, buffer = 0;
  PetscBool conservative = PETSC_TRUE;
  std::vector<PetscReal> pair_penalty, pair_friction; // n_regions^2
  contact::ContactGrid grid;
  // Local active elements and the global gathered set (record = kRecord doubles).
  std::vector<PetscInt>  local_active;   // owned element indices with a vertex on an open edge
  std::vector<PetscReal> records;        // gathered, in global key order
  std::vector<PetscInt>  order;          // gathered position -> sorted position
  std::vector<PetscInt>  owner_local;    // sorted position -> local element (or -1)
  std::vector<double>    xy;             // current node coordinates, 6 per sorted element
  std::vector<int>       tri_nodes;      // 3 per sorted element
  // Per sorted element and corner: which cells around that mesh vertex are
  // still linked to it by joints that are not fully broken (equal numbers:
  // linked; -1: every edge at the vertex is closed, all linked). Corner
  // neighbours stay out of contact while linked (decision 11).
  std::vector<PetscInt>  corner_group;
  PetscInt  active_signature = -1;       // broken joint points when the active set was made
  bool      grid_valid = false;
  std::vector<PetscReal> elem_force;     // contact forces on the owned elements, 6 per element
  // Results of the last evaluation (this rank's share: pairs whose first element it owns).
  PetscReal energy = 0, friction_power = 0, omega2 = 0;
  std::vector<PetscReal> pair_force;     // force on region b from region a: [(a*n+b)*2 + d]
  PetscInt  searches = 0, pairs_touching = 0;
  // Pairs met already overlapping (a missed approach, or too large a step):
  // per candidate pair its element keys, whether it touched at the last
  // evaluation; the contact energy at their first touch of the pairs other
  // than neighbours (the two faces of a broken joint, corner neighbours just
  // unlinked: their contact takes over from the joints' compression), this
  // rank's share.
  std::vector<std::array<PetscReal, 4>> pair_keys;
  std::vector<char> pair_touched;
  PetscInt  first_touches = 0;
  PetscReal first_touch_energy = 0, first_touch_largest = 0;
  // Checkpoint: the node coordinates of the last search (6 per sorted active
  // element): the candidate list and the rebuild test depend on them, so a
  // restart searches again from these to continue bit-identically.
  std::vector<double> search_xy;
  bool restore_pending = false;
  std::vector<PetscReal> restore_keys, restore_xy;           // 2 and 6 per active element, key order
  std::vector<std::array<PetscReal, 4>> restore_touched;     // sorted keys of the pairs touching
};

PetscErrorCode ContactSetFromOptions(FDem, PetscOptionItems *);
PetscErrorCode ContactSetUp(FDem);
PetscErrorCode ContactForces(FDem, const PetscScalar *ulocal, bool energy);
PetscErrorCode ContactDestroy(FDem);
// Checkpoint (src/output/checkpoint.cxx): the active elements' keys and search
// coordinates (the same on every rank) and the keys of this rank's touching pairs.
PetscErrorCode ContactGetState(FDem, std::vector<PetscReal> *keys, std::vector<PetscReal> *search_xy, std::vector<PetscReal> *touched);
// Restored at the next evaluation, after the active set is gathered.
PetscErrorCode ContactSetState(FDem, const std::vector<PetscReal> &keys, const std::vector<PetscReal> &search_xy, const std::vector<PetscReal> &touched);

} // namespace fdem
