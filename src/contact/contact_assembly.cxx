// Contact phase of the force evaluation (METHOD.md Sec. 5): the elements on a
// free surface (a vertex on the mesh boundary, another region, a broken joint) are gathered,
// searched for candidate pairs with the cell grid (only when some node may
// have moved by half the buffer, or the active set changed), and every
// candidate pair touching an owned element gets Munjiza's potential force.
#include "contact/contact_assembly.hh"
#include "contact/contact_kernel.hh"
#include "contact/stability_bound.hh"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace fdem {

namespace {

constexpr int nen = kDim + 1;
// Record of an active element: key(2) x(6) v(6) Xref(6) region intact_mask
constexpr int kRecord = 2 + 6 + 6 + 6 + 2;

bool joint_broken(const Joints &J, PetscInt j) { return J.damage[2 * j] >= 1.0 && J.damage[2 * j + 1] >= 1.0; }

// Bit k set: edge k of element e is glued by an intact joint.
int intact_mask(FDem fd, PetscInt e)
{
  int m = 0;
  for (int k = 0; k < nen; ++k) {
    const PetscInt ej = fd->elem_edge_joint[nen * e + k];
    if (ej >= 0 && !joint_broken(fd->joints, ej >> 1)) m |= 1 << k;
  }
  return m;
}

// An edge is open on the mesh boundary, against another region, or on a joint
// with at least one broken point (its faces may then gape arbitrarily wide,
// and a fragment can enter the gap; the two cells of that joint still stay
// out of contact with each other until the joint is fully broken, decision 12).
bool edge_open(FDem fd, PetscInt e, int k)
{
  const Joints  &J  = fd->joints;
  const PetscInt ej = fd->elem_edge_joint[nen * e + k], j = ej >> 1;
  return fd->elem_edge_free[nen * e + k] || (ej >= 0 && (J.damage[2 * j] >= 1.0 || J.damage[2 * j + 1] >= 1.0));
}

// Concatenation of every rank's values in rank order, on every rank; first:
// where this rank's values start (optional).
PetscErrorCode allgather_reals(MPI_Comm comm, std::vector<PetscReal> &mine, std::vector<PetscReal> *all, PetscInt *first)
{
  PetscMPIInt size, rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (first) *first = 0;
  if (size == 1) {
    all->swap(mine);
    PetscFunctionReturn(0);
  }
  std::vector<int> counts(size), displs(size);
  int              n = (int)mine.size();
  PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm));
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  all->resize(displs[size - 1] + counts[size - 1]);
  PetscCallMPI(MPI_Allgatherv(mine.data(), n, MPIU_REAL, all->data(), counts.data(), displs.data(), MPIU_REAL, comm));
  if (first) *first = displs[rank];
  PetscFunctionReturn(0);
}

using Point = std::array<PetscReal, kDim>;

// Reference positions of the end points of every open edge of every rank,
// sorted: the mesh vertices on a free surface.
PetscErrorCode open_vertices(FDem fd, std::vector<Point> *vertices)
{
  PetscFunctionBeginUser;
  std::vector<PetscReal> mine;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    for (int k = 0; k < nen; ++k)
      if (edge_open(fd, e, k))
        for (int c : {k, (k + 1) % nen}) mine.insert(mine.end(), &fd->elem_Xref[kDim * (nen * e + c)], &fd->elem_Xref[kDim * (nen * e + c)] + kDim);
  std::vector<PetscReal> all;
  PetscCall(allgather_reals(PetscObjectComm((PetscObject)fd), mine, &all, nullptr));
  vertices->resize(all.size() / kDim);
  for (size_t i = 0; i < vertices->size(); ++i) std::copy(&all[kDim * i], &all[kDim * i] + kDim, (*vertices)[i].begin());
  std::sort(vertices->begin(), vertices->end());
  vertices->erase(std::unique(vertices->begin(), vertices->end()), vertices->end());
  PetscFunctionReturn(0);
}

// An element can touch a third body once one of its vertices lies on an open
// edge (its own or a neighbour's): a crack surface is made of edges and of
// the vertices between them, and a cell that meets the crack only at a
// vertex still forms part of that surface (when a kinked crack slides, such
// a corner cell digs into the other face; measured in C2 at 0.2 ns, where a
// corner cell overlapped a cell of the other face unseen until one of its
// own joints broke, and the pair appeared with 0.16 J).
bool touches_open_vertex(FDem fd, PetscInt e, const std::vector<Point> &vertices)
{
  for (int c = 0; c < nen; ++c) {
    Point X;
    std::copy(&fd->elem_Xref[kDim * (nen * e + c)], &fd->elem_Xref[kDim * (nen * e + c)] + kDim, X.begin());
    if (std::binary_search(vertices.begin(), vertices.end(), X)) return true;
  }
  return false;
}

// Reference vertices elements a and b share (records ra, rb); the slots of
// the first two in a (sa) and in b (sb).
int shared_vertices(const PetscReal *ra, const PetscReal *rb, int sa[2], int sb[2])
{
  const PetscReal *Xa = ra + 14, *Xb = rb + 14;
  auto same = [](const PetscReal *p, const PetscReal *q) { return p[0] == q[0] && p[1] == q[1]; };
  int shared = 0;
  for (int k = 0; k < nen; ++k)
    for (int l = 0; l < nen; ++l)
      if (same(Xa + 2 * k, Xb + 2 * l)) {
        if (shared < 2) sa[shared] = k, sb[shared] = l;
        shared++;
      }
  return shared;
}

Point corner_point(const PetscReal *r, int c) { return {r[14 + 2 * c], r[15 + 2 * c]}; }

// Corner groups (ContactState::corner_group) of the gathered elements:
// union-find over (element, corner) joining, for every edge two elements
// share through a joint that is not fully broken, their corners at both ends.
// Two corners at one vertex are then in one group exactly when a walk around
// the vertex leads from one cell to the other across such joints only. Every
// cell around an open vertex is active (touches_open_vertex), so its groups
// are complete on every rank; around a closed vertex every edge is a joint
// that holds (-1: all linked). Depends on the gathered records only, in
// global order: the same on every rank and in serial.
void group_corners(ContactState &C, const std::vector<Point> &open)
{
  const PetscInt        nact = (PetscInt)(C.records.size() / kRecord);
  std::vector<PetscInt> parent(nen * nact);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](PetscInt a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  struct Edge {
    Point    p, q; // end points, p < q
    PetscInt s;    // sorted element
    int      k;    // its edge: corners k, k+1
  };
  std::vector<Edge> glued;
  for (PetscInt s = 0; s < nact; ++s) {
    const PetscReal *r = &C.records[kRecord * s];
    for (int k = 0; k < nen; ++k)
      if (((int)r[21] >> k) & 1) {
        Point p = corner_point(r, k), q = corner_point(r, (k + 1) % nen);
        if (q < p) std::swap(p, q);
        glued.push_back({p, q, s, k});
      }
  }
  std::sort(glued.begin(), glued.end(), [](const Edge &a, const Edge &b) { return std::tie(a.p, a.q, a.s) < std::tie(b.p, b.q, b.s); });
  for (size_t a = 0, b; a < glued.size(); a = b) {
    for (b = a + 1; b < glued.size() && glued[b].p == glued[a].p && glued[b].q == glued[a].q; ++b) {
      int sa[2], sb[2];
      if (shared_vertices(&C.records[kRecord * glued[a].s], &C.records[kRecord * glued[b].s], sa, sb) != 2) continue;
      for (int v = 0; v < 2; ++v) {
        const PetscInt x = root(nen * glued[a].s + sa[v]), y = root(nen * glued[b].s + sb[v]);
        parent[std::max(x, y)] = std::min(x, y);
      }
    }
  }
  C.corner_group.resize(nen * nact);
  for (PetscInt s = 0; s < nact; ++s)
    for (int c = 0; c < nen; ++c) {
      const bool is_open = std::binary_search(open.begin(), open.end(), corner_point(&C.records[kRecord * s], c));
      C.corner_group[nen * s + c] = is_open ? root(nen * s + c) : -1;
    }
}

// Pairs that never touch through contact (decided on reference positions,
// sorted elements i and j):
// - glued: they share an edge (two reference points) whose joint is not
//   fully broken (its compression holds the faces apart, decision 12);
// - corner neighbours (exactly one shared mesh vertex) while the cells
//   around the vertex still link them (corner_group). Their corners overlap
//   whenever the glued glass around the vertex is compressed, which those
//   joints already resist; counting it again as contact stiffens the model
//   far beyond the critical step (measured: unstable at 0.3 of it). Once
//   every way around the vertex crosses a fully broken joint or a free
//   edge, the two cells are separate pieces there and touch.
// Faces behind a fully broken joint share two vertices and do touch.
bool excluded(const ContactState &C, PetscInt i, PetscInt j)
{
  const PetscReal *ri = &C.records[kRecord * i], *rj = &C.records[kRecord * j];
  int              si[2] = {-1, -1}, sj[2] = {-1, -1};
  const int        shared = shared_vertices(ri, rj, si, sj);
  if (shared == 1) {
    const PetscInt gi = C.corner_group[nen * i + si[0]], gj = C.corner_group[nen * j + sj[0]];
    return gi < 0 || gi == gj;
  }
  if (shared != 2) return false;
  // The shared edge of i: slots si[0] < si[1]; edge k joins slots k and k+1.
  const int k = (si[1] == si[0] + 1) ? si[0] : si[1];
  return ((int)ri[21] >> k) & 1;
}

PetscErrorCode gather_active(FDem fd, const PetscScalar *u)
{
  ContactState &C    = *fd->contact;
  MPI_Comm      comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  // The active set changes only when joint points break.
  PetscInt broken = fd->joints.n_broken_points; // points only break in the post-step commit
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &broken, 1, MPIU_INT, MPI_SUM, comm));
  const bool new_set = broken != C.active_signature;
  std::vector<Point> vertices;
  if (new_set) {
    PetscCall(open_vertices(fd, &vertices));
    C.local_active.clear();
    for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
      if (touches_open_vertex(fd, e, vertices)) C.local_active.push_back(e);
  }
  std::vector<PetscReal> mine(kRecord * C.local_active.size());
  for (size_t i = 0; i < C.local_active.size(); ++i) {
    const PetscInt e = C.local_active[i];
    PetscReal     *r = &mine[kRecord * i];
    r[0] = fd->elem_key[kDim * e];
    r[1] = fd->elem_key[kDim * e + 1];
    for (int k = 0; k < nen; ++k)
      for (int d = 0; d < kDim; ++d) {
        const PetscInt a = nen * e + k;
        r[2 + 2 * k + d]  = fd->elem_Xref[kDim * a + d] + u[fd->elem_uoff[a] + d];
        r[8 + 2 * k + d]  = u[fd->elem_voff[a] + d];
        r[14 + 2 * k + d] = fd->elem_Xref[kDim * a + d];
      }
    r[20] = fd->elem_region[e];
    r[21] = intact_mask(fd, e);
  }
  std::vector<PetscReal> all;
  PetscInt               first_real;
  PetscCall(allgather_reals(comm, mine, &all, &first_real));
  const PetscInt nact = (PetscInt)(all.size() / kRecord);
  if (new_set) {
    // Global order by key, identical on every rank and in serial.
    std::vector<PetscInt> perm(nact);
    std::iota(perm.begin(), perm.end(), 0);
    std::sort(perm.begin(), perm.end(), [&](PetscInt a, PetscInt b) {
      return std::lexicographical_compare(&all[kRecord * a], &all[kRecord * a + 2], &all[kRecord * b], &all[kRecord * b + 2]);
    });
    C.order.assign(nact, 0);
    for (PetscInt s = 0; s < nact; ++s) C.order[perm[s]] = s;
    C.owner_local.assign(nact, -1);
    const PetscInt first = first_real / kRecord;
    for (size_t i = 0; i < C.local_active.size(); ++i) C.owner_local[C.order[first + i]] = C.local_active[i];
    C.tri_nodes.resize(nen * nact);
    std::iota(C.tri_nodes.begin(), C.tri_nodes.end(), 0);
    C.active_signature = broken;
    C.grid_valid       = false;
  }
  C.records.resize(all.size());
  for (PetscInt g = 0; g < nact; ++g) std::copy(&all[kRecord * g], &all[kRecord * g + kRecord], &C.records[kRecord * C.order[g]]);
  C.xy.resize(6 * nact);
  for (PetscInt s = 0; s < nact; ++s) std::copy(&C.records[kRecord * s + 2], &C.records[kRecord * s + 8], &C.xy[6 * s]);
  if (new_set) group_corners(C, vertices);
  PetscFunctionReturn(0);
}

// Element keys of the candidate pairs of the last search, and whether each touched before
// it (`touched`: sorted keys of the pairs touching then; keys survive a new active set).
void set_pair_keys(ContactState &C, const std::vector<std::array<PetscReal, 4>> &touched)
{
  const auto &pairs = C.grid.pairs();
  C.pair_keys.resize(pairs.size());
  C.pair_touched.resize(pairs.size());
  for (size_t p = 0; p < pairs.size(); ++p) {
    const PetscReal *ri = &C.records[kRecord * pairs[p].first], *rj = &C.records[kRecord * pairs[p].second];
    C.pair_keys[p]    = {ri[0], ri[1], rj[0], rj[1]};
    C.pair_touched[p] = std::binary_search(touched.begin(), touched.end(), C.pair_keys[p]);
  }
}

// A restart's first evaluation: the search of the checkpointed run again, from
// its coordinates, so the candidate list (and its order), the rebuild test and
// the touching flags are the ones the uninterrupted run has.
PetscErrorCode restore_search(FDem fd)
{
  ContactState  &C    = *fd->contact;
  const PetscInt nact = (PetscInt)C.owner_local.size();
  PetscFunctionBeginUser;
  C.restore_pending = false;
  bool same = (PetscInt)C.restore_keys.size() == 2 * nact && C.restore_xy.size() == C.xy.size();
  for (PetscInt s = 0; same && s < nact; ++s) same = C.records[kRecord * s] == C.restore_keys[2 * s] && C.records[kRecord * s + 1] == C.restore_keys[2 * s + 1];
  PetscCheck(same, PetscObjectComm((PetscObject)fd), PETSC_ERR_FILE_UNEXPECTED,
             "The checkpoint's contact elements (%" PetscInt_FMT ") are not those of this state (%" PetscInt_FMT "): the checkpoint (option -fdem_restart) is damaged or from another model",
             (PetscInt)C.restore_keys.size() / 2, nact);
  try {
    C.grid.build(C.restore_xy.data(), C.tri_nodes.data(), (int)nact, nullptr, C.buffer);
  } catch (const std::exception &ex) {
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Contact search of the checkpoint failed (%s): the checkpoint (option -fdem_restart) is damaged", ex.what());
  }
  std::sort(C.restore_touched.begin(), C.restore_touched.end());
  set_pair_keys(C, C.restore_touched);
  C.search_xy.swap(C.restore_xy);
  C.restore_xy.clear();
  C.restore_keys.clear();
  C.restore_touched.clear();
  C.grid_valid = true;
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode ContactSetFromOptions(FDem fd, PetscOptionItems *PetscOptionsObject)
{
  PetscFunctionBeginUser;
  if (!fd->contact) fd->contact = new ContactState();
  ContactState &C = *fd->contact;
  PetscBool     on = C.enabled ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool("-fdem_contact", "Contact between elements not glued by an intact joint (METHOD Sec. 5)", "FDemSetUp", on, &on, nullptr));
  C.enabled = on;
  PetscCall(PetscOptionsReal("-fdem_contact_penalty", "Contact penalty Ep of every region pair, 0: 10 x the largest E (Pa)", "FDemSetUp", C.penalty, &C.penalty, nullptr));
  PetscCall(PetscOptionsReal("-fdem_contact_friction", "Coulomb friction coefficient of every region pair (-)", "FDemSetUp", C.friction, &C.friction, nullptr));
  PetscCall(PetscOptionsReal("-fdem_contact_slip_velocity", "Slip speed below which friction is regularised (viscous) (m/s)", "FDemSetUp", C.slip_velocity_scale, &C.slip_velocity_scale, nullptr));
  PetscCall(PetscOptionsReal("-fdem_contact_buffer", "Detection buffer (Verlet skin); 0: a fifth of the median element size (m)", "FDemSetUp", C.buffer, &C.buffer, nullptr));
  PetscCall(PetscOptionsBool("-fdem_contact_conservative", "Exactly conservative nodal distribution of Munjiza's force (same resultant and torque)", "FDemSetUp", C.conservative, &C.conservative, nullptr));
  const MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscCall(CheckRealOption(comm, "-fdem_contact_penalty", C.penalty, C.penalty >= 0, ">= 0 (Pa; 0: 10 x the largest E)"));
  PetscCall(CheckRealOption(comm, "-fdem_contact_friction", C.friction, C.friction >= 0, ">= 0"));
  PetscCall(CheckRealOption(comm, "-fdem_contact_slip_velocity", C.slip_velocity_scale, C.slip_velocity_scale > 0, "positive (m/s)"));
  PetscCall(CheckRealOption(comm, "-fdem_contact_buffer", C.buffer, C.buffer >= 0, ">= 0 (m; 0: a fifth of the median element size)"));
  PetscFunctionReturn(0);
}

// Per region pair: -fdem_contact_<a>_<b>_penalty, -fdem_contact_<a>_<b>_friction (either order).
static PetscErrorCode pair_options(FDem fd, PetscOptionItems *PetscOptionsObject)
{
  ContactState &C = *fd->contact;
  const size_t  n = fd->regions.size();
  PetscFunctionBeginUser;
  PetscReal Emax = 0;
  for (auto &r : fd->regions) Emax = std::max(Emax, r.youngs_modulus);
  const PetscReal Ep = C.penalty > 0 ? C.penalty : 10 * Emax;
  C.pair_penalty.assign(n * n, Ep);
  C.pair_friction.assign(n * n, C.friction);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a; b < n; ++b) {
      char opt[256];
      PetscReal v;
      PetscBool set;
      for (int swap = 0; swap < 2; ++swap) {
        const std::string &A = fd->regions[swap ? b : a].name, &B = fd->regions[swap ? a : b].name;
        if (swap && a == b) break;
        PetscCall(PetscSNPrintf(opt, sizeof opt, "-fdem_contact_%s_%s_penalty", A.c_str(), B.c_str()));
        v = C.pair_penalty[a * n + b];
        PetscCall(PetscOptionsReal(opt, "Contact penalty of this region pair (Pa)", "FDemSetUp", v, &v, &set));
        if (set) PetscCall(CheckRealOption(PetscObjectComm((PetscObject)fd), opt, v, v >= 0, ">= 0 (Pa)"));
        if (set) C.pair_penalty[a * n + b] = C.pair_penalty[b * n + a] = v;
        PetscCall(PetscSNPrintf(opt, sizeof opt, "-fdem_contact_%s_%s_friction", A.c_str(), B.c_str()));
        v = C.pair_friction[a * n + b];
        PetscCall(PetscOptionsReal(opt, "Friction coefficient of this region pair (-)", "FDemSetUp", v, &v, &set));
        if (set) PetscCall(CheckRealOption(PetscObjectComm((PetscObject)fd), opt, v, v >= 0, ">= 0"));
        if (set) C.pair_friction[a * n + b] = C.pair_friction[b * n + a] = v;
      }
    }
  PetscFunctionReturn(0);
}

PetscErrorCode ContactSetUp(FDem fd)
{
  ContactState &C    = *fd->contact;
  MPI_Comm      comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  if (!C.enabled) PetscFunctionReturn(0);
  PetscOptionsBegin(comm, ((PetscObject)fd)->prefix, "FEM-DEM contact between region pairs", "FDem");
  PetscCall(pair_options(fd, PetscOptionsObject));
  PetscOptionsEnd();
  C.elem_force.assign(6 * fd->n_cells, 0.0);
  C.pair_force.assign(2 * fd->regions.size() * fd->regions.size(), 0.0);
  // Buffer: a fifth of the median element size.
  if (C.buffer == 0) {
    std::vector<PetscReal> h(fd->n_owned_cells);
    for (PetscInt e = 0; e < fd->n_owned_cells; ++e) h[e] = std::sqrt(2 * fd->elem_volume[e] / fd->thickness);
    PetscReal med = 0;
    if (!h.empty()) {
      std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
      med = h[h.size() / 2];
    }
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &med, 1, MPIU_REAL, MPIU_MAX, comm));
    C.buffer = 0.2 * med;
  }
  // Contact term of the stability estimate (decision 14): the bound of
  // contact/stability_bound.hh, valid for any triangle shape, through every
  // node of an element that can touch (a free or joint edge), against the
  // flattest such element anywhere (its smallest altitude, hmin_any).
  Vec                ml;
  const PetscScalar *m;
  PetscCall(DMGetLocalVector(fd->dm, &ml));
  PetscCall(DMGlobalToLocal(fd->dm, fd->mass, INSERT_VALUES, ml));
  PetscCall(VecGetArrayRead(ml, &m));
  const PetscReal Epmax = *std::max_element(C.pair_penalty.begin(), C.pair_penalty.end());
  std::vector<PetscReal> lmax(fd->n_owned_cells, 0.0), hmin(fd->n_owned_cells, 0.0);
  PetscReal              w2 = 0, hmin_any = PETSC_MAX_REAL;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) {
    bool free_edge = false;
    for (int k = 0; k < nen; ++k) free_edge = free_edge || fd->elem_edge_free[nen * e + k] || fd->elem_edge_joint[nen * e + k] >= 0;
    if (!free_edge) continue;
    const Eigen::Map<const contact::Tri> X(&fd->elem_Xref[kDim * nen * e]);
    contact::triangle_extent(X, &lmax[e], &hmin[e]);
    hmin_any = std::min(hmin_any, hmin[e]);
  }
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &hmin_any, 1, MPIU_REAL, MPIU_MIN, comm));
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    if (hmin[e] > 0)
      for (int k = 0; k < nen; ++k)
        w2 = std::max(w2, contact::contact_omega2_bound(Epmax * fd->thickness, lmax[e], hmin[e], hmin_any, m[fd->elem_uoff[nen * e + k]]));
  PetscCall(VecRestoreArrayRead(ml, &m));
  PetscCall(DMRestoreLocalVector(fd->dm, &ml));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &w2, 1, MPIU_REAL, MPIU_MAX, comm));
  C.omega2 = w2;
  PetscFunctionReturn(0);
}

PetscErrorCode ContactForces(FDem fd, const PetscScalar *u, bool energy)
{
  ContactState &C = *fd->contact;
  PetscFunctionBeginUser;
  std::fill(C.elem_force.begin(), C.elem_force.end(), 0.0);
  std::fill(C.pair_force.begin(), C.pair_force.end(), 0.0);
  C.energy = C.friction_power = 0;
  if (!C.enabled) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(EV_Contact, 0, 0, 0, 0));
  PetscCall(gather_active(fd, u));
  const PetscInt nact = (PetscInt)C.owner_local.size();
  auto set_exclude = [&C, fd]() {
    C.grid.set_exclude_callback([&C, fd](int i, int j) {
      const PetscReal *ri = &C.records[kRecord * i], *rj = &C.records[kRecord * j];
      const PetscInt   a = (PetscInt)ri[20], b = (PetscInt)rj[20];
      if (a == b && fd->regions[a].discretisation == Discretisation::fem) return true; // one shared-node body
      if (C.owner_local[i] < 0 && C.owner_local[j] < 0) return true;                 // another rank's pair
      return excluded(C, i, j);
    });
  };
  if (C.restore_pending) {
    set_exclude();
    PetscCall(restore_search(fd));
  }
  if (!C.grid_valid || C.grid.needs_rebuild(C.xy.data())) {
    PetscCall(PetscLogEventBegin(EV_Detect, 0, 0, 0, 0));
    set_exclude();
    // Pairs touching before the search (by element keys, which survive a new active set).
    std::vector<std::array<PetscReal, 4>> touched;
    for (size_t p = 0; p < C.pair_keys.size(); ++p)
      if (C.pair_touched[p]) touched.push_back(C.pair_keys[p]);
    std::sort(touched.begin(), touched.end());
    try {
      C.grid.build(C.xy.data(), C.tri_nodes.data(), (int)nact, nullptr, C.buffer);
    } catch (const std::exception &ex) {
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "Contact detection failed (%s): the state has probably blown up; reduce -ts_dt", ex.what());
    }
    set_pair_keys(C, touched);
    C.search_xy  = C.xy;
    C.grid_valid = true;
    C.searches++;
    PetscCall(PetscLogEventEnd(EV_Detect, 0, 0, 0, 0));
  }
  const size_t n  = fd->regions.size();
  PetscInt     touching = 0;
  const auto &pairs = C.grid.pairs();
  for (size_t p = 0; p < pairs.size(); ++p) {
    const int        i = pairs[p].first, j = pairs[p].second;
    const PetscReal *ri = &C.records[kRecord * i], *rj = &C.records[kRecord * j];
    const Eigen::Map<const contact::Tri> xi(ri + 2), xj(rj + 2), vi(ri + 8), vj(rj + 8);
    const PetscInt a = (PetscInt)ri[20], b = (PetscInt)rj[20];
    const PetscReal Ep = C.pair_penalty[a * n + b], mu = C.pair_friction[a * n + b];
    contact::ContactResult r = C.conservative ? contact::triangle_contact_conservative(xi, xj, Ep) : contact::triangle_contact(xi, xj, Ep, energy);
    const bool first_touch = r.touching && !C.pair_touched[p];
    C.pair_touched[p]      = r.touching;
    if (!r.touching) continue;
    int si[2], sj[2];
    // Rare: neither the faces of a broken joint nor corner neighbours just
    // unlinked, whose contact takes over from the joints' compression.
    if (first_touch && C.owner_local[i] >= 0 && shared_vertices(ri, rj, si, sj) == 0) {
      const PetscReal E = fd->thickness * (C.conservative || energy ? r.energy : contact::triangle_contact(xi, xj, Ep, true).energy);
      C.first_touches++;
      C.first_touch_energy += E;
      C.first_touch_largest = std::max(C.first_touch_largest, E);
    }
    if (mu > 0) contact::add_friction(r, xi, xj, vi, vj, mu, C.slip_velocity_scale);
    const PetscReal t = fd->thickness;
    if (C.owner_local[i] >= 0) {
      PetscReal *f = &C.elem_force[6 * C.owner_local[i]];
      for (int k = 0; k < nen; ++k)
        for (int d = 0; d < kDim; ++d) f[2 * k + d] += t * r.force_c(d, k);
      // This rank owns the pair's first element: it accounts for the pair.
      C.energy += t * r.energy;
      C.friction_power += t * r.friction_power;
      for (int d = 0; d < kDim; ++d) {
        const PetscReal on_b = -t * r.force_c.row(d).sum(); // force on b's element from a's
        C.pair_force[2 * (a * n + b) + d] += on_b;
        C.pair_force[2 * (b * n + a) + d] -= on_b;
      }
      touching++;
    }
    if (C.owner_local[j] >= 0) {
      PetscReal *f = &C.elem_force[6 * C.owner_local[j]];
      for (int k = 0; k < nen; ++k)
        for (int d = 0; d < kDim; ++d) f[2 * k + d] += t * r.force_t(d, k);
    }
  }
  C.pairs_touching = touching;
  PetscCall(PetscLogEventEnd(EV_Contact, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode ContactGetState(FDem fd, std::vector<PetscReal> *keys, std::vector<PetscReal> *search_xy, std::vector<PetscReal> *touched)
{
  PetscFunctionBeginUser;
  keys->clear();
  search_xy->clear();
  touched->clear();
  if (!fd->contact || !fd->contact->enabled) PetscFunctionReturn(0);
  const ContactState &C = *fd->contact;
  if (C.restore_pending) { // no evaluation since the restart: the state read is the state
    *keys = C.restore_keys;
    *search_xy = C.restore_xy;
    for (auto &k : C.restore_touched) touched->insert(touched->end(), k.begin(), k.end());
    PetscFunctionReturn(0);
  }
  const size_t nact = C.owner_local.size();
  if (!C.grid_valid) PetscFunctionReturn(0); // never evaluated
  for (size_t s = 0; s < nact; ++s) keys->insert(keys->end(), &C.records[kRecord * s], &C.records[kRecord * s + 2]);
  *search_xy = C.search_xy;
  for (size_t p = 0; p < C.pair_keys.size(); ++p)
    if (C.pair_touched[p]) touched->insert(touched->end(), C.pair_keys[p].begin(), C.pair_keys[p].end());
  PetscFunctionReturn(0);
}

PetscErrorCode ContactSetState(FDem fd, const std::vector<PetscReal> &keys, const std::vector<PetscReal> &search_xy, const std::vector<PetscReal> &touched)
{
  PetscFunctionBeginUser;
  if (!fd->contact || !fd->contact->enabled || keys.empty()) PetscFunctionReturn(0);
  ContactState &C   = *fd->contact;
  C.restore_pending = true;
  C.restore_keys    = keys;
  C.restore_xy      = search_xy;
  C.restore_touched.resize(touched.size() / 4);
  for (size_t p = 0; p < C.restore_touched.size(); ++p) std::copy(&touched[4 * p], &touched[4 * p] + 4, C.restore_touched[p].begin());
  PetscFunctionReturn(0);
}

PetscErrorCode ContactDestroy(FDem fd)
{
  PetscFunctionBeginUser;
  delete fd->contact;
  fd->contact = nullptr;
  PetscFunctionReturn(0);
}

} // namespace fdem
