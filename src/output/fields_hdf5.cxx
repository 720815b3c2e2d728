// Field output (docs/OUTPUT.md): exploded per-cell-node mesh in fields.h5
// through PETSc's parallel HDF5 viewer, with XDMF files written by rank 0
// (petsc_gen_xdmf.py only knows /viz/topology, PETSC-NOTES "Output").
#include "core/fdem_impl.hh"

#include <petscviewerhdf5.h>

#include <cstdlib>
#include <string>

#include <cstdio>
#include <functional>

namespace fdem {

namespace {

constexpr int nen = kDim + 1;

// A parallel Vec of n_local blocks of size bs, filled by fill(i, block pointer).
PetscErrorCode write_vec(FDem fd, const char *name, PetscInt n_local, PetscInt bs, const std::function<void(PetscInt, PetscScalar *)> &fill)
{
  Vec          v;
  PetscScalar *a;
  PetscFunctionBeginUser;
  PetscCall(VecCreate(PetscObjectComm((PetscObject)fd), &v));
  PetscCall(VecSetBlockSize(v, bs));
  PetscCall(VecSetSizes(v, n_local * bs, PETSC_DETERMINE));
  PetscCall(VecSetType(v, VECSTANDARD));
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(VecGetArray(v, &a));
  for (PetscInt i = 0; i < n_local; ++i) fill(i, a + bs * i);
  PetscCall(VecRestoreArray(v, &a));
  PetscCall(CheckedHDF5(PetscObjectComm((PetscObject)fd), fd->fields_path.c_str(), "write", [&]() { return VecView(v, fd->h5); }));
  PetscCall(VecDestroy(&v));
  PetscFunctionReturn(0);
}

PetscErrorCode set_cell_offset(FDem fd)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Exscan(&fd->n_owned_cells, &fd->cell_offset, 1, MPIU_INT, MPI_SUM, comm));
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) fd->cell_offset = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode write_mesh(FDem fd)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  PetscCall(set_cell_offset(fd));
  PetscCall(PetscViewerHDF5PushGroup(fd->h5, "/mesh"));
  std::vector<PetscInt> conn(nen * fd->n_owned_cells);
  for (PetscInt e = 0; e < fd->n_owned_cells; ++e)
    for (int k = 0; k < nen; ++k) conn[nen * e + k] = nen * (fd->cell_offset + e) + k;
  IS is;
  PetscCall(ISCreateGeneral(comm, (PetscInt)conn.size(), conn.data(), PETSC_USE_POINTER, &is));
  PetscCall(ISSetBlockSize(is, nen));
  PetscCall(PetscObjectSetName((PetscObject)is, "cells"));
  PetscCall(CheckedHDF5(comm, fd->fields_path.c_str(), "write", [&]() { return ISView(is, fd->h5); }));
  PetscCall(ISDestroy(&is));
  PetscCall(write_vec(fd, "reference", nen * fd->n_owned_cells, kDim, [&](PetscInt i, PetscScalar *b) {
    const PetscInt n = fd->elem_nodes[i];
    for (int d = 0; d < kDim; ++d) b[d] = fd->node_X[kDim * n + d];
  }));
  PetscCall(write_vec(fd, "region", fd->n_owned_cells, 1, [&](PetscInt e, PetscScalar *b) { b[0] = fd->elem_region[e]; }));
  PetscCall(write_vec(fd, "cell_key", fd->n_owned_cells, kDim, [&](PetscInt e, PetscScalar *b) {
    for (int d = 0; d < kDim; ++d) b[d] = fd->elem_key[kDim * e + d];
  }));
  PetscCall(PetscViewerHDF5PopGroup(fd->h5));
  PetscFunctionReturn(0);
}

std::string data_item(const char *path, long n, int bs, const char *type = "Float", int prec = 8)
{
  char buf[512];
  if (bs > 1) std::snprintf(buf, sizeof buf, "<DataItem Format=\"HDF\" NumberType=\"%s\" Precision=\"%d\" Dimensions=\"%ld %d\">fields.h5:%s</DataItem>", type, prec, n, bs, path);
  else std::snprintf(buf, sizeof buf, "<DataItem Format=\"HDF\" NumberType=\"%s\" Precision=\"%d\" Dimensions=\"%ld\">fields.h5:%s</DataItem>", type, prec, n, path);
  return buf;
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

// The XDMF grid entries of one field output (step, time, damaged joints).
void xdmf_entries(FDem fd, PetscInt step, PetscReal t, PetscInt nd_global)
{
  char group[64];
  std::snprintf(group, sizeof group, "/steps/%08ld", (long)step);
  const long N = fd->n_cells_global;
  char head[256];
  std::snprintf(head, sizeof head, "<Grid Name=\"step %ld\" GridType=\"Uniform\"><Time Value=\"%.9e\"/>\n", (long)step, (double)t);
  std::string g = head;
  g += " <Topology TopologyType=\"Triangle\" NumberOfElements=\"" + std::to_string(N) + "\">" + data_item("/mesh/cells", N, nen, "Int", sizeof(PetscInt)) + "</Topology>\n";
  g += " <Geometry GeometryType=\"XY\">" + data_item((std::string(group) + "/coordinates").c_str(), nen * N, kDim) + "</Geometry>\n";
  const char *node_fields[] = {"displacement", "velocity"};
  for (const char *f : node_fields)
    g += std::string(" <Attribute Name=\"") + f + "\" AttributeType=\"Vector\" Center=\"Node\">" + data_item((std::string(group) + "/" + f).c_str(), nen * N, kDim) + "</Attribute>\n";
  g += " <Attribute Name=\"stress\" AttributeType=\"Vector\" Center=\"Cell\">" + data_item((std::string(group) + "/stress").c_str(), N, 3) + "</Attribute>\n";
  g += " <Attribute Name=\"damage\" AttributeType=\"Scalar\" Center=\"Cell\">" + data_item((std::string(group) + "/damage").c_str(), N, 1) + "</Attribute>\n";
  g += " <Attribute Name=\"fragment\" AttributeType=\"Scalar\" Center=\"Cell\">" + data_item((std::string(group) + "/fragment").c_str(), N, 1) + "</Attribute>\n";
  g += " <Attribute Name=\"region\" AttributeType=\"Scalar\" Center=\"Cell\">" + data_item("/mesh/region", N, 1) + "</Attribute>\n";
  g += "</Grid>\n";
  fd->xdmf_cells += g;
  if (nd_global > 0) {
    std::string j = head;
    j += " <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" + std::to_string(nd_global) + "\"/>\n";
    j += " <Geometry GeometryType=\"XY\">" + data_item((std::string(group) + "/joints/coordinates").c_str(), 2 * nd_global, kDim) + "</Geometry>\n";
    j += " <Attribute Name=\"damage\" AttributeType=\"Scalar\" Center=\"Cell\">" + data_item((std::string(group) + "/joints/damage").c_str(), nd_global, 1) + "</Attribute>\n";
    j += " <Attribute Name=\"dissipated\" AttributeType=\"Scalar\" Center=\"Cell\">" + data_item((std::string(group) + "/joints/dissipated").c_str(), nd_global, 1) + "</Attribute>\n";
    j += "</Grid>\n";
    fd->xdmf_joints += j;
  }
}

PetscErrorCode write_xdmf_files(FDem fd)
{
  PetscFunctionBeginUser;
  PetscCall(write_xdmf(fd, "fields.xdmf", fd->xdmf_cells));
  if (!fd->xdmf_joints.empty()) PetscCall(write_xdmf(fd, "joints.xdmf", fd->xdmf_joints));
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode WriteFields(FDem fd, PetscInt step, PetscReal t, Vec U)
{
  MPI_Comm           comm = PetscObjectComm((PetscObject)fd);
  const PetscScalar *u;
  char               group[64], path[PETSC_MAX_PATH_LEN];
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
  PetscCall(PetscViewerHDF5PushGroup(fd->h5, group));
  const PetscInt nn = nen * fd->n_owned_cells;
  auto node_of = [&](PetscInt i) { return fd->elem_nodes[i]; };
  PetscCall(write_vec(fd, "coordinates", nn, kDim, [&](PetscInt i, PetscScalar *b) {
    const PetscInt n = node_of(i);
    for (int d = 0; d < kDim; ++d) b[d] = fd->node_X[kDim * n + d] + u[fd->node_u[n] + d];
  }));
  PetscCall(write_vec(fd, "displacement", nn, kDim, [&](PetscInt i, PetscScalar *b) {
    for (int d = 0; d < kDim; ++d) b[d] = u[fd->node_u[node_of(i)] + d];
  }));
  PetscCall(write_vec(fd, "velocity", nn, kDim, [&](PetscInt i, PetscScalar *b) {
    for (int d = 0; d < kDim; ++d) b[d] = u[fd->node_v[node_of(i)] + d];
  }));
  PetscCall(write_vec(fd, "stress", fd->n_owned_cells, 3, [&](PetscInt e, PetscScalar *b) {
    kernels::NodeMat<kDim> ue; // displacements: the kernel forms the strain from their differences
    for (int k = 0; k < nen; ++k)
      for (int d = 0; d < kDim; ++d) ue(d, k) = u[fd->node_u[fd->elem_nodes[nen * e + k]] + d];
    const Eigen::Map<const kernels::Mat<kDim>> inv(&fd->elem_X0inv[kDim * kDim * e]);
    const kernels::Mat<kDim> s = kernels::cauchy_stress<kDim>(ue, inv, fd->regions[fd->elem_region[e]].elastic);
    b[0] = s(0, 0); b[1] = s(1, 1); b[2] = s(0, 1);
  }));
  // Cell damage: the largest damage of the cell's joints (every joint of an
  // owned cell is computed here); damaged joints are written by the face's owner.
  std::vector<PetscReal> cell_damage(fd->n_cells, 0.0);
  const Joints &J = fd->joints;
  std::vector<PetscInt> damaged;
  for (PetscInt j = 0; j < J.size(); ++j) {
    const PetscReal D = std::max(J.damage[2 * j], J.damage[2 * j + 1]);
    if (D <= 0) continue;
    if (J.owned[j]) damaged.push_back(j);
    for (int s = 0; s < 2; ++s) cell_damage[J.cells[2 * j + s]] = std::max(cell_damage[J.cells[2 * j + s]], D);
  }
  PetscCall(write_vec(fd, "damage", fd->n_owned_cells, 1, [&](PetscInt e, PetscScalar *b) { b[0] = cell_damage[e]; }));
  PetscCall(write_vec(fd, "fragment", fd->n_owned_cells, 1, [&](PetscInt e, PetscScalar *b) { b[0] = cell_fragment[e]; }));
  PetscInt nd = (PetscInt)damaged.size(), nd_global;
  PetscCall(MPIU_Allreduce(&nd, &nd_global, 1, MPIU_INT, MPI_SUM, comm));
  if (nd_global > 0) {
    PetscCall(PetscSNPrintf(path, sizeof path, "%s/joints", group));
    PetscCall(PetscViewerHDF5PushGroup(fd->h5, path));
    PetscCall(write_vec(fd, "coordinates", 2 * nd, kDim, [&](PetscInt i, PetscScalar *b) {
      const PetscInt *jn = &J.nodes[4 * damaged[i / 2]];
      const PetscInt  a = jn[i % 2], c = jn[2 + i % 2];
      for (int d = 0; d < kDim; ++d) b[d] = fd->node_X[kDim * a + d] + 0.5 * (u[fd->node_u[a] + d] + u[fd->node_u[c] + d]);
    }));
    PetscCall(write_vec(fd, "damage", nd, 1, [&](PetscInt i, PetscScalar *b) {
      b[0] = std::min(1.0, std::max(J.damage[2 * damaged[i]], J.damage[2 * damaged[i] + 1]));
    }));
    // Energy each joint has dissipated (J, for the model's thickness), METHOD Sec. 4.
    PetscCall(write_vec(fd, "dissipated", nd, 1, [&](PetscInt i, PetscScalar *b) { b[0] = JointDissipatedEnergy(fd, damaged[i]); }));
    PetscCall(PetscViewerHDF5PopGroup(fd->h5));
  }
  PetscCall(PetscViewerHDF5PopGroup(fd->h5));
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
  PetscCall(PetscTestFile(fd->fields_path.c_str(), 'r', &exists));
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
