// Contact phase of the force evaluation (METHOD.md Sec. 5), decomposed in
// space (DECISIONS.md 13): each rank keeps the elements
// it owns on a free surface (a vertex on the mesh boundary, another region
// not joined to it by interface joints, a broken joint) and a halo of other ranks' such elements near them, searches
// that list for candidate pairs with the cell grid (only when some node may
// have moved by half the buffer, or the active set changed), and every
// candidate pair touching an owned element gets Munjiza's potential force.
#include "contact/contact_assembly.hh"
#include "contact/contact_kernel.hh"
#include "contact/contact_kernel_3d.hh"
#include "contact/stability_bound.hh"
#include "contact/stability_bound_3d.hh"

#include <petscdmplex.h>
#include <petscsf.h>
#include <petsctime.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <tuple>

namespace fdem {

namespace {

// Sizes of the records, from the dimension (decision 29): in 2D those of
// decision 13 (record 22, search record 28, moving 12, region 66 reals).
// Record of an active element: key(dim) x(dn) v(dn) vertex(nen) region intact_mask corner_group(nen),
// dn = dim (dim + 1) coordinates of its nodes; vertex: the mesh vertex of each
// corner (global_vertex), which tells cells that share one from cells of two
// bodies that merely touch at the same coordinates (decision 30).
struct Layout {
  int dim, nen, dn, x, v, vertex, region, mask, group, record;
  int search_record; // sent at a search: the record and the node coordinates the search boxes come from
  int moving;        // sent every other evaluation to the ranks holding an element as halo: x v
  int tiles, region_size; // a rank's region at a search: kTiles^dim boxes, its active count, a blow-up flag
  int faces_at_vertex, far_ends, ring_entry; // a cell's corner as sent to its vertex's owner
};
constexpr int kTiles = 4;
Layout layout(int dim)
{
  Layout L;
  L.dim = dim;
  L.nen = dim + 1;
  L.dn  = dim * L.nen;
  L.x = dim, L.v = L.x + L.dn, L.vertex = L.v + L.dn, L.region = L.vertex + L.nen, L.mask = L.region + 1, L.group = L.mask + 1, L.record = L.group + L.nen;
  L.search_record = L.record + L.dn;
  L.moving        = 2 * L.dn;
  L.tiles         = dim == 3 ? kTiles * kTiles * kTiles : kTiles * kTiles;
  L.region_size   = 2 * dim * L.tiles + 2;
  L.faces_at_vertex = dim;     // the faces of a simplex through one of its vertices
  L.far_ends        = dim - 1; // their other vertices
  L.ring_entry      = 2 + dim + dim * (L.far_ends * dim + 1);
  return L;
}
const Layout &lay(FDem fd)
{
  static const Layout L2 = layout(2), L3 = layout(3);
  return fd->dim == 3 ? L3 : L2;
}

bool joint_broken(FDem fd, PetscInt j) { return JointBroken(fd->joints, j, fd->dim); }
bool joint_opened(FDem fd, PetscInt j) { return JointOpened(fd->joints, j, fd->dim); }

// Bit k set: edge k of element e is glued by an intact joint (also an interface
// joint, decision 25) or by the common nodes of a shared-node region, so that a walk
// around a vertex on a bonded interface links the glass there through the interlayer.
int intact_mask(FDem fd, PetscInt e)
{
  const int nen = fd->dim + 1;
  int       m   = 0;
  for (int k = 0; k < nen; ++k) {
    const PetscInt ej = fd->elem_face_joint[nen * e + k];
    if ((ej >= 0 && !joint_broken(fd, ej >> 1)) || fd->elem_face_shared[nen * e + k]) m |= 1 << k;
  }
  return m;
}

// An edge is open on the mesh boundary, against another region, or on a joint
// with at least one broken point (its faces may then gape arbitrarily wide,
// and a fragment can enter the gap; the two cells of that joint still stay
// out of contact with each other until the joint is fully broken, decision 12).
// In 3D the same (decision 29): a triangular joint broken at one point gapes
// there, while its two cells touch only once all three are (decision 28).
bool edge_open(FDem fd, PetscInt e, int k)
{
  const int      nen = fd->dim + 1;
  const PetscInt ej  = fd->elem_face_joint[nen * e + k];
  return fd->elem_face_free[nen * e + k] || (ej >= 0 && joint_opened(fd, ej >> 1));
}

// Messages to a few ranks (at most one per rank, by rank); the ranks that send
// to this one are found with PetscCommBuildTwoSided, so nothing is O(ranks) but
// its reduction. Received messages come in rank order (this rank's own included).
using Outbox   = std::map<PetscMPIInt, std::vector<PetscReal>>;
using Messages = std::vector<std::pair<PetscMPIInt, std::vector<PetscReal>>>;
PetscErrorCode exchange(MPI_Comm comm, PetscMPIInt tag, const Outbox &out, Messages *in, PetscReal *bytes)
{
  PetscMPIInt rank, size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  in->clear();
  std::vector<PetscMPIInt> to, counts;
  for (const auto &m : out)
    if (m.first != rank && !m.second.empty()) {
      to.push_back(m.first);
      counts.push_back((PetscMPIInt)m.second.size());
      *bytes += sizeof(PetscReal) * (PetscReal)m.second.size();
    }
  if (size > 1) {
    PetscMPIInt nfrom = 0, *from = nullptr, *fromcounts = nullptr;
    PetscCall(PetscCommBuildTwoSided(comm, 1, MPI_INT, (PetscMPIInt)to.size(), to.data(), counts.data(), &nfrom, &from, &fromcounts));
    in->resize(nfrom);
    std::vector<MPI_Request> req(nfrom + to.size());
    for (PetscMPIInt i = 0; i < nfrom; ++i) {
      (*in)[i].first = from[i];
      (*in)[i].second.resize(fromcounts[i]);
      PetscCallMPI(MPI_Irecv((*in)[i].second.data(), fromcounts[i], MPIU_REAL, from[i], tag, comm, &req[i]));
    }
    for (size_t i = 0; i < to.size(); ++i) PetscCallMPI(MPI_Isend(out.at(to[i]).data(), counts[i], MPIU_REAL, to[i], tag, comm, &req[nfrom + i]));
    PetscCallMPI(MPI_Waitall((PetscMPIInt)req.size(), req.data(), MPI_STATUSES_IGNORE));
    PetscCall(PetscFree(from));
    PetscCall(PetscFree(fromcounts));
  }
  const auto self = out.find(rank);
  if (self != out.end() && !self->second.empty()) in->emplace_back(rank, self->second);
  std::sort(in->begin(), in->end(), [](const auto &a, const auto &b) { return a.first < b.first; });
  PetscFunctionReturn(0);
}

// ---- activity and corner groups, per mesh vertex -------------------------
// The rank owning a mesh vertex (point SF root) keeps, for every cell around
// it, the cell's key and its two edges there (far end, glued, open). From
// them it decides what a serial run decides for that vertex: it is open when
// one of those edges is open, and two cells around it are in one corner
// group when a walk around it leads from one to the other across glued edges
// only (decision 11). Cells send their corners when a joint of theirs changes.

// Corner c of owned element e, as sent to its vertex's owner:
// vertex point there, id (nen e + c), key(dim), per face through the vertex
// (dim of them): its other vertices (dim - 1 far ends, dim coordinates each,
// in lexicographic order, so that the two cells of a face list them alike), state.
// In 2D the faces are the two edges at the vertex (decision 11); in 3D the
// three triangles, and the cells around a vertex form a graph, not a ring
// (decision 29). Its connected components over glued faces are the groups.
void ring_entry(FDem fd, PetscInt e, int c, PetscReal *out)
{
  const ContactState &C = *fd->contact;
  const Layout       &L = lay(fd);
  const int           dim = L.dim, nen = L.nen, mask = intact_mask(fd, e);
  out[0] = (PetscReal)C.corner_root[nen * e + c];
  out[1] = (PetscReal)(nen * e + c);
  for (int d = 0; d < dim; ++d) out[2 + d] = fd->elem_key[dim * e + d];
  PetscReal *o = out + 2 + dim;
  for (int k = 0; k < nen; ++k) { // face k: nodes k, ..., k + dim - 1 (decision 27)
    if ((c - k + nen) % nen >= dim) continue;
    std::array<std::array<PetscReal, 3>, 2> far{};
    int                                     nf = 0;
    for (int i = 0; i < dim; ++i) {
      const int a = (k + i) % nen;
      if (a == c) continue;
      for (int d = 0; d < dim; ++d) far[nf][d] = fd->elem_Xref[dim * (nen * e + a) + d];
      nf++;
    }
    if (nf == 2 && far[1] < far[0]) std::swap(far[0], far[1]);
    for (int f = 0; f < nf; ++f)
      for (int d = 0; d < dim; ++d) *o++ = far[f][d];
    *o++ = (((mask >> k) & 1) ? 1 : 0) | (edge_open(fd, e, k) ? 2 : 0);
  }
}

// Corner groups of the cells around one vertex: the position, in key order,
// of the group's first cell; -1 for all when no edge there is open.
// The label does not depend on the order in which the links are found (the
// smallest position of the component), so 2D's rings give decision 11's groups.
void ring_groups(const std::vector<ContactState::RingEntry> &ring, int faces, std::vector<PetscInt> *label)
{
  const size_t        n = ring.size();
  std::vector<size_t> by_key(n), pos(n);
  std::iota(by_key.begin(), by_key.end(), 0);
  std::sort(by_key.begin(), by_key.end(), [&](size_t a, size_t b) { return ring[a].key < ring[b].key; });
  for (size_t i = 0; i < n; ++i) pos[by_key[i]] = i;
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  bool open = false;
  for (size_t a = 0; a < n; ++a)
    for (int s = 0; s < faces; ++s) {
      open = open || (ring[a].state[s] & 2);
      if (!(ring[a].state[s] & 1)) continue;
      for (size_t b = a + 1; b < n; ++b)
        for (int t = 0; t < faces; ++t)
          if ((ring[b].state[t] & 1) && ring[a].q[s] == ring[b].q[t]) {
            const size_t x = root(pos[a]), y = root(pos[b]);
            parent[std::max(x, y)] = std::min(x, y);
          }
    }
  label->resize(n);
  for (size_t a = 0; a < n; ++a) (*label)[a] = open ? (PetscInt)root(pos[a]) : -1;
}

// The active set after joint points broke (all: every corner, at the first
// evaluation): the changed cells' corners go to their vertices' owners, which
// send back the groups of every cell around each vertex that changed.
PetscErrorCode update_activity(FDem fd, bool all)
{
  ContactState &C = *fd->contact;
  const Joints &J = fd->joints;
  const Layout &L = lay(fd);
  const int     nen = L.nen, kRingEntry = L.ring_entry;
  PetscFunctionBeginUser;
  std::vector<char> changed(fd->n_owned_cells, all ? 1 : 0);
  for (PetscInt j = 0; j < J.size(); ++j) {
    const char seen = (joint_opened(fd, j) ? 1 : 0) | (joint_broken(fd, j) ? 2 : 0);
    if (seen == C.joint_seen[j]) continue;
    C.joint_seen[j] = seen;
    for (int side = 0; side < 2; ++side)
      if (J.cells[2 * j + side] < fd->n_owned_cells) changed[J.cells[2 * j + side]] = 1;
  }
  Outbox out;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    if (changed[e])
      for (int c = 0; c < nen; ++c) {
        std::vector<PetscReal> &m = out[C.corner_rank[nen * e + c]];
        m.resize(m.size() + kRingEntry);
        ring_entry(fd, e, c, &m[m.size() - kRingEntry]);
      }
  Messages in;
  PetscReal bytes = 0;
  PetscCall(exchange(C.comm, C.tag, out, &in, &bytes));
  if (all)
    for (auto &r : C.rings) r.clear();
  std::vector<PetscInt> dirty;
  for (const auto &m : in)
    for (size_t i = 0; i < m.second.size(); i += kRingEntry) {
      const PetscReal        *d = &m.second[i];
      ContactState::RingEntry E{m.first, (PetscInt)d[1], {}, {}, {}};
      for (int k = 0; k < L.dim; ++k) E.key[k] = d[2 + k];
      const PetscReal *o = d + 2 + L.dim;
      for (int s = 0; s < L.faces_at_vertex; ++s) {
        for (int f = 0; f < L.far_ends; ++f)
          for (int k = 0; k < L.dim; ++k) E.q[s][3 * f + k] = *o++;
        E.state[s] = (int)*o++;
      }
      const PetscInt v = (PetscInt)d[0];
      std::vector<ContactState::RingEntry> &ring = C.rings[v];
      auto hit = std::find_if(ring.begin(), ring.end(), [&](const ContactState::RingEntry &x) { return x.rank == E.rank && x.id == E.id; });
      if (hit == ring.end()) ring.push_back(E);
      else *hit = E;
      dirty.push_back(v);
    }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  Outbox                replies;
  std::vector<PetscInt> label;
  for (PetscInt v : dirty) {
    ring_groups(C.rings[v], L.faces_at_vertex, &label);
    for (size_t a = 0; a < label.size(); ++a) {
      std::vector<PetscReal> &m = replies[C.rings[v][a].rank];
      m.push_back((PetscReal)C.rings[v][a].id);
      m.push_back((PetscReal)label[a]);
    }
  }
  PetscCall(exchange(C.comm, C.tag, replies, &in, &bytes));
  for (const auto &m : in)
    for (size_t i = 0; i < m.second.size(); i += 2) C.corner_group[(PetscInt)m.second[i]] = (PetscInt)m.second[i + 1];
  C.local_active.clear();
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    if (*std::max_element(&C.corner_group[nen * e], &C.corner_group[nen * e] + nen) >= 0) C.local_active.push_back(e);
  C.bytes_search += bytes;
  PetscFunctionReturn(0);
}

// Mesh vertex of every owned element corner: the rank owning it and its point there.
PetscErrorCode vertex_owners(FDem fd)
{
  ContactState &C  = *fd->contact;
  DM            dm = fd->dm;
  const int     dim = fd->dim, nen = dim + 1;
  PetscFunctionBeginUser;
  PetscMPIInt rank, size;
  PetscCallMPI(MPI_Comm_rank(C.comm, &rank));
  PetscCallMPI(MPI_Comm_size(C.comm, &size));
  PetscCheck(size <= (1 << 20), C.comm, PETSC_ERR_SUP, "Contact names mesh vertices by (rank, point) in one double: at most 2^20 ranks, not %d", (int)size);
  PetscInt           vStart, vEnd, pStart, pEnd, nroots, nleaves;
  const PetscInt    *ilocal;
  const PetscSFNode *iremote;
  PetscSF            sf;
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vStart, &vEnd));
  PetscCall(DMPlexGetChart(dm, &pStart, &pEnd));
  PetscCall(DMGetPointSF(dm, &sf));
  PetscCall(PetscSFGetGraph(sf, &nroots, &nleaves, &ilocal, &iremote));
  std::vector<PetscInt> leaf(pEnd - pStart, -1);
  for (PetscInt i = 0; i < nleaves && iremote; ++i) leaf[(ilocal ? ilocal[i] : i) - pStart] = i;
  Vec                coords;
  PetscSection       cs;
  const PetscScalar *xv;
  PetscCall(DMGetCoordinatesLocal(dm, &coords));
  PetscCall(DMGetCoordinateSection(dm, &cs));
  PetscCall(VecGetArrayRead(coords, &xv));
  C.corner_rank.assign(nen * fd->n_owned_cells, -1);
  C.corner_root.assign(nen * fd->n_owned_cells, -1);
  C.corner_group.assign(nen * fd->n_owned_cells, -1);
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) {
    PetscInt *closure = nullptr, nc;
    PetscCall(DMPlexGetTransitiveClosure(dm, fd->elem_point[e], PETSC_TRUE, &nc, &closure));
    for (PetscInt i = 0; i < nc; ++i) {
      const PetscInt p = closure[2 * i];
      if (p < vStart || p >= vEnd) continue;
      PetscInt off;
      PetscCall(PetscSectionGetOffset(cs, p, &off));
      for (int c = 0; c < nen; ++c)
        if (std::equal(xv + off, xv + off + dim, &fd->elem_Xref[dim * (nen * e + c)])) {
          const PetscInt l = leaf[p - pStart];
          C.corner_rank[nen * e + c] = l >= 0 ? (PetscMPIInt)iremote[l].rank : rank;
          C.corner_root[nen * e + c] = l >= 0 ? iremote[l].index : p;
        }
    }
    PetscCall(DMPlexRestoreTransitiveClosure(dm, fd->elem_point[e], PETSC_TRUE, &nc, &closure));
    for (int c = 0; c < nen; ++c) PetscCheck(C.corner_rank[nen * e + c] >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "An element's corner matches none of its mesh vertices");
  }
  PetscCall(VecRestoreArrayRead(coords, &xv));
  C.rings.assign(pEnd, {});
  C.joint_seen.assign(fd->joints.size(), 0);
  PetscFunctionReturn(0);
}

// ---- the local list: owned active elements and their halo ----------------

// The moving part of element e's record: current coordinates x = X + u and velocities
// (and the coordinates once more into xy, when given). A template on the dimension: it
// runs for every active element in every evaluation.
template <int dim>
void fill_motion_dim(FDem fd, PetscInt e, const PetscScalar *u, PetscReal *r, PetscReal *xy)
{
  constexpr int    nen = dim + 1, x = dim, v = dim + dim * nen; // Layout's x and v
  const PetscReal *X    = &fd->elem_Xref[dim * nen * e];
  const PetscInt  *uoff = &fd->elem_uoff[nen * e], *voff = &fd->elem_voff[nen * e];
  for (int k = 0; k < nen; ++k)
    for (int d = 0; d < dim; ++d) {
      const PetscReal c = X[dim * k + d] + u[uoff[k] + d];
      r[x + dim * k + d] = c;
      r[v + dim * k + d] = u[voff[k] + d];
      if (xy) xy[dim * k + d] = c;
    }
}
void fill_motion(FDem fd, PetscInt e, const PetscScalar *u, PetscReal *r, PetscReal *xy = nullptr)
{
  if (fd->dim == 3) fill_motion_dim<3>(fd, e, u, r, xy);
  else fill_motion_dim<2>(fd, e, u, r, xy);
}

// One number for mesh vertex `root` of rank `rank` (point SF root), the same
// on every rank and exact in a double (ranks below 2^20, points below 2^32).
PetscReal global_vertex(PetscMPIInt rank, PetscInt root) { return (PetscReal)rank * 4294967296.0 + (PetscReal)root; }

// Record of owned element e from the local displacements u.
void fill_record(FDem fd, PetscInt e, const PetscScalar *u, PetscReal *r)
{
  const ContactState &C = *fd->contact;
  const Layout       &L = lay(fd);
  const int           dim = L.dim, nen = L.nen;
  for (int d = 0; d < dim; ++d) r[d] = fd->elem_key[dim * e + d];
  fill_motion(fd, e, u, r);
  for (int k = 0; k < nen; ++k) r[L.vertex + k] = global_vertex(C.corner_rank[nen * e + k], C.corner_root[nen * e + k]);
  r[L.region] = fd->elem_region[e];
  r[L.mask]   = intact_mask(fd, e);
  for (int c = 0; c < nen; ++c) r[L.group + c] = C.corner_group[nen * e + c];
}

// Search box of a simplex (dim (dim + 1) coordinates): exactly ContactGrid's, each side
// grown by half the buffer, so that a box meeting another's here meets it there.
struct Box {
  std::array<PetscReal, 3> lo{}, hi{};
};
Box search_box(const PetscReal *xy, int dim, PetscReal half)
{
  Box b;
  for (int d = 0; d < dim; ++d) b.lo[d] = b.hi[d] = xy[d];
  for (int k = 1; k <= dim; ++k)
    for (int d = 0; d < dim; ++d) {
      b.lo[d] = std::min(b.lo[d], xy[dim * k + d]);
      b.hi[d] = std::max(b.hi[d], xy[dim * k + d]);
    }
  for (int d = 0; d < dim; ++d) {
    b.lo[d] -= half;
    b.hi[d] += half;
  }
  return b;
}
bool overlap(const Box &a, const Box &b, int dim)
{
  for (int d = 0; d < dim; ++d)
    if (!(a.lo[d] <= b.hi[d] && b.lo[d] <= a.hi[d])) return false;
  return true;
}

// Current coordinates and velocities of the owned active elements into their records.
// Only the motion changes between searches: the rest of the record (the intact mask
// asks joint_broken() per face) is not made again (it was 8.4% of C6's instructions).
void refresh_owned(FDem fd, const PetscScalar *u)
{
  ContactState &C = *fd->contact;
  const Layout &L = lay(fd);
  for (size_t i = 0; i < C.local_active.size(); ++i) {
    const PetscInt s = C.own_pos[i];
    PetscReal     *r = &C.records[L.record * s];
    fill_motion(fd, C.local_active[i], u, r, &C.xy[L.dn * s]);
  }
}

// Some owned active node has moved more than half the buffer since the last
// search (ContactGrid::needs_rebuild's test; NaN counts as moved).
bool owned_moved(const ContactState &C, const Layout &L)
{
  const PetscReal limit2 = 0.25 * C.buffer * C.buffer;
  for (PetscInt s : C.own_pos)
    for (int k = 0; k < L.nen; ++k) {
      PetscReal r2 = 0;
      for (int d = 0; d < L.dim; ++d) {
        const PetscReal dx = C.xy[L.dn * s + L.dim * k + d] - C.search_xy[L.dn * s + L.dim * k + d];
        r2 += dx * dx;
      }
      if (!(r2 <= limit2)) return true;
    }
  return false;
}

// Every evaluation between searches: the halo's coordinates and velocities
// from their owners, only to the ranks holding them.
PetscErrorCode refresh_halo(FDem fd)
{
  ContactState &C = *fd->contact;
  const Layout &L = lay(fd);
  const int     kMoving = L.moving, kRecord = L.record;
  PetscFunctionBeginUser;
  size_t ns = 0, nr = 0;
  for (auto &m : C.halo_send) ns += m.second.size();
  for (auto &m : C.halo_recv) nr += m.second.size();
  if (ns + nr == 0) PetscFunctionReturn(0);
  C.send_buf.resize(kMoving * ns);
  C.recv_buf.resize(kMoving * nr);
  std::vector<MPI_Request> req;
  req.reserve(C.halo_send.size() + C.halo_recv.size());
  size_t at = 0;
  for (auto &m : C.halo_recv) {
    req.emplace_back();
    PetscCallMPI(MPI_Irecv(&C.recv_buf[at], (PetscMPIInt)(kMoving * m.second.size()), MPIU_REAL, m.first, C.tag_moving, C.comm, &req.back()));
    at += kMoving * m.second.size();
  }
  at = 0;
  for (auto &m : C.halo_send) {
    for (size_t i = 0; i < m.second.size(); ++i) std::copy(&C.records[kRecord * C.own_pos[m.second[i]] + L.x], &C.records[kRecord * C.own_pos[m.second[i]] + L.x + kMoving], &C.send_buf[at + kMoving * i]);
    req.emplace_back();
    PetscCallMPI(MPI_Isend(&C.send_buf[at], (PetscMPIInt)(kMoving * m.second.size()), MPIU_REAL, m.first, C.tag_moving, C.comm, &req.back()));
    at += kMoving * m.second.size();
  }
  PetscCallMPI(MPI_Waitall((PetscMPIInt)req.size(), req.data(), MPI_STATUSES_IGNORE));
  at = 0;
  for (auto &m : C.halo_recv)
    for (PetscInt s : m.second) {
      std::copy(&C.recv_buf[at], &C.recv_buf[at + kMoving], &C.records[kRecord * s + L.x]);
      std::copy(&C.recv_buf[at], &C.recv_buf[at + L.dn], &C.xy[L.dn * s]);
      at += kMoving;
    }
  C.bytes_sent += sizeof(PetscReal) * (PetscReal)(kMoving * ns);
  PetscFunctionReturn(0);
}

// Element keys of the candidate pairs of the last search, and whether each touched before
// it (`touched`: sorted keys of the pairs touching then; keys survive a new active set).
void set_pair_keys(ContactState &C, const Layout &L, const std::vector<ContactState::PairKey> &touched)
{
  const auto &pairs = C.pairs();
  C.pair_keys.resize(pairs.size());
  C.pair_touched.resize(pairs.size());
  for (size_t p = 0; p < pairs.size(); ++p) {
    const PetscReal *ri = &C.records[L.record * pairs[p].first], *rj = &C.records[L.record * pairs[p].second];
    C.pair_keys[p] = {};
    for (int d = 0; d < L.dim; ++d) C.pair_keys[p][d] = ri[d], C.pair_keys[p][L.dim + d] = rj[d];
    C.pair_touched[p] = std::binary_search(touched.begin(), touched.end(), C.pair_keys[p]);
  }
}

// A search: the ranks' regions (a few boxes that hold their owned active
// elements' search boxes) are all-gathered, every owned active element goes to each rank
// whose region its box meets, and the grid is built over the owned and
// received elements in key order. The boxes come from the current
// coordinates, or from `from` (6 per owned active element: a restart's
// checkpointed search). A pair of elements on ranks r and q is a candidate
// when their boxes meet; then each box meets a box of the other's rank's
// region, so both ranks hold both elements.
PetscErrorCode search(FDem fd, const PetscScalar *u, const std::vector<PetscReal> *from, const std::vector<ContactState::PairKey> &touched)
{
  ContactState &C = *fd->contact;
  const Layout &L = lay(fd);
  const int     dim = L.dim, dn = L.dn, kRecord = L.record, kSearchRecord = L.search_record, kRegion = L.region_size, nt = L.tiles;
  PetscMPIInt   rank, size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(C.comm, &rank));
  PetscCallMPI(MPI_Comm_size(C.comm, &size));
  const size_t           nown = C.local_active.size();
  const PetscReal        half = 0.5 * C.buffer;
  std::vector<PetscReal> own(kSearchRecord * nown);
  std::vector<Box>       box(nown);
  // This rank's region: the owned boxes' bounding box cut into kTiles x kTiles
  // tiles, each shrunk to the boxes whose centres lie in it (a rank holding
  // pieces of several bodies, or a fragment flung far, is not one big box);
  // then the active count and whether a coordinate is not finite.
  bool finite = true;
  Box  all;
  for (int d = 0; d < dim; ++d) all.lo[d] = PETSC_MAX_REAL, all.hi[d] = PETSC_MIN_REAL;
  for (size_t i = 0; i < nown; ++i) {
    PetscReal *r = &own[kSearchRecord * i];
    fill_record(fd, C.local_active[i], u, r);
    std::copy(from ? &(*from)[dn * i] : r + L.x, from ? &(*from)[dn * i + dn] : r + L.x + dn, r + kRecord);
    box[i] = search_box(r + kRecord, dim, half);
    PetscReal sum = 0;
    for (int d = 0; d < dim; ++d) sum += box[i].lo[d] + box[i].hi[d];
    finite = finite && std::isfinite(sum);
    for (int d = 0; d < dim; ++d) all.lo[d] = std::min(all.lo[d], box[i].lo[d]), all.hi[d] = std::max(all.hi[d], box[i].hi[d]);
  }
  // Tile t's box: lo(dim) hi(dim) at 2 dim t.
  std::vector<PetscReal> region(kRegion);
  for (int t = 0; t < nt; ++t)
    for (int d = 0; d < dim; ++d) region[2 * dim * t + d] = PETSC_MAX_REAL, region[2 * dim * t + dim + d] = PETSC_MIN_REAL;
  auto tile = [](PetscReal c, PetscReal lo, PetscReal hi) {
    PetscReal f = hi > lo ? (c - lo) / (hi - lo) * kTiles : 0;
    f = std::min<PetscReal>(std::max<PetscReal>(f, 0), kTiles - 1); // NaN -> 0
    return (int)f;
  };
  if (finite)
    for (size_t i = 0; i < nown; ++i) {
      int t = 0;
      for (int d = dim - 1; d >= 0; --d) t = kTiles * t + tile(0.5 * (box[i].lo[d] + box[i].hi[d]), all.lo[d], all.hi[d]);
      PetscReal *R = &region[2 * dim * t];
      for (int d = 0; d < dim; ++d) R[d] = std::min(R[d], box[i].lo[d]), R[dim + d] = std::max(R[dim + d], box[i].hi[d]);
    }
  region[kRegion - 2] = (PetscReal)nown;
  region[kRegion - 1] = finite ? 0 : 1;
  std::vector<PetscReal> regions(kRegion * size);
  PetscCallMPI(MPI_Allgather(region.data(), kRegion, MPIU_REAL, regions.data(), kRegion, MPIU_REAL, C.comm));
  C.n_active_global = 0;
  for (PetscMPIInt q = 0; q < size; ++q) {
    C.n_active_global += (PetscInt)regions[kRegion * q + kRegion - 2];
    PetscCheck(regions[kRegion * q + kRegion - 1] == 0, PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "Contact detection met a non-finite node coordinate: the state has probably blown up; reduce -ts_dt");
  }
  C.tiles.clear();
  for (int t = 0; t < nt; ++t)
    if (region[2 * dim * t] <= region[2 * dim * t + dim]) C.tiles.insert(C.tiles.end(), &region[2 * dim * t], &region[2 * dim * t + 2 * dim]);
  Outbox out;
  C.halo_send.clear();
  for (PetscMPIInt q = 0; q < size; ++q) {
    if (q == rank) continue;
    std::vector<Box> tiles;
    for (int t = 0; t < nt; ++t) {
      const PetscReal *R = &regions[kRegion * q + 2 * dim * t];
      if (!(R[0] <= R[dim])) continue;
      Box b;
      for (int d = 0; d < dim; ++d) b.lo[d] = R[d], b.hi[d] = R[dim + d];
      tiles.push_back(b);
    }
    std::vector<PetscInt> sent;
    for (size_t i = 0; i < nown; ++i)
      for (const Box &R : tiles)
        if (overlap(box[i], R, dim)) {
          sent.push_back((PetscInt)i);
          break;
        }
    if (sent.empty()) continue;
    std::vector<PetscReal> &m = out[q];
    for (PetscInt i : sent) m.insert(m.end(), &own[kSearchRecord * i], &own[kSearchRecord * i + kSearchRecord]);
    C.halo_send.emplace_back(q, std::move(sent));
  }
  Messages in;
  PetscCall(exchange(C.comm, C.tag, out, &in, &C.bytes_search));
  // The local list in key order: owned first (index i), then the halo.
  struct Item {
    const PetscReal *r;
    PetscInt         elem;        // owned: local element; halo: -1
    PetscInt         at, message; // owned: index into local_active; halo: position in its message
  };
  std::vector<Item> items;
  for (size_t i = 0; i < nown; ++i) items.push_back({&own[kSearchRecord * i], C.local_active[i], (PetscInt)i, -1});
  for (size_t m = 0; m < in.size(); ++m)
    for (size_t i = 0; i < in[m].second.size() / kSearchRecord; ++i) items.push_back({&in[m].second[kSearchRecord * i], -1, (PetscInt)i, (PetscInt)m});
  std::sort(items.begin(), items.end(), [dim](const Item &a, const Item &b) { return std::lexicographical_compare(a.r, a.r + dim, b.r, b.r + dim); });
  const PetscInt n = (PetscInt)items.size();
  C.records.resize(kRecord * n);
  C.search_xy.resize(dn * n);
  C.xy.resize(dn * n);
  C.owner_local.assign(n, -1);
  C.own_pos.assign(nown, -1);
  C.halo_recv.assign(in.size(), {});
  for (size_t m = 0; m < in.size(); ++m) C.halo_recv[m] = {in[m].first, std::vector<PetscInt>(in[m].second.size() / kSearchRecord)};
  for (PetscInt s = 0; s < n; ++s) {
    const Item &it = items[s];
    std::copy(it.r, it.r + kRecord, &C.records[kRecord * s]);
    std::copy(it.r + kRecord, it.r + kSearchRecord, &C.search_xy[dn * s]);
    std::copy(it.r + L.x, it.r + L.x + dn, &C.xy[dn * s]);
    if (it.elem >= 0) {
      C.owner_local[s] = it.elem;
      C.own_pos[it.at] = s;
    } else C.halo_recv[it.message].second[it.at] = s;
  }
  C.last_halo = n - (PetscInt)nown;
  C.tri_nodes.resize(L.nen * n);
  std::iota(C.tri_nodes.begin(), C.tri_nodes.end(), 0);
  try {
    if (dim == 3) C.grid3.build(C.search_xy.data(), C.tri_nodes.data(), (int)n, nullptr, C.buffer);
    else C.grid.build(C.search_xy.data(), C.tri_nodes.data(), (int)n, nullptr, C.buffer);
  } catch (const std::exception &ex) {
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "Contact detection failed (%s): the state has probably blown up; reduce -ts_dt", ex.what());
  }
  set_pair_keys(C, L, touched);
  C.grid_valid = true;
  PetscFunctionReturn(0);
}

// Pairs that never touch through contact (decided on reference positions,
// sorted elements i and j):
// - glued: they share a face (dim reference points) whose joint is not
//   fully broken (its compression holds the faces apart, decisions 12, 28);
// - corner neighbours (one shared mesh vertex; in 3D also an edge, two)
//   while the cells around a shared vertex still link them (corner group).
//   Their corners overlap whenever the glued glass around the vertex is
//   compressed, which those joints already resist; counting it again as
//   contact stiffens the model far beyond the critical step (measured: unstable
//   at 0.3 of it). Once every way around each shared vertex crosses a fully
//   broken joint or a free face, the two cells are separate pieces there and
//   touch (decisions 11, 29).
// Faces behind a fully broken joint share dim vertices and do touch.
// Shared means the same mesh vertex, not the same reference coordinates: two
// bodies meshed apart that meet with zero gap (the glass in its channel) have
// coincident vertices that link nothing, and a corner group label is a
// position within one vertex's ring, meaningless against another vertex's
// (decision 30).
int shared_vertices(const PetscReal *ra, const PetscReal *rb, const Layout &L, int sa[3], int sb[3])
{
  const PetscReal *Va = ra + L.vertex, *Vb = rb + L.vertex;
  int              shared = 0;
  for (int k = 0; k < L.nen; ++k)
    for (int l = 0; l < L.nen; ++l)
      if (Va[k] == Vb[l]) {
        if (shared < 3) sa[shared] = k, sb[shared] = l;
        shared++;
      }
  return shared;
}

bool excluded(const ContactState &C, const Layout &L, PetscInt i, PetscInt j)
{
  const PetscReal *ri = &C.records[L.record * i], *rj = &C.records[L.record * j];
  int              si[3] = {-1, -1, -1}, sj[3] = {-1, -1, -1};
  const int        shared = shared_vertices(ri, rj, L, si, sj);
  if (shared == 0) return false;
  if (shared < L.dim) {
    for (int s = 0; s < shared; ++s) {
      const PetscReal gi = ri[L.group + si[s]], gj = rj[L.group + sj[s]];
      if (gi < 0 || gi == gj) return true;
    }
    return false;
  }
  // The shared face of i: the one opposite its unshared slot n, face (n + 1) mod nen (decision 27).
  int n = 0;
  while (n < L.nen && std::find(si, si + shared, n) != si + shared) ++n;
  const int k = (n + 1) % L.nen;
  return ((int)ri[L.mask] >> k) & 1;
}

// A restart's first evaluation: the search of the checkpointed run again,
// from its coordinates, so that the candidate list, the rebuild test and the
// touching flags are the uninterrupted run's. When joint points broke at the
// checkpointed step the active set has grown since that search, and the
// uninterrupted run searches again now: so does this one.
PetscErrorCode restore_search(FDem fd, const PetscScalar *u, bool *searched_anew)
{
  ContactState &C = *fd->contact;
  const int     dim = fd->dim, dn = lay(fd).dn;
  PetscFunctionBeginUser;
  C.restore_pending = false;
  const PetscInt         rows = (PetscInt)(C.restore_keys.size() / dim), nown = (PetscInt)C.local_active.size();
  std::vector<PetscReal> from(dn * nown);
  PetscInt               found[2] = {0, nown};
  for (PetscInt i = 0; i < nown; ++i) {
    const PetscReal *key = &fd->elem_key[dim * C.local_active[i]];
    PetscInt         lo = 0, hi = rows;
    while (lo < hi) {
      const PetscInt mid = (lo + hi) / 2;
      if (std::lexicographical_compare(&C.restore_keys[dim * mid], &C.restore_keys[dim * mid + dim], key, key + dim)) lo = mid + 1;
      else hi = mid;
    }
    if (lo < rows && std::equal(key, key + dim, &C.restore_keys[dim * lo])) {
      std::copy(&C.restore_xy[dn * lo], &C.restore_xy[dn * lo + dn], &from[dn * i]);
      found[0]++;
    }
  }
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, found, 2, MPIU_INT, MPI_SUM, C.comm));
  PetscCheck(found[0] == rows, C.comm, PETSC_ERR_FILE_UNEXPECTED,
             "The checkpoint's contact elements (%" PetscInt_FMT ") are not those of this state (%" PetscInt_FMT "): the checkpoint (option -fdem_restart) is damaged or from another model", rows,
             found[1]);
  std::sort(C.restore_touched.begin(), C.restore_touched.end());
  *searched_anew = found[1] != rows;
  PetscCall(search(fd, u, *searched_anew ? nullptr : &from, C.restore_touched));
  C.restore_xy.clear();
  C.restore_keys.clear();
  C.restore_touched.clear();
  PetscFunctionReturn(0);
}

// The pair kernels of each dimension (contact_kernel.hh, contact_kernel_3d.hh).
template <int dim>
struct PairKernel;
template <>
struct PairKernel<2> {
  using Simplex = contact::Tri;
  using Result  = contact::ContactResult;
  static Result conservative(const Simplex &a, const Simplex &b, PetscReal Ep) { return contact::triangle_contact_conservative(a, b, Ep); }
  static Result munjiza(const Simplex &a, const Simplex &b, PetscReal Ep, bool energy) { return contact::triangle_contact(a, b, Ep, energy); }
  static void   friction(Result &r, const Simplex &xa, const Simplex &xb, const Simplex &va, const Simplex &vb, PetscReal mu, PetscReal vs) { contact::add_friction(r, xa, xb, va, vb, mu, vs); }
};
template <>
struct PairKernel<3> {
  using Simplex = contact::Tet;
  using Result  = contact::TetContactResult;
  static Result conservative(const Simplex &a, const Simplex &b, PetscReal Ep) { return contact::tet_contact_conservative(a, b, Ep); }
  static Result munjiza(const Simplex &a, const Simplex &b, PetscReal Ep, bool energy) { return contact::tet_contact(a, b, Ep, energy); }
  static void   friction(Result &r, const Simplex &xa, const Simplex &xb, const Simplex &va, const Simplex &vb, PetscReal mu, PetscReal vs) { contact::add_friction_3d(r, xa, xb, va, vb, mu, vs); }
};

// Some face plane of one simplex has every node of the other more than `gap` beyond it
// (dim (dim + 1) node coordinates each; either orientation). A candidate pair whose
// simplices are that far apart at a search cannot touch before the next: every node moves
// less than half the buffer in between, so the plane shifted by half the buffer still
// separates their convex hulls when gap is the buffer. Most of the boxes that meet do so
// only because tetrahedra are slanted: C6 kept 17,294 such pairs, all without a shared
// vertex, two thirds of them with their boxes meeting, and rejected each one in every step.
template <int dim>
bool apart_beyond(const PetscReal *xa, const PetscReal *xb, PetscReal gap)
{
  using Vec = Eigen::Matrix<PetscReal, dim, 1>;
  constexpr int nen = dim + 1;
  for (int side = 0; side < 2; ++side) {
    const PetscReal *x = side ? xb : xa, *y = side ? xa : xb;
    for (int k = 0; k < nen; ++k) { // the face opposite node k
      const Vec o = Eigen::Map<const Vec>(x + dim * ((k + 1) % nen));
      Vec       n;
      if constexpr (dim == 2) {
        const Vec e = Eigen::Map<const Vec>(x + dim * ((k + 2) % nen)) - o;
        n << e.y(), -e.x();
      } else {
        n = (Eigen::Map<const Vec>(x + dim * ((k + 2) % nen)) - o).cross(Eigen::Map<const Vec>(x + dim * ((k + 3) % nen)) - o);
      }
      const PetscReal len = n.norm();
      if (!(len > 0)) continue;
      if (n.dot(Eigen::Map<const Vec>(x + dim * k) - o) > 0) n = -n; // outward: away from node k
      PetscReal nearest = PETSC_MAX_REAL;
      for (int i = 0; i < nen; ++i) nearest = std::min(nearest, n.dot(Eigen::Map<const Vec>(y + dim * i) - o));
      if (nearest > gap * len) return true;
    }
  }
  return false;
}

// The bounding boxes of two simplices (dim (dim + 1) node coordinates each) do not meet.
template <int dim>
inline bool boxes_apart(const PetscReal *xa, const PetscReal *xb)
{
  for (int d = 0; d < dim; ++d) {
    PetscReal alo = xa[d], ahi = xa[d], blo = xb[d], bhi = xb[d];
    for (int k = 1; k <= dim; ++k) {
      alo = std::min(alo, xa[dim * k + d]);
      ahi = std::max(ahi, xa[dim * k + d]);
      blo = std::min(blo, xb[dim * k + d]);
      bhi = std::max(bhi, xb[dim * k + d]);
    }
    if (alo > bhi || blo > ahi) return true;
  }
  return false;
}

// Forces of every candidate pair of the last search touching an owned element,
// summed per element in the pair order (decision 13); returns the pairs this rank accounts for.
template <int dim>
PetscInt pair_forces(FDem fd, bool energy)
{
  using K = PairKernel<dim>;
  ContactState &C = *fd->contact;
  const Layout &L = lay(fd);
  constexpr int nen = dim + 1, dn = dim * nen;
  const int     kRecord = L.record;
  const size_t n  = fd->regions.size();
  PetscInt     touching = 0;
  const auto &pairs = C.pairs();
  for (size_t p = 0; p < pairs.size(); ++p) {
    const int        i = pairs[p].first, j = pairs[p].second;
    const PetscReal *ri = &C.records[kRecord * i], *rj = &C.records[kRecord * j];
    // Most candidate pairs do not touch: their bounding boxes are apart. Say so before
    // the kernel, which would also find no overlap, but only after setting up its result
    // (a quarter of the 3D contact phase on the Hertz case went to rejected pairs).
    if (boxes_apart<dim>(ri + L.x, rj + L.x)) {
      C.pair_touched[p] = false;
      continue;
    }
    const Eigen::Map<const typename K::Simplex> xi(ri + L.x), xj(rj + L.x), vi(ri + L.v), vj(rj + L.v);
    const PetscInt a = (PetscInt)ri[L.region], b = (PetscInt)rj[L.region];
    const PetscReal Ep = C.pair_penalty[a * n + b], mu = C.pair_friction[a * n + b];
    typename K::Result r = C.conservative ? K::conservative(xi, xj, Ep) : K::munjiza(xi, xj, Ep, energy);
    const bool first_touch = r.touching && !C.pair_touched[p];
    C.pair_touched[p]      = r.touching;
    if (!r.touching) continue;
    int si[3], sj[3];
    // Rare: neither the faces of a broken joint nor corner neighbours just
    // unlinked, whose contact takes over from the joints' compression.
    if (first_touch && C.owner_local[i] >= 0 && shared_vertices(ri, rj, L, si, sj) == 0) {
      const PetscReal E = fd->thickness * (C.conservative || energy ? r.energy : K::munjiza(xi, xj, Ep, true).energy);
      C.first_touches++;
      C.first_touch_energy += E;
      C.first_touch_largest = std::max(C.first_touch_largest, E);
    }
    if (mu > 0) K::friction(r, xi, xj, vi, vj, mu, C.slip_velocity_scale);
    const PetscReal t = fd->thickness;
    if (C.owner_local[i] >= 0) {
      PetscReal *f = &C.elem_force[dn * C.owner_local[i]];
      for (int k = 0; k < nen; ++k)
        for (int d = 0; d < dim; ++d) f[dim * k + d] += t * r.force_c(d, k);
      // This rank owns the pair's first element: it accounts for the pair.
      C.friction_power += t * r.friction_power;
      if (energy) {
        C.energy += t * r.energy;
        for (int d = 0; d < dim; ++d) {
          const PetscReal on_b = -t * r.force_c.row(d).sum(); // force on b's element from a's
          C.pair_force[dim * (a * n + b) + d] += on_b;
          C.pair_force[dim * (b * n + a) + d] += -on_b;
        }
      }
      touching++;
    }
    if (C.owner_local[j] >= 0) {
      PetscReal *f = &C.elem_force[dn * C.owner_local[j]];
      for (int k = 0; k < nen; ++k)
        for (int d = 0; d < dim; ++d) f[dim * k + d] += t * r.force_t(d, k);
    }
  }
  return touching;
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
  PetscCall(PetscOptionsBool("-fdem_contact_view", "Print each rank's contact traffic in the run summary: active and halo elements, pairs, bytes sent, time", "FDemSetUp", C.view, &C.view, nullptr));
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
  C.dim = fd->dim;
  PetscCall(PetscCommDuplicate(comm, &C.comm, &C.tag));
  PetscCall(PetscCommGetNewTag(C.comm, &C.tag_moving));
  PetscCall(vertex_owners(fd));
  const Layout &L       = lay(fd);
  auto          exclude = [&C, fd, &L](int i, int j) {
    const PetscReal *ri = &C.records[L.record * i], *rj = &C.records[L.record * j];
    const PetscInt   a = (PetscInt)ri[L.region], b = (PetscInt)rj[L.region];
    if (a == b && fd->regions[a].discretisation == Discretisation::fem) return true; // one shared-node body
    if (C.owner_local[i] < 0 && C.owner_local[j] < 0) return true;                 // both in the halo: their ranks' pair
    if (excluded(C, L, i, j)) return true;
    const PetscReal *xi = &C.search_xy[L.dn * i], *xj = &C.search_xy[L.dn * j];  // where the grid has them
    return L.dim == 3 ? apart_beyond<3>(xi, xj, C.buffer) : apart_beyond<2>(xi, xj, C.buffer);
  };
  C.grid.set_exclude_callback(exclude);
  C.grid3.set_exclude_callback(exclude);
  PetscOptionsBegin(comm, ((PetscObject)fd)->prefix, "FEM-DEM contact between region pairs", "FDem");
  PetscCall(pair_options(fd, PetscOptionsObject));
  PetscOptionsEnd();
  C.elem_force.assign(L.dn * fd->n_cells, 0.0);
  C.pair_force.assign(L.dim * fd->regions.size() * fd->regions.size(), ExactSum());
  // Buffer: a fifth of the median element size (the legs of a right-angled corner of that area, volume).
  if (C.buffer == 0) {
    std::vector<PetscReal> h(fd->n_owned_cells);
    for (PetscInt e = 0; e < fd->n_owned_cells; ++e) h[e] = L.dim == 3 ? std::cbrt(6 * fd->elem_volume[e]) : std::sqrt(2 * fd->elem_volume[e] / fd->thickness);
    PetscReal med = 0;
    if (!h.empty()) {
      std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
      med = h[h.size() / 2];
    }
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &med, 1, MPIU_REAL, MPIU_MAX, comm));
    C.buffer = 0.2 * med;
  }
  // Contact term of the stability estimate (decision 14): the bound of
  // contact/stability_bound.hh (stability_bound_3d.hh), valid for any simplex shape, through every
  // node of an element that can touch (a free or joint face), against the
  // flattest such element anywhere (its smallest altitude, hmin_any).
  Vec                ml;
  const PetscScalar *m;
  PetscCall(DMGetLocalVector(fd->dm, &ml));
  PetscCall(DMGlobalToLocal(fd->dm, fd->mass, INSERT_VALUES, ml));
  PetscCall(VecGetArrayRead(ml, &m));
  const PetscReal Epmax = *std::max_element(C.pair_penalty.begin(), C.pair_penalty.end());
  std::vector<PetscReal> lmax(fd->n_owned_cells, 0.0), hmin(fd->n_owned_cells, 0.0);
  PetscReal              w2 = 0, hmin_any = PETSC_MAX_REAL;
  const int              nen = L.nen;
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e) {
    bool free_edge = false;
    for (int k = 0; k < nen; ++k) free_edge = free_edge || fd->elem_face_free[nen * e + k] || fd->elem_face_joint[nen * e + k] >= 0;
    if (!free_edge) continue;
    if (L.dim == 3) contact::tetrahedron_extent(Eigen::Map<const contact::Tet>(&fd->elem_Xref[L.dn * e]), &lmax[e], &hmin[e]); // lmax: the largest face area
    else contact::triangle_extent(Eigen::Map<const contact::Tri>(&fd->elem_Xref[L.dn * e]), &lmax[e], &hmin[e]);
    hmin_any = std::min(hmin_any, hmin[e]);
  }
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &hmin_any, 1, MPIU_REAL, MPIU_MIN, comm));
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    if (hmin[e] > 0)
      for (int k = 0; k < nen; ++k) {
        const PetscReal mk = m[fd->elem_uoff[nen * e + k]];
        w2 = std::max(w2, L.dim == 3 ? contact::contact_omega2_bound_3d(Epmax, lmax[e], hmin[e], hmin_any, mk) : contact::contact_omega2_bound(Epmax * fd->thickness, lmax[e], hmin[e], hmin_any, mk));
      }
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
  if (energy) {
    std::fill(C.pair_force.begin(), C.pair_force.end(), ExactSum());
    C.energy = ExactSum();
  }
  C.friction_power = 0;
  if (!C.enabled) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(EV_Contact, 0, 0, 0, 0));
  PetscLogDouble t0;
  PetscCall(PetscTime(&t0));
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(C.comm, &size));
  // One reduction per evaluation: joint points broken anywhere (the active set
  // changes only then: they break in the post-step commit) and whether any
  // rank's active node has moved by half the buffer since the last search.
  const Layout &L = lay(fd);
  if (C.grid_valid) refresh_owned(fd, u);
  PetscInt g[2] = {fd->joints.n_broken_points, C.grid_valid && owned_moved(C, L) ? 1 : 0};
  PetscLogDouble w0, w1;
  PetscCall(PetscTime(&w0));
  if (size > 1) PetscCall(MPIU_Allreduce(MPI_IN_PLACE, g, 2, MPIU_INT, MPI_SUM, C.comm));
  PetscCall(PetscTime(&w1));
  C.seconds_waiting += w1 - w0;
  if (C.active_signature < 0 || g[0] != C.active_signature) {
    PetscCall(update_activity(fd, C.active_signature < 0));
    C.active_signature = g[0];
    C.grid_valid       = false;
  }
  bool search_now = !C.grid_valid || g[1] > 0;
  if (C.restore_pending) {
    bool anew = false;
    PetscCall(restore_search(fd, u, &anew));
    if (anew) C.searches++;
    PetscInt moved = owned_moved(C, L) ? 1 : 0;
    if (size > 1) PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &moved, 1, MPIU_INT, MPI_SUM, C.comm));
    search_now = moved > 0;
  }
  if (search_now) {
    PetscCall(PetscLogEventBegin(EV_Detect, 0, 0, 0, 0));
    // Pairs touching before the search (by element keys, which survive a new active set).
    std::vector<ContactState::PairKey> touched;
    for (size_t p = 0; p < C.pair_keys.size(); ++p)
      if (C.pair_touched[p]) touched.push_back(C.pair_keys[p]);
    std::sort(touched.begin(), touched.end());
    PetscCall(search(fd, u, nullptr, touched));
    C.searches++;
    PetscCall(PetscLogEventEnd(EV_Detect, 0, 0, 0, 0));
  } else {
    PetscCall(PetscTime(&w0));
    PetscCall(refresh_halo(fd));
    PetscCall(PetscTime(&w1));
    C.seconds_waiting += w1 - w0;
  }
  C.pairs_touching = fd->dim == 3 ? pair_forces<3>(fd, energy) : pair_forces<2>(fd, energy);
  PetscLogDouble t1;
  PetscCall(PetscTime(&t1));
  C.evaluations++;
  C.seconds += t1 - t0;
  C.sum_owned += (PetscReal)C.local_active.size();
  C.sum_halo += (PetscReal)(C.owner_local.size() - C.local_active.size());
  C.sum_pairs += (PetscReal)C.pairs().size();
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
  PetscMPIInt         rank, size;
  PetscCallMPI(MPI_Comm_rank(C.comm, &rank));
  PetscCallMPI(MPI_Comm_size(C.comm, &size));
  if (C.restore_pending) { // no evaluation since the restart: the state read is the state
    if (rank == 0) {
      *keys      = C.restore_keys;
      *search_xy = C.restore_xy;
      for (auto &k : C.restore_touched) touched->insert(touched->end(), k.begin(), k.end());
    }
    PetscFunctionReturn(0);
  }
  if (!C.grid_valid) PetscFunctionReturn(0); // never evaluated
  const Layout &L = lay(fd);
  const int     dim = L.dim, dn = L.dn, row = dim + dn;
  for (size_t p = 0; p < C.pair_keys.size(); ++p)
    if (C.pair_touched[p]) touched->insert(touched->end(), C.pair_keys[p].begin(), C.pair_keys[p].begin() + 2 * dim);
  // Owned active elements: key and search coordinates, gathered on rank 0 in key order.
  std::vector<PetscReal> mine;
  for (PetscInt s : C.own_pos) {
    mine.insert(mine.end(), &C.records[L.record * s], &C.records[L.record * s + dim]);
    mine.insert(mine.end(), &C.search_xy[dn * s], &C.search_xy[dn * s + dn]);
  }
  int              n = (int)mine.size();
  std::vector<int> counts(size), displs(size);
  PetscCallMPI(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, C.comm));
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<PetscReal> all(rank == 0 ? (size_t)displs[size - 1] + counts[size - 1] : 0);
  PetscCallMPI(MPI_Gatherv(mine.data(), n, MPIU_REAL, all.data(), counts.data(), displs.data(), MPIU_REAL, 0, C.comm));
  std::vector<size_t> perm(all.size() / row);
  std::iota(perm.begin(), perm.end(), 0);
  std::sort(perm.begin(), perm.end(), [&](size_t a, size_t b) { return std::lexicographical_compare(&all[row * a], &all[row * a + dim], &all[row * b], &all[row * b + dim]); });
  for (size_t i : perm) {
    keys->insert(keys->end(), &all[row * i], &all[row * i + dim]);
    search_xy->insert(search_xy->end(), &all[row * i + dim], &all[row * i + row]);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ContactSetState(FDem fd, const std::vector<PetscReal> &keys, const std::vector<PetscReal> &search_xy, const std::vector<PetscReal> &touched)
{
  PetscFunctionBeginUser;
  if (!fd->contact || !fd->contact->enabled || keys.empty()) PetscFunctionReturn(0);
  ContactState &C   = *fd->contact;
  const int     dim = fd->dim, dn = lay(fd).dn;
  PetscCheck(search_xy.size() * dim == dn * keys.size(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
             "The checkpoint's contact tables do not match (%zu keys, %zu coordinates): the checkpoint (option -fdem_restart) is damaged", keys.size() / dim, search_xy.size() / dn);
  // Key order (as written), so that each rank finds its elements by bisection.
  std::vector<size_t> perm(keys.size() / dim);
  std::iota(perm.begin(), perm.end(), 0);
  std::stable_sort(perm.begin(), perm.end(), [&](size_t a, size_t b) { return std::lexicographical_compare(&keys[dim * a], &keys[dim * a + dim], &keys[dim * b], &keys[dim * b + dim]); });
  C.restore_pending = true;
  C.restore_keys.clear();
  C.restore_xy.clear();
  for (size_t i : perm) {
    C.restore_keys.insert(C.restore_keys.end(), &keys[dim * i], &keys[dim * i + dim]);
    C.restore_xy.insert(C.restore_xy.end(), &search_xy[dn * i], &search_xy[dn * i + dn]);
  }
  C.restore_touched.assign(touched.size() / (2 * dim), ContactState::PairKey{});
  for (size_t p = 0; p < C.restore_touched.size(); ++p) std::copy(&touched[2 * dim * p], &touched[2 * dim * p] + 2 * dim, C.restore_touched[p].begin());
  PetscFunctionReturn(0);
}

void ContactResetStatistics(FDem fd)
{
  if (!fd->contact) return;
  ContactState &C = *fd->contact;
  C.evaluations   = 0;
  C.sum_owned = C.sum_halo = C.sum_pairs = C.bytes_sent = C.bytes_search = C.seconds = C.seconds_waiting = 0;
}

PetscErrorCode ContactView(FDem fd)
{
  PetscFunctionBeginUser;
  if (!fd->contact || !fd->contact->enabled) PetscFunctionReturn(0);
  const ContactState &C = *fd->contact;
  PetscMPIInt         rank, size;
  PetscCallMPI(MPI_Comm_rank(C.comm, &rank));
  PetscCallMPI(MPI_Comm_size(C.comm, &size));
  const PetscReal ev = C.evaluations > 0 ? (PetscReal)C.evaluations : 1;
  // Per evaluation: owned active, halo, candidate pairs, bytes of the halo refresh, bytes of searches and activity updates.
  PetscReal mine[5] = {C.sum_owned / ev, C.sum_halo / ev, C.sum_pairs / ev, C.bytes_sent / ev, C.bytes_search / ev}, sum[5], max[5];
  PetscCall(MPIU_Allreduce(mine, sum, 5, MPIU_REAL, MPIU_SUM, C.comm));
  PetscCall(MPIU_Allreduce(mine, max, 5, MPIU_REAL, MPIU_MAX, C.comm));
  if (size > 1)
    PetscCall(PetscPrintf(C.comm, "Summary: contact across %d ranks, per evaluation: %.0f active elements owned, %.0f received as halo (largest rank: %.0f), %.0f bytes sent (largest rank: %.0f; searches %.0f)\n", size,
                          (double)sum[0], (double)sum[1], (double)max[1], (double)(sum[3] + sum[4]), (double)(max[3] + max[4]), (double)sum[4]));
  if (!C.view) PetscFunctionReturn(0);
  const PetscReal per = C.sum_owned + C.sum_halo > 0 ? 1e9 * C.seconds / (C.sum_owned + C.sum_halo) : 0;
  std::string tiles;
  const size_t tw = 2 * (size_t)fd->dim;
  for (size_t t = 0; t < C.tiles.size(); t += tw) {
    for (size_t i = 0; i < tw; ++i) {
      char b[32];
      PetscCall(PetscSNPrintf(b, sizeof b, " %.17g", (double)C.tiles[t + i]));
      tiles += b;
    }
    tiles += ";";
  }
  PetscCall(PetscSynchronizedPrintf(C.comm,
                                    "Contact view: rank %d: owned active %.1f, halo %.1f, candidate pairs %.1f, bytes sent %.1f (halo refresh) + %.1f (searches, activity), per evaluation over %" PetscInt_FMT
                                    "; contact %.3f s (%.1f ns per held element per evaluation), of which %.3f s in the per-evaluation reduction and halo refresh; at the last search: halo %" PetscInt_FMT ", region of %zu boxes:%s\n",
                                    rank, (double)mine[0], (double)mine[1], (double)mine[2], (double)mine[3], (double)mine[4], C.evaluations, (double)C.seconds, (double)per, (double)C.seconds_waiting, C.last_halo,
                                    C.tiles.size() / tw, tiles.c_str()));
  PetscCall(PetscSynchronizedFlush(C.comm, PETSC_STDOUT));
  PetscFunctionReturn(0);
}

PetscErrorCode ContactDestroy(FDem fd)
{
  PetscFunctionBeginUser;
  if (fd->contact && fd->contact->comm != MPI_COMM_NULL) PetscCall(PetscCommDestroy(&fd->contact->comm));
  delete fd->contact;
  fd->contact = nullptr;
  PetscFunctionReturn(0);
}

} // namespace fdem
