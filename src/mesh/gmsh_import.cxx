// Mesh input (METHOD.md Sec. 1): a gmsh .geo is meshed through the gmsh C++ API
// on rank 0, a .msh is read as it is; both give the physical names, then
// DMPlex imports the .msh (labels "Cell Sets" / "Face Sets" by physical tag).
#include "core/fdem_impl.hh"

#include <gmsh.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace fdem {

namespace {

bool has_suffix(const std::string &s, const std::string &suf)
{
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}

// Runs on rank 0 only: meshes (if .geo) and lists physical groups. Returns an error text or "".
std::string gmsh_prepare(const std::string &file, const std::string &msh_out, double size_factor, double size_max, const std::vector<std::pair<std::string, double>> &params,
                         std::vector<std::pair<int, std::string>> *cells, std::vector<std::pair<int, std::string>> *faces, int *dim)
{
  std::string err;
  try {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 2);
    // .geo parameters declared with DefineConstant[ name = {value, Name "name"} ] take these values.
    for (auto &p : params) gmsh::onelab::setNumber(p.first, {p.second});
    gmsh::open(file);
    std::string last;
    gmsh::logger::getLastError(last);
    if (!last.empty()) throw std::runtime_error(last);
    if (has_suffix(file, ".geo")) {
      gmsh::option::setNumber("Mesh.MeshSizeFactor", size_factor);
      if (size_max > 0) gmsh::option::setNumber("Mesh.MeshSizeMax", size_max);
      gmsh::option::setNumber("Mesh.ElementOrder", 1);
      gmsh::model::mesh::generate(gmsh::model::getDimension());
      gmsh::option::setNumber("Mesh.MshFileVersion", 2.2);
      gmsh::option::setNumber("Mesh.Binary", 0);
      gmsh::option::setNumber("Mesh.SaveAll", 0);
      gmsh::write(msh_out);
    }
    *dim = gmsh::model::getDimension();
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups);
    for (auto &g : groups) {
      std::string name;
      gmsh::model::getPhysicalName(g.first, g.second, name);
      if (name.empty()) name = "tag" + std::to_string(g.second);
      if (g.first == *dim) cells->push_back({g.second, name});
      else if (g.first == *dim - 1) faces->push_back({g.second, name});
    }
    gmsh::finalize();
  } catch (const std::exception &e) {
    err = e.what();
    try { gmsh::finalize(); } catch (...) {}
  } catch (...) {
    err = "unknown gmsh error";
  }
  return err;
}

// Serialise a name table as "tag name\n" lines for broadcasting.
std::string pack(const std::vector<std::pair<int, std::string>> &v)
{
  std::ostringstream os;
  for (auto &p : v) os << p.first << ' ' << p.second << '\n';
  return os.str();
}

std::vector<std::pair<int, std::string>> unpack(const std::string &s)
{
  std::vector<std::pair<int, std::string>> v;
  std::istringstream is(s);
  int tag;
  std::string name;
  while (is >> tag >> name) v.push_back({tag, name});
  return v;
}

PetscErrorCode broadcast_string(MPI_Comm comm, std::string *s)
{
  PetscFunctionBeginUser;
  int n = (int)s->size();
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_INT, 0, comm));
  s->resize(n);
  if (n) PetscCallMPI(MPI_Bcast(s->data(), n, MPI_CHAR, 0, comm));
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode LoadMesh(FDem fd, DM *serial, std::vector<std::pair<int, std::string>> *cell_names,
                        std::vector<std::pair<int, std::string>> *face_names)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)fd);
  PetscMPIInt rank;
  PetscBool   exists;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(EV_Mesh, 0, 0, 0, 0));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const std::string file = fd->mesh_file;
  PetscCheck(!file.empty(), comm, PETSC_ERR_USER_INPUT, "No mesh: give -fdem_mesh <file.geo|file.msh> (or call FDemSetMeshFile/FDemSetDM)");
  PetscCheck(has_suffix(file, ".geo") || has_suffix(file, ".msh"), comm, PETSC_ERR_USER_INPUT,
             "Mesh file %s (option -fdem_mesh): expected a gmsh .geo or .msh file", file.c_str());
  PetscCall(PetscTestFile(file.c_str(), 'r', &exists));
  PetscCheck(exists, comm, PETSC_ERR_FILE_OPEN, "Mesh file %s (option -fdem_mesh) does not exist or cannot be read", file.c_str());
  std::string msh = file;
  if (has_suffix(file, ".geo")) {
    PetscCall(MakeOutputDir(fd));
    msh = std::string(fd->output_dir) + "/mesh.msh";
  }
  std::string err, cells, faces;
  int         dim = 0;
  if (rank == 0) {
    std::vector<std::pair<std::string, double>> params;
    for (auto &kv : fd->mesh_parameters) {
      const size_t eq = kv.find('=');
      char *end = nullptr;
      const double v = eq == std::string::npos ? 0 : std::strtod(kv.c_str() + eq + 1, &end);
      if (eq == std::string::npos || !end || *end) err = "-fdem_mesh_parameters: expected name=value, got '" + kv + "'";
      else params.push_back({kv.substr(0, eq), v});
    }
    if (err.empty()) err = gmsh_prepare(file, msh, fd->mesh_size_factor, fd->mesh_size_max, params, cell_names, face_names, &dim);
    cells = pack(*cell_names);
    faces = pack(*face_names);
  }
  PetscCall(broadcast_string(comm, &err));
  PetscCheck(err.empty(), comm, PETSC_ERR_USER_INPUT, "gmsh could not read or mesh %s (option -fdem_mesh): %s", file.c_str(), err.c_str());
  PetscCallMPI(MPI_Bcast(&dim, 1, MPI_INT, 0, comm));
  PetscCheck(dim == kDim, comm, PETSC_ERR_SUP, "Mesh %s is %dD; this build assembles %dD simplices", file.c_str(), dim, kDim);
  PetscCall(broadcast_string(comm, &cells));
  PetscCall(broadcast_string(comm, &faces));
  *cell_names = unpack(cells);
  *face_names = unpack(faces);
  PetscCheck(!cell_names->empty(), comm, PETSC_ERR_USER_INPUT,
             "Mesh %s has no physical surface: name each material region with Physical Surface(\"name\")", file.c_str());
  PetscCall(DMPlexCreateGmshFromFile(comm, msh.c_str(), PETSC_TRUE, serial));
  PetscCall(PetscLogEventEnd(EV_Mesh, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

} // namespace fdem
