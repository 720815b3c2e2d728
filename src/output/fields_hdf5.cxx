// Field output (docs/OUTPUT.md): exploded per-cell-node mesh in fields.h5, the
// reference geometry once and per step the fields that warp and colour it, written
// collectively with HDF5 on PETSc's file (optionally deflated), and the XDMF files
// that ParaView's Xdmf3 readers open, written by rank 0.
#include "core/fdem_impl.hh"

#include <petscviewerhdf5.h>

#include <cstdlib>
#include <string>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <type_traits>

#include <Eigen/Eigenvalues>

namespace fdem {

namespace {

constexpr int kVec = 3;     // vectors have 3 components in 2D too (z = 0): ParaView warps and glyphs only 3-component vectors
constexpr int kTensor = 9;  // stress as a full 3x3 tensor, row-major (XDMF "Tensor"; its "Tensor6" order differs from VTK's)

// First row of this rank and the total number of rows when every rank has n_local.
PetscErrorCode row_offset(MPI_Comm comm, PetscInt n_local, PetscInt *offset, PetscInt *total)
{
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  *offset = 0;
  PetscCallMPI(MPI_Exscan(&n_local, offset, 1, MPIU_INT, MPI_SUM, comm));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) *offset = 0;
  PetscCallMPI(MPIU_Allreduce(&n_local, total, 1, MPIU_INT, MPI_SUM, comm));
  PetscFunctionReturn(0);
}

// Whether every component of an absolute HDF5 path exists (H5Lexists needs the parents).
bool link_exists(hid_t file, const std::string &path)
{
  for (size_t at = path.find('/', 1);; at = path.find('/', at + 1)) {
    const std::string part = path.substr(0, at);
    if (H5Lexists(file, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (at == std::string::npos) return true;
  }
}

// The dataset `path` of n_local rows of `width` values per rank, rows of lower ranks
// first (1-D when width is 1). Written with HDF5 directly (collective), so that
// -fdem_output_compression can deflate it; adds its stored size to *bytes.
template <class T>
PetscErrorCode write_rows(FDem fd, const std::string &path, PetscInt n_local, int width, const T *data, double *bytes)
{
  static_assert(std::is_same<T, PetscReal>::value || std::is_same<T, PetscInt>::value, "reals or indices");
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscInt offset, total;
  hid_t    file;
  PetscFunctionBeginUser;
  PetscCall(row_offset(comm, n_local, &offset, &total));
  PetscCall(PetscViewerHDF5GetFileId(fd->h5, &file));
  const hid_t   type = std::is_same<T, PetscReal>::value ? H5T_NATIVE_DOUBLE : (sizeof(PetscInt) == 8 ? H5T_NATIVE_INT64 : H5T_NATIVE_INT32);
  const int     rank = width > 1 ? 2 : 1;
  const hsize_t dims[2] = {(hsize_t)total, (hsize_t)width}, start[2] = {(hsize_t)offset, 0}, count[2] = {(hsize_t)n_local, (hsize_t)width};
  hsize_t       stored = 0;
  PetscCall(CheckedHDF5(comm, fd->fields_path.c_str(), "write", [&]() -> PetscErrorCode {
    if (link_exists(file, path) && H5Ldelete(file, path.c_str(), H5P_DEFAULT) < 0) return PETSC_ERR_LIB; // a step written again
    const hid_t fs = H5Screate_simple(rank, dims, nullptr), ms = H5Screate_simple(rank, count, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE), lcpl = H5Pcreate(H5P_LINK_CREATE), dxpl = H5Pcreate(H5P_DATASET_XFER);
    herr_t      err = H5Pset_create_intermediate_group(lcpl, 1);
    if (fd->output_compression > 0 && total > 0) {
      // Chunks of about 64k values: large enough for deflate, small enough for HDF5's 1 MB chunk cache.
      const hsize_t chunk[2] = {std::min<hsize_t>(dims[0], std::max<hsize_t>(1, 65536 / width)), (hsize_t)width};
      err = std::min(err, H5Pset_chunk(dcpl, rank, chunk));
      err = std::min(err, H5Pset_deflate(dcpl, (unsigned)fd->output_compression));
    }
    err = std::min(err, H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE)); // required for compressed parallel writes
    if (n_local > 0) err = std::min(err, H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr));
    else err = std::min(err, std::min(H5Sselect_none(fs), H5Sselect_none(ms)));
    const hid_t ds = err < 0 ? -1 : H5Dcreate2(file, path.c_str(), type, fs, lcpl, dcpl, H5P_DEFAULT);
    if (ds >= 0) {
      err = std::min(err, H5Dwrite(ds, type, ms, fs, dxpl, data));
      stored = H5Dget_storage_size(ds);
      err = std::min(err, H5Dclose(ds));
    } else err = -1;
    H5Pclose(dxpl), H5Pclose(lcpl), H5Pclose(dcpl), H5Sclose(ms), H5Sclose(fs);
    return err < 0 ? PETSC_ERR_LIB : 0;
  }));
  *bytes += (double)stored;
  PetscFunctionReturn(0);
}

// n_local rows of `width` reals filled by fill(i, row pointer), as write_rows.
PetscErrorCode write_real_rows(FDem fd, const std::string &path, PetscInt n_local, int width, const std::function<void(PetscInt, PetscReal *)> &fill, double *bytes)
{
  std::vector<PetscReal> a((size_t)n_local * width, 0.0);
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n_local; ++i) fill(i, &a[(size_t)width * i]);
  PetscCall(write_rows(fd, path, n_local, width, a.data(), bytes));
  PetscFunctionReturn(0);
}

PetscErrorCode set_cell_offset(FDem fd)
{
  PetscInt total;
  PetscFunctionBeginUser;
  PetscCall(row_offset(PetscObjectComm((PetscObject)fd), fd->n_owned_cells, &fd->cell_offset, &total));
  PetscFunctionReturn(0);
}

// The reference mesh, once: every step's displacement warps it (docs/OUTPUT.md).
PetscErrorCode write_mesh(FDem fd)
{
  double        &b   = fd->fields_mesh_bytes;
  const PetscInt dim = fd->dim, nen = dim + 1;
  PetscFunctionBeginUser;
  PetscCall(set_cell_offset(fd));
  std::vector<PetscInt> conn(nen * fd->n_owned_cells);
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    for (int k = 0; k < nen; ++k) conn[nen * e + k] = nen * (fd->cell_offset + e) + k;
  PetscCall(write_rows(fd, "/mesh/cells", fd->n_owned_cells, nen, conn.data(), &b));
  PetscCall(write_real_rows(fd, "/mesh/reference", nen * fd->n_owned_cells, (int)dim, [&](PetscInt i, PetscReal *r) {
    const PetscInt n = fd->elem_nodes[i];
    for (int d = 0; d < dim; ++d) r[d] = fd->node_X[dim * n + d];
  }, &b));
  PetscCall(write_real_rows(fd, "/mesh/region", fd->n_owned_cells, 1, [&](PetscInt e, PetscReal *r) { r[0] = fd->elem_region[e]; }, &b));
  PetscCall(write_real_rows(fd, "/mesh/cell_key", fd->n_owned_cells, (int)dim, [&](PetscInt e, PetscReal *r) {
    for (int d = 0; d < dim; ++d) r[d] = fd->elem_key[dim * e + d];
  }, &b));
  PetscFunctionReturn(0);
}

std::string data_item(const std::string &path, long n, int bs, const char *type = "Float", int prec = 8)
{
  char buf[512];
  if (bs > 1) std::snprintf(buf, sizeof buf, "<DataItem Format=\"HDF\" NumberType=\"%s\" Precision=\"%d\" Dimensions=\"%ld %d\">fields.h5:%s</DataItem>", type, prec, n, bs, path.c_str());
  else std::snprintf(buf, sizeof buf, "<DataItem Format=\"HDF\" NumberType=\"%s\" Precision=\"%d\" Dimensions=\"%ld\">fields.h5:%s</DataItem>", type, prec, n, path.c_str());
  return buf;
}

std::string attribute(const char *name, const char *type, const char *center, const std::string &path, long n, int bs)
{
  return std::string(" <Attribute Name=\"") + name + "\" AttributeType=\"" + type + "\" Center=\"" + center + "\">" + data_item(path, n, bs) + "</Attribute>\n";
}

PetscErrorCode write_xdmf(FDem fd, const char *name, const std::string &grids)
{
  char  path[PETSC_MAX_PATH_LEN];
  FILE *fp;
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/%s", fd->output_dir, name));
  PetscCall(OpenText(fd, path, "w", &fp));
  PetscCall(WriteText(fd, fp, path,
                      std::string("<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n<Grid Name=\"") + name +
                        "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" + grids + "</Grid>\n</Domain>\n</Xdmf>\n"));
  PetscCall(CloseText(fd, &fp, path));
  PetscFunctionReturn(0);
}

// The XDMF grid entries of one field output (step, time, damaged joints): the cells on
// the reference geometry, and the damaged joints (an empty grid, no topology, when there
// are none: the Xdmf3 readers abort on empty data items), so both files have every time.
void xdmf_entries(FDem fd, PetscInt step, PetscReal t, PetscInt nd_global)
{
  char group[64];
  std::snprintf(group, sizeof group, "/steps/%08ld", (long)step);
  const std::string s = group;
  const long        N = fd->n_cells_global, Nj = nd_global;
  const int         dim = (int)fd->dim, nen = dim + 1;
  const std::string xy = dim == 3 ? "XYZ" : "XY";
  char              head[256];
  std::snprintf(head, sizeof head, "<Grid Name=\"step %ld\" GridType=\"Uniform\"><Time Value=\"%.9e\"/>\n", (long)step, (double)t);
  std::string g = head;
  g += std::string(" <Topology TopologyType=\"") + (dim == 3 ? "Tetrahedron" : "Triangle") + "\" NumberOfElements=\"" + std::to_string(N) + "\">" +
       data_item("/mesh/cells", N, nen, "Int", sizeof(PetscInt)) + "</Topology>\n";
  g += " <Geometry GeometryType=\"" + xy + "\">" + data_item("/mesh/reference", nen * N, dim) + "</Geometry>\n";
  g += attribute("displacement", "Vector", "Node", s + "/displacement", nen * N, kVec);
  g += attribute("velocity", "Vector", "Node", s + "/velocity", nen * N, kVec);
  g += attribute("stress", "Tensor", "Cell", s + "/stress", N, kTensor);
  g += attribute("max_principal_stress", "Scalar", "Cell", s + "/max_principal_stress", N, 1);
  if (fd->has_interlayer) g += attribute("max_principal_stretch", "Scalar", "Cell", s + "/max_principal_stretch", N, 1);
  g += attribute("damage", "Scalar", "Cell", s + "/damage", N, 1);
  g += attribute("fragment", "Scalar", "Cell", s + "/fragment", N, 1);
  g += attribute("region", "Scalar", "Cell", "/mesh/region", N, 1);
  g += "</Grid>\n";
  fd->xdmf_cells += g;
  std::string j = head;
  if (Nj > 0) {
    const std::string sj = s + "/joints";
    // A joint is drawn as its face: a line of 2 points in 2D, a triangle of 3 in 3D.
    const std::string topology = dim == 3 ? "TopologyType=\"Triangle\"" : "TopologyType=\"Polyline\" NodesPerElement=\"2\"";
    j += " <Topology " + topology + " NumberOfElements=\"" + std::to_string(Nj) + "\">" + data_item(sj + "/cells", Nj, dim, "Int", sizeof(PetscInt)) + "</Topology>\n";
    j += " <Geometry GeometryType=\"" + xy + "\">" + data_item(sj + "/reference", dim * Nj, dim) + "</Geometry>\n";
    j += attribute("displacement", "Vector", "Node", sj + "/displacement", dim * Nj, kVec);
    j += attribute("damage", "Scalar", "Cell", sj + "/damage", Nj, 1);
    j += attribute("broken", "Scalar", "Cell", sj + "/broken", Nj, 1);
    j += attribute("point_damage", "Scalar", "Node", sj + "/point_damage", dim * Nj, 1);
    j += attribute("dissipated", "Scalar", "Cell", sj + "/dissipated", Nj, 1);
    if (fd->n_interface_joints_global > 0) j += attribute("interface", "Scalar", "Cell", sj + "/interface", Nj, 1); // 1: between regions (decision 25)
  }
  j += "</Grid>\n";
  fd->xdmf_joints += j;
}

PetscErrorCode write_xdmf_files(FDem fd)
{
  PetscFunctionBeginUser;
  PetscCall(write_xdmf(fd, "fields.xdmf", fd->xdmf_cells));
  PetscCall(write_xdmf(fd, "joints.xdmf", fd->xdmf_joints));
  PetscFunctionReturn(0);
}

// Cauchy stress as a 3x3 tensor: the in-plane part from the kernel; in 2D sigma_zz is 0 in
// plane stress and, in plane strain (E_zz = 0), S_zz/J = lambda tr(E)/J (METHOD Sec. 1);
// sigma_xz = sigma_yz = 0.
template <int dim> Eigen::Matrix3d cell_stress(FDem fd, PetscInt e, const PetscScalar *u)
{
  constexpr int         nen = dim + 1;
  kernels::NodeMat<dim> ue; // displacements: the kernel forms the strain from their differences
  for (int k = 0; k < nen; ++k)
    for (int d = 0; d < dim; ++d) ue(d, k) = u[fd->node_u[fd->elem_nodes[nen * e + k]] + d];
  const Eigen::Map<const kernels::Mat<dim>> inv(&fd->elem_X0inv[dim * dim * e]);
  const kernels::ElasticConstants          &c = fd->regions[fd->elem_region[e]].elastic;
  const kernels::Mat<dim>                   s = kernels::cauchy_stress<dim>(ue, inv, c);
  Eigen::Matrix3d                           S = Eigen::Matrix3d::Zero();
  S.topLeftCorner<dim, dim>() = 0.5 * (s + s.transpose()); // F S F^T / J is symmetric to round-off: write it exactly so
  if (dim == 2 && fd->plane_strain) {
    const kernels::Mat<dim> H = kernels::edge_matrix<dim>(ue) * inv;
    const double            trE = (0.5 * (H + H.transpose() + H.transpose() * H)).trace();
    S(2, 2) = c.lambda * trE / (H + kernels::Mat<dim>::Identity()).determinant();
  }
  return S;
}

Eigen::Matrix3d cell_stress(FDem fd, PetscInt e, const PetscScalar *u) { return fd->dim == 3 ? cell_stress<3>(fd, e, u) : cell_stress<2>(fd, e, u); }

// The largest in-plane principal stretch of cell e: sqrt of the largest eigenvalue of F^T F.
// (Interlayer cells: 2D only, region options.)
PetscReal max_principal_stretch(FDem fd, PetscInt e, const PetscScalar *u)
{
  constexpr int       dim = 2, nen = dim + 1;
  kernels::NodeMat<dim> ue;
  for (int k = 0; k < nen; ++k)
    for (int d = 0; d < dim; ++d) ue(d, k) = u[fd->node_u[fd->elem_nodes[nen * e + k]] + d];
  const Eigen::Map<const kernels::Mat<dim>> inv(&fd->elem_X0inv[dim * dim * e]);
  const kernels::Mat<dim>                   F = kernels::edge_matrix<dim>(ue) * inv + kernels::Mat<dim>::Identity();
  const kernels::Mat<dim>                   C = F.transpose() * F;
  return std::sqrt(Eigen::SelfAdjointEigenSolver<kernels::Mat<dim>>(C, Eigen::EigenvaluesOnly).eigenvalues()(dim - 1));
}

// The largest principal stress: in 2D the in-plane one (the out-of-plane sigma_zz is not a
// crack-opening stress of the plate's plane), in 3D the largest eigenvalue.
PetscReal max_principal(const Eigen::Matrix3d &S, PetscInt dim)
{
  if (dim == 2) return 0.5 * (S(0, 0) + S(1, 1)) + std::hypot(0.5 * (S(0, 0) - S(1, 1)), S(0, 1));
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly).eigenvalues()(2);
}

} // namespace

PetscErrorCode WriteFields(FDem fd, PetscInt step, PetscReal t, Vec U)
{
  MPI_Comm           comm = PetscObjectComm((PetscObject)fd);
  const PetscScalar *u;
  char               group[64];
  PetscFunctionBeginUser;
  if (!fd->h5) {
    fd->fields_path = std::string(fd->output_dir) + "/fields.h5";
    PetscCall(CheckedHDF5(comm, fd->fields_path.c_str(), "create", [&]() { return PetscViewerHDF5Open(comm, fd->fields_path.c_str(), FILE_MODE_WRITE, &fd->h5); }));
    PetscCall(write_mesh(fd));
  }
  // Every field output also writes the fragments (CSV) and their number per cell (dataset below).
  std::vector<PetscReal> cell_fragment;
  PetscCall(WriteFragments(fd, step, t, U, &cell_fragment));
  PetscCall(DMGlobalToLocal(fd->dm, U, INSERT_VALUES, fd->Uloc));
  PetscCall(VecGetArrayRead(fd->Uloc, &u));
  PetscCall(PetscSNPrintf(group, sizeof group, "/steps/%08" PetscInt_FMT, step));
  const std::string s = group;
  double           &b = fd->fields_step_bytes;
  const PetscInt    dim = fd->dim, nen = dim + 1, nn = nen * fd->n_owned_cells;
  auto              node_of = [&](PetscInt i) { return fd->elem_nodes[i]; };
  PetscCall(write_real_rows(fd, s + "/displacement", nn, kVec, [&](PetscInt i, PetscReal *r) {
    for (int d = 0; d < dim; ++d) r[d] = u[fd->node_u[node_of(i)] + d];
  }, &b));
  PetscCall(write_real_rows(fd, s + "/velocity", nn, kVec, [&](PetscInt i, PetscReal *r) {
    for (int d = 0; d < dim; ++d) r[d] = u[fd->node_v[node_of(i)] + d];
  }, &b));
  std::vector<PetscReal> principal(fd->n_owned_cells);
  PetscCall(InterlayerPressures(fd, u)); // (plane strain: the averaged pressure of this state)
  PetscCall(write_real_rows(fd, s + "/stress", fd->n_owned_cells, kTensor, [&](PetscInt e, PetscReal *r) {
    const PetscInt        k = fd->has_interlayer ? fd->interlayer.entry[e] : -1;
    const Eigen::Matrix3d S = k >= 0 ? InterlayerCellStress(fd, e, k, u, nullptr) : cell_stress(fd, e, u);
    Eigen::Map<Eigen::Matrix<PetscReal, 3, 3, Eigen::RowMajor>> row_major(r);
    row_major = S;
    principal[e] = max_principal(S, fd->dim);
  }, &b));
  PetscCall(write_rows(fd, s + "/max_principal_stress", fd->n_owned_cells, 1, principal.data(), &b));
  if (fd->has_interlayer)
    PetscCall(write_real_rows(fd, s + "/max_principal_stretch", fd->n_owned_cells, 1, [&](PetscInt e, PetscReal *r) { r[0] = max_principal_stretch(fd, e, u); }, &b));
  // Cell damage: the largest damage of the cell's joints within its region (every
  // joint of an owned cell is computed here; interface damage is the joints grid's,
  // decision 25); damaged joints are written by the face's owner.
  std::vector<PetscReal> cell_damage(fd->n_cells, 0.0);
  const Joints          &J = fd->joints;
  std::vector<PetscInt>  damaged;
  for (PetscInt j = 0; j < J.size(); ++j) {
    const PetscReal *Dj = &J.damage[dim * j], D = *std::max_element(Dj, Dj + dim);
    if (D <= 0) continue;
    if (J.owned[j]) damaged.push_back(j);
    if (J.is_interface[j]) continue;
    for (int k = 0; k < 2; ++k) cell_damage[J.cells[2 * j + k]] = std::max(cell_damage[J.cells[2 * j + k]], D);
  }
  PetscCall(write_rows(fd, s + "/damage", fd->n_owned_cells, 1, cell_damage.data(), &b));
  PetscCall(write_rows(fd, s + "/fragment", fd->n_owned_cells, 1, cell_fragment.data(), &b));
  PetscInt nd = (PetscInt)damaged.size(), joint_offset, nd_global;
  PetscCall(row_offset(comm, nd, &joint_offset, &nd_global));
  if (nd_global > 0) {
    const std::string sj = s + "/joints";
    // Points i of joint i/dim (its face's vertices): the mid-plane of the two faces, X and the mean displacement.
    auto mid_u = [&](PetscInt i, int d) {
      const PetscInt *jn = &J.nodes[2 * dim * damaged[i / dim]];
      return 0.5 * (u[fd->node_u[jn[i % dim]] + d] + u[fd->node_u[jn[dim + i % dim]] + d]);
    };
    auto ref = [&](PetscInt i, int d) { return fd->node_X[dim * J.nodes[2 * dim * damaged[i / dim] + i % dim] + d]; };
    std::vector<PetscInt> conn(dim * nd);
    for (PetscInt i = 0; i < dim * nd; ++i) conn[i] = dim * joint_offset + i;
    PetscCall(write_rows(fd, sj + "/cells", nd, (int)dim, conn.data(), &b));
    PetscCall(write_real_rows(fd, sj + "/reference", dim * nd, (int)dim, [&](PetscInt i, PetscReal *r) {
      for (int d = 0; d < dim; ++d) r[d] = ref(i, d);
    }, &b));
    PetscCall(write_real_rows(fd, sj + "/displacement", dim * nd, kVec, [&](PetscInt i, PetscReal *r) {
      for (int d = 0; d < dim; ++d) r[d] = mid_u(i, d);
    }, &b));
    // Current positions (reference + displacement) for scripts that draw the cracks directly.
    PetscCall(write_real_rows(fd, sj + "/coordinates", dim * nd, (int)dim, [&](PetscInt i, PetscReal *r) {
      for (int d = 0; d < dim; ++d) r[d] = ref(i, d) + mid_u(i, d);
    }, &b));
    // A joint's damage: its largest point's (1 only when it is broken in one point at least; decision 28).
    PetscCall(write_real_rows(fd, sj + "/damage", nd, 1, [&](PetscInt i, PetscReal *r) {
      const PetscReal *Dj = &J.damage[dim * damaged[i]];
      r[0] = std::min(1.0, *std::max_element(Dj, Dj + dim));
    }, &b));
    // Broken by decision 28's rule (every point): the damage above is 1 from the first broken point.
    PetscCall(write_real_rows(fd, sj + "/broken", nd, 1, [&](PetscInt i, PetscReal *r) { r[0] = JointBroken(J, damaged[i], dim) ? 1 : 0; }, &b));
    // Each point's damage, on the face's vertices: how far a crack has run across the face.
    PetscCall(write_real_rows(fd, sj + "/point_damage", dim * nd, 1, [&](PetscInt i, PetscReal *r) { r[0] = std::min(1.0, J.damage[dim * damaged[i / dim] + i % dim]); }, &b));
    // Energy each joint has dissipated (J, for the model's thickness), METHOD Sec. 4.
    PetscCall(write_real_rows(fd, sj + "/dissipated", nd, 1, [&](PetscInt i, PetscReal *r) { r[0] = JointDissipatedEnergy(fd, damaged[i]); }, &b));
    if (fd->n_interface_joints_global > 0)
      PetscCall(write_real_rows(fd, sj + "/interface", nd, 1, [&](PetscInt i, PetscReal *r) { r[0] = J.is_interface[damaged[i]] ? 1 : 0; }, &b));
  }
  const char *fp = fd->fields_path.c_str();
  PetscCall(CheckedHDF5(comm, fp, "write", [&]() { return PetscViewerHDF5WriteAttribute(fd->h5, group, "time", PETSC_REAL, &t); }));
  PetscCall(CheckedHDF5(comm, fp, "write", [&]() { return PetscViewerHDF5WriteAttribute(fd->h5, group, "step", PETSC_INT, &step); }));
  PetscCall(VecRestoreArrayRead(fd->Uloc, &u));
  PetscCall(CheckedHDF5(comm, fp, "write", [&]() { return PetscViewerFlush(fd->h5); }));

  // XDMF: one grid per output in each temporal collection.
  xdmf_entries(fd, step, t, nd_global);
  fd->output_log.insert(fd->output_log.end(), {(PetscReal)step, t, (PetscReal)nd_global});
  PetscCall(write_xdmf_files(fd));
  fd->output_count++;
  fd->fields_steps_written++;
  PetscFunctionReturn(0);
}

PetscErrorCode CloseFields(FDem fd)
{
  PetscFunctionBeginUser;
  if (fd->h5) PetscCall(CheckedHDF5(PetscObjectComm((PetscObject)fd), fd->fields_path.c_str(), "write", [&]() { return PetscViewerDestroy(&fd->h5); }));
  PetscFunctionReturn(0);
}

PetscErrorCode ReopenFields(FDem fd)
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)fd);
  PetscBool exists;
  PetscFunctionBeginUser;
  fd->fields_path = std::string(fd->output_dir) + "/fields.h5";
  PetscCall(FileExists(fd, fd->fields_path.c_str(), &exists));
  fd->xdmf_cells.clear();
  fd->xdmf_joints.clear();
  if (!exists) { // a new directory: this run's outputs only
    fd->output_log.clear();
    PetscFunctionReturn(0);
  }
  const char *path = fd->fields_path.c_str();
  PetscCall(CheckedHDF5(comm, path, "open", [&]() { return PetscViewerHDF5Open(comm, path, FILE_MODE_APPEND, &fd->h5); }));
  PetscCall(set_cell_offset(fd));
  // Steps written after the checkpoint go (every rank makes the same metadata calls).
  hid_t file;
  PetscCall(PetscViewerHDF5GetFileId(fd->h5, &file));
  int err = 0;
  if (H5Lexists(file, "/steps", H5P_DEFAULT) > 0) {
    H5G_info_t info;
    if (H5Gget_info_by_name(file, "/steps", &info, H5P_DEFAULT) < 0) err = 1;
    std::vector<std::string> later;
    for (hsize_t i = 0; !err && i < info.nlinks; ++i) {
      char name[64];
      if (H5Lget_name_by_idx(file, "/steps", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT) < 0) err = 1;
      else if (std::atol(name) > fd->restart_step) later.push_back(std::string("/steps/") + name);
    }
    for (const std::string &g : later)
      if (!err && H5Ldelete(file, g.c_str(), H5P_DEFAULT) < 0) err = 1;
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &err, 1, MPI_INT, MPI_MAX, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "Cannot remove the steps after the checkpoint from %s", path);
  for (size_t i = 0; i + 3 <= fd->output_log.size(); i += 3)
    xdmf_entries(fd, (PetscInt)fd->output_log[i], fd->output_log[i + 1], (PetscInt)fd->output_log[i + 2]);
  PetscCall(write_xdmf_files(fd));
  PetscFunctionReturn(0);
}

} // namespace fdem
