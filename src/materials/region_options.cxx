// Per-region materials and per-boundary conditions from the options database.
// Region and boundary names are the gmsh physical names of the mesh; every
// option is -fdem_<name>_<property>. Called inside FDemSetUp's options block,
// so -help lists the options of the regions of the mesh at hand.
#include "core/fdem_impl.hh"

#include <cstring>
#include <functional>

namespace fdem {

namespace {

// A list option of at most kMaxPronyTerms reals, each checked by in_range; *count receives
// the number given (0 when not given).
PetscErrorCode prony_list(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], PetscReal values[], PetscInt *count, bool help_only,
                          const std::function<bool(PetscReal)> &in_range, const char range[])
{
  PetscReal given[kernels::kMaxPronyTerms + 1];
  PetscInt  n = kernels::kMaxPronyTerms + 1;
  PetscBool set;
  MPI_Comm  comm = PetscOptionsObject->comm;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsRealArray(opt, text, "FDemSetUp", given, &n, &set));
  *count = set ? n : 0;
  if (!set || help_only) PetscFunctionReturn(0);
  PetscCheck(n <= kernels::kMaxPronyTerms, comm, PETSC_ERR_USER_INPUT, "%s has more than %d values: at most %d Prony terms are supported", opt, kernels::kMaxPronyTerms,
             kernels::kMaxPronyTerms);
  for (PetscInt i = 0; i < n; ++i) {
    char what[320];
    PetscCall(PetscSNPrintf(what, sizeof what, "%s (value %" PetscInt_FMT ")", opt, i + 1));
    PetscCall(CheckRealOption(comm, what, given[i], in_range(given[i]), range));
    values[i] = given[i];
  }
  PetscFunctionReturn(0);
}

// The neo-Hookean interlayer (decision 23, 25): K and G_inf from E, nu (the long-term,
// equilibrium response; the Prony terms add to it, G(0) = G_inf + sum G_i), the Prony series,
// the average nodal pressure of plane strain.
PetscErrorCode interlayer_options(FDem fd, PetscOptionItems *PetscOptionsObject, Region &r, bool help_only, PetscReal shear, PetscReal bulk)
{
  char        opt[256];
  const char *n    = r.name.c_str();
  MPI_Comm    comm = PetscObjectComm((PetscObject)fd);
  PetscFunctionBeginUser;
  auto name = [&](const char *prop) { PetscCallAbort(comm, PetscSNPrintf(opt, sizeof opt, "-fdem_%s_%s", n, prop)); return opt; };
  kernels::InterlayerMaterial &m = r.interlayer;
  m = kernels::neo_hookean_from_elastic(r.youngs_modulus, r.poisson_ratio, !fd->plane_strain);
  if (shear > 0) { // given as G and K: exactly those
    m.shear_modulus_equilibrium = shear;
    m.bulk_modulus              = bulk;
  }
  PetscInt ng = 0, nt = 0;
  PetscCall(prony_list(PetscOptionsObject, name("prony_shear_moduli"), "neo_hookean: shear moduli G_1,G_2,... of the Prony terms, added to the long-term G_inf (Pa)",
                       m.shear_modulus.data(), &ng, help_only, [](PetscReal g) { return g > 0; }, "positive (Pa)"));
  char gopt[256];
  PetscCall(PetscStrncpy(gopt, opt, sizeof gopt));
  PetscCall(prony_list(PetscOptionsObject, name("prony_relaxation_times"), "neo_hookean: relaxation times tau_1,tau_2,... of the Prony terms (s)", m.relaxation_time.data(), &nt,
                       help_only, [](PetscReal t) { return t > 0; }, "positive (s)"));
  PetscCheck(help_only || ng == nt, comm, PETSC_ERR_USER_INPUT, "Region '%s': %s has %" PetscInt_FMT " value(s) but %s has %" PetscInt_FMT ": give one relaxation time per Prony shear modulus", n,
             gopt, ng, opt, nt);
  m.terms = (int)ng;
  PetscBool avg = fd->plane_strain;
  PetscCall(PetscOptionsBool(name("averaged_pressure"), "neo_hookean in plane strain: average nodal pressure against volumetric locking (plane stress needs none)", "FDemSetUp", avg, &avg,
                             nullptr));
  r.averaged_pressure = fd->plane_strain && avg;
  if (help_only) PetscFunctionReturn(0);
  PetscCheck(fd->dim == 2, comm, PETSC_ERR_SUP, "Region '%s' is -fdem_%s_material neo_hookean, but the interlayer law is assembled for 2D meshes only; mesh %s is 3D (issue 13)", n, n,
             fd->mesh_file);
  PetscCheck(r.discretisation == Discretisation::fem, comm, PETSC_ERR_USER_INPUT,
             "Region '%s' is -fdem_%s_material neo_hookean but FEM-DEM (own nodes per cell): the interlayer law is for shared-node regions, give -fdem_%s_discretisation fem", n, n, n);
  PetscCheck(r.viscosity == 0, comm, PETSC_ERR_USER_INPUT,
             "Region '%s' is -fdem_%s_material neo_hookean and has a viscosity: its rate dependence is the Prony series (-fdem_%s_prony_shear_moduli), remove -fdem_%s_viscosity", n, n, n, n);
  PetscFunctionReturn(0);
}

PetscErrorCode region_options(FDem fd, PetscOptionItems *PetscOptionsObject, Region &r, bool help_only)
{
  char opt[256], disc[16] = "fdem";
  PetscBool set;
  const char *n = r.name.c_str();
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);

  PetscFunctionBeginUser;
  auto name = [&](const char *prop) { PetscCallAbort(comm, PetscSNPrintf(opt, sizeof opt, "-fdem_%s_%s", n, prop)); return opt; };
  PetscCall(PetscOptionsReal(name("density"), "Mass density (kg/m^3)", "FDemSetUp", r.density, &r.density, &set));
  PetscCheck(help_only || set, comm, PETSC_ERR_USER_INPUT, "Region '%s' has no material: give %s (and -fdem_%s_youngs_modulus, -fdem_%s_poisson_ratio)", n, opt, n, n);
  // Material law (decision 26): elastic (St. Venant-Kirchhoff, decision 1) or the interlayer's
  // neo-Hookean with a Prony series (decision 23), whose long-term moduli are E, nu (or G, K).
  char law[32] = "elastic";
  PetscCall(PetscOptionsString(name("material"), "Material law: elastic (St. Venant-Kirchhoff) or neo_hookean (finite-strain interlayer, optional Prony series; shared-node regions)",
                               "FDemSetUp", law, law, sizeof law, nullptr));
  if (!strcmp(law, "neo_hookean")) r.material = Material::neo_hookean;
  else PetscCheck(!strcmp(law, "elastic"), comm, PETSC_ERR_USER_INPUT, "%s %s: expected elastic or neo_hookean", opt, law);
  const bool neo = r.material == Material::neo_hookean;
  PetscReal  shear = 0, bulk = 0;
  PetscBool  shear_set = PETSC_FALSE, bulk_set = PETSC_FALSE;
  if (neo || help_only) {
    PetscCall(PetscOptionsReal(name("shear_modulus"), "neo_hookean: long-term (equilibrium) shear modulus G_inf, instead of E, nu (Pa)", "FDemSetUp", shear, &shear, &shear_set));
    if (shear_set && !help_only) PetscCall(CheckRealOption(comm, opt, shear, shear > 0, "positive (Pa)"));
    PetscCall(PetscOptionsReal(name("bulk_modulus"), "neo_hookean: bulk modulus K, instead of E, nu (Pa)", "FDemSetUp", bulk, &bulk, &bulk_set));
    if (bulk_set && !help_only) PetscCall(CheckRealOption(comm, opt, bulk, bulk > 0, "positive (Pa)"));
    PetscCheck(help_only || shear_set == bulk_set, comm, PETSC_ERR_USER_INPUT, "Region '%s': give both -fdem_%s_shear_modulus and -fdem_%s_bulk_modulus (or E and nu instead)", n, n, n);
  }
  const bool moduli = neo && shear_set && bulk_set; // E and nu follow from G and K
  if (moduli) {
    r.youngs_modulus = 9.0 * bulk * shear / (3.0 * bulk + shear);
    r.poisson_ratio  = (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear));
  }
  PetscCall(PetscOptionsReal(name("youngs_modulus"), "Young's modulus E (Pa); neo_hookean: the long-term one", "FDemSetUp", r.youngs_modulus, &r.youngs_modulus, &set));
  PetscCheck(help_only || set || moduli, comm, PETSC_ERR_USER_INPUT, "Region '%s' has no Young's modulus: give %s", n, opt);
  PetscCheck(!(set && moduli), comm, PETSC_ERR_USER_INPUT, "Region '%s': give either %s and -fdem_%s_poisson_ratio or -fdem_%s_shear_modulus and -fdem_%s_bulk_modulus, not both", n, opt, n, n, n);
  PetscCall(PetscOptionsReal(name("poisson_ratio"), "Poisson ratio nu (-)", "FDemSetUp", r.poisson_ratio, &r.poisson_ratio, &set));
  PetscCheck(help_only || set || moduli, comm, PETSC_ERR_USER_INPUT, "Region '%s' has no Poisson ratio: give %s", n, opt);
  if (!help_only) { // every property finite and in its physical range, the error naming the option
    PetscCall(CheckRealOption(comm, name("density"), r.density, r.density > 0, "positive (kg/m^3)"));
    PetscCall(CheckRealOption(comm, name("youngs_modulus"), r.youngs_modulus, r.youngs_modulus > 0, "positive (Pa)"));
    PetscCall(CheckRealOption(comm, name("poisson_ratio"), r.poisson_ratio, r.poisson_ratio > -1.0 && r.poisson_ratio < 0.5, "in (-1, 0.5)"));
  }
  PetscCall(PetscOptionsString(name("discretisation"), "fdem: every cell its own nodes, glued by joints; fem: shared-node continuum", "FDemSetUp", disc, disc, sizeof disc, nullptr));
  if (!strcmp(disc, "fem")) r.discretisation = Discretisation::fem;
  else PetscCheck(!strcmp(disc, "fdem"), comm, PETSC_ERR_USER_INPUT, "%s %s: expected fdem or fem", opt, disc);
  PetscCall(PetscOptionsReal(name("viscosity"), "Viscous damping eta in the stress eta*d (Pa s)", "FDemSetUp", r.viscosity, &r.viscosity, nullptr));
  if (!help_only) PetscCall(CheckRealOption(comm, opt, r.viscosity, r.viscosity >= 0, ">= 0 (Pa s)"));
  PetscBool fixed = r.fixed ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsBool(name("fixed"), "Support body: all its nodes held at rest", "FDemSetUp", fixed, &fixed, nullptr));
  r.fixed = fixed;
  const bool three = fd->dim == 3; // components per vector option: the mesh's dimension
  PetscCall(OptionsRealVector(PetscOptionsObject, name("initial_velocity"), "Initial velocity vx,vy (vx,vy,vz on a 3D mesh) (m/s)", "FDemSetUp", r.initial_velocity, fd->dim,
                              three ? "vx,vy,vz in m/s" : "vx,vy in m/s", nullptr));
  PetscCall(OptionsRealVector(PetscOptionsObject, name("initial_velocity_gradient"), "Initial velocity gradient G, row-major (dvx/dx,dvx/dy,dvy/dx,dvy/dy; 9 values in 3D): v = v0 + G X (1/s)",
                              "FDemSetUp", r.initial_velocity_gradient, fd->dim * fd->dim,
                              three ? "dvx/dx,dvx/dy,dvx/dz,dvy/dx,...,dvz/dz in 1/s" : "dvx/dx,dvx/dy,dvy/dx,dvy/dy in 1/s", nullptr));
  PetscCall(OptionsRealVector(PetscOptionsObject, name("initial_velocity_beam_mode"),
                              "x0,x1,vmax: vertical velocity of the first clamped-clamped beam mode between x0 and x1 (m, m, m/s)", "FDemSetUp", r.mode_profile, 3,
                              "x0,x1,vmax in m, m, m/s", &set));
  if (set) {
    PetscCheck(r.mode_profile[1] > r.mode_profile[0], comm, PETSC_ERR_USER_INPUT, "%s: give x0,x1,vmax with x1 > x0", opt);
    r.has_mode_profile = true;
  }
  PetscCall(OptionsRealVector(PetscOptionsObject, name("initial_velocity_plate_mode"),
                              "x0,y0,a,vmax: z velocity of the first mode of a circular plate of radius a about (x0,y0), clamped at its rim (3D) (m, m, m, m/s)",
                              "FDemSetUp", r.plate_mode, 4, "x0,y0,a,vmax in m, m, m, m/s", &set));
  if (set) {
    PetscCheck(fd->dim == 3, comm, PETSC_ERR_USER_INPUT, "%s: the mesh is 2D; the plate mode is a z velocity of a 3D mesh (use -fdem_%s_initial_velocity_beam_mode in 2D)", opt, r.name.c_str());
    PetscCheck(r.plate_mode[2] > 0, comm, PETSC_ERR_USER_INPUT, "%s: give x0,y0,a,vmax with the plate radius a > 0", opt);
    r.has_plate_mode = true;
  }
  // Joints (fracturing regions only): METHOD Sec. 4.
  kernels::CohesiveProperties &c = r.cohesive;
  c.curve                        = fd->softening;
  PetscCall(PetscOptionsReal(name("tensile_strength"), "Joint tensile strength ft (Pa); 0: joints never break", "FDemSetUp", c.tensile_strength, &c.tensile_strength, nullptr));
  PetscCall(PetscOptionsReal(name("fracture_energy"), "Joint fracture energy Gf (J/m^2)", "FDemSetUp", c.fracture_energy, &c.fracture_energy, nullptr));
  PetscCall(PetscOptionsReal(name("shear_strength"), "Joint shear strength fs (Pa); 0: shear is an elastic penalty", "FDemSetUp", c.shear_strength, &c.shear_strength, nullptr));
  // 100 E for breakable joints: 1.3% compliance (decision 2) and the value of the fracture examples (decision 4).
  c.penalty = (c.fracture() ? 100 : 10) * r.youngs_modulus;
  PetscCall(PetscOptionsReal(name("joint_penalty"), "Joint penalty p (Pa): stiffness p/h per unit area, h = joint length (default 100 E with ft and Gf, else 10 E)", "FDemSetUp", c.penalty, &c.penalty, nullptr));
  PetscCall(PetscOptionsReal(name("softening_a"), "Softening curve a of z(D) (-)", "FDemSetUp", c.curve.a, &c.curve.a, nullptr));
  PetscCall(PetscOptionsReal(name("softening_b"), "Softening curve b of z(D) (-)", "FDemSetUp", c.curve.b, &c.curve.b, nullptr));
  PetscCall(PetscOptionsReal(name("softening_c"), "Softening curve c of z(D) (-)", "FDemSetUp", c.curve.c, &c.curve.c, nullptr));
  if (!help_only) {
    PetscCall(CheckRealOption(comm, name("tensile_strength"), c.tensile_strength, c.tensile_strength >= 0, ">= 0 (Pa; 0: joints never break)"));
    PetscCall(CheckRealOption(comm, name("fracture_energy"), c.fracture_energy, c.fracture_energy >= 0, ">= 0 (J/m^2)"));
    PetscCall(CheckRealOption(comm, name("shear_strength"), c.shear_strength, c.shear_strength >= 0, ">= 0 (Pa; 0: shear is an elastic penalty)"));
    PetscCall(CheckRealOption(comm, name("joint_penalty"), c.penalty, c.penalty > 0, "positive (Pa)"));
    PetscCall(CheckRealOption(comm, name("softening_a"), c.curve.a, true, "a finite number"));
    PetscCall(CheckRealOption(comm, name("softening_b"), c.curve.b, true, "a finite number"));
    PetscCall(CheckRealOption(comm, name("softening_c"), c.curve.c, true, "a finite number"));
    PetscCheck((c.tensile_strength > 0) == (c.fracture_energy > 0), comm, PETSC_ERR_USER_INPUT,
               "Region '%s': give both -fdem_%s_tensile_strength and -fdem_%s_fracture_energy (or neither)", n, n, n);
    PetscCheck(c.shear_strength == 0 || c.fracture(), comm, PETSC_ERR_USER_INPUT, "Region '%s': a shear strength needs ft and Gf too", n);
    c.z_integral = kernels::softening_integral(1.0, c.curve);
    PetscCheck(std::abs(kernels::softening_z(0.0, c.curve) - 1.0) < 1e-12 && c.z_integral > 0, comm, PETSC_ERR_USER_INPUT,
               "Region '%s': softening curve a=%g b=%g c=%g gives z(0)=%g, integral %g; need z(0)=1 and a positive integral", n,
               (double)c.curve.a, (double)c.curve.b, (double)c.curve.c, (double)kernels::softening_z(0.0, c.curve), (double)c.z_integral);
    PetscCheck(!(c.fracture() && r.discretisation == Discretisation::fem), comm, PETSC_ERR_USER_INPUT,
               "Region '%s' is -fdem_%s_discretisation fem (shared nodes) but has a tensile strength: fracture needs fdem", n, n);
    r.elastic = kernels::elastic_constants(r.youngs_modulus, r.poisson_ratio, fd->dim == 2 && !fd->plane_strain, r.viscosity); // 3D: the full law
  }
  if (neo || help_only) PetscCall(interlayer_options(fd, PetscOptionsObject, r, help_only, moduli ? shear : 0, bulk));
  PetscFunctionReturn(0);
}

PetscErrorCode name_list_option(FDem fd, PetscOptionItems *PetscOptionsObject, const char *opt, const char *help, std::vector<Boundary> &bnds,
                                BoundaryKind kind, const std::vector<std::pair<int, std::string>> &faces, bool help_only)
{
  char    *names[64];
  PetscInt n = 64;
  PetscBool set;
  MPI_Comm comm = PetscObjectComm((PetscObject)fd);

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsStringArray(opt, help, "FDemSetUp", names, &n, &set));
  if (!set) PetscFunctionReturn(0);
  PetscCall(CheckListCapacity(comm, opt, n, 64));
  for (PetscInt i = 0; i < n; ++i) {
    bool found = false;
    for (auto &b : bnds)
      if (b.name == names[i]) {
        PetscCheck(b.kind == BoundaryKind::none, comm, PETSC_ERR_USER_INPUT, "Boundary '%s' is given two conditions (%s and another)", names[i], opt);
        b.kind = kind;
        found  = true;
      }
    if (!found && !help_only) {
      std::string known;
      for (auto &f : faces) known += " " + f.second;
      SETERRQ(comm, PETSC_ERR_USER_INPUT, "%s: unknown boundary '%s'; the mesh %s has the physical %s:%s", opt, names[i], fd->mesh_file, fd->dim == 3 ? "surfaces" : "curves",
              known.empty() ? " (none)" : known.c_str());
    }
    PetscCall(PetscFree(names[i]));
  }
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode SetRegionsFromOptions(FDem fd, PetscOptionItems *PetscOptionsObject, const std::vector<std::pair<int, std::string>> &cells,
                                     const std::vector<std::pair<int, std::string>> &faces)
{
  const bool help_only = cells.empty(); // -help without a mesh: list the options of a generic region
  MPI_Comm   comm      = PetscObjectComm((PetscObject)fd);

  PetscFunctionBeginUser;
  fd->regions.clear();
  fd->boundaries.clear();
  if (help_only) {
    Region r;
    r.name = "<region>";
    PetscCall(region_options(fd, PetscOptionsObject, r, true));
  }
  for (auto &c : cells) {
    Region r;
    r.name = c.second;
    r.tag  = c.first;
    PetscCall(region_options(fd, PetscOptionsObject, r, false));
    fd->regions.push_back(r);
  }
  for (auto &f : faces) {
    Boundary b;
    b.name = f.second;
    b.tag  = f.first;
    fd->boundaries.push_back(b);
  }
  PetscCall(name_list_option(fd, PetscOptionsObject, "-fdem_clamp", "Boundary sets (physical curve names) held fixed", fd->boundaries, BoundaryKind::clamped, faces, help_only));
  PetscCall(name_list_option(fd, PetscOptionsObject, "-fdem_velocity_bc", "Boundary sets moved at a prescribed velocity -fdem_<name>_velocity", fd->boundaries,
                             BoundaryKind::velocity, faces, help_only));
  PetscCall(name_list_option(fd, PetscOptionsObject, "-fdem_fix_x", "Boundary sets whose x displacement is held (symmetry plane x = const, roller)", fd->boundaries,
                             BoundaryKind::fix_x, faces, help_only));
  PetscCall(name_list_option(fd, PetscOptionsObject, "-fdem_fix_y", "Boundary sets whose y displacement is held (symmetry plane y = const, roller)", fd->boundaries,
                             BoundaryKind::fix_y, faces, help_only));
  PetscCall(name_list_option(fd, PetscOptionsObject, "-fdem_fix_z", "Boundary sets (physical surfaces of a 3D mesh) whose z displacement is held (symmetry plane z = const)",
                             fd->boundaries, BoundaryKind::fix_z, faces, help_only));
  for (const Boundary &b : fd->boundaries)
    PetscCheck(b.kind != BoundaryKind::fix_z || fd->dim == 3, comm, PETSC_ERR_USER_INPUT, "-fdem_fix_z %s: the mesh %s is 2D (no z displacement); use -fdem_fix_x or -fdem_fix_y",
               b.name.c_str(), fd->mesh_file);
  std::vector<Boundary> generic(1);
  generic[0].name = "<boundary>";
  for (auto &b : help_only ? generic : fd->boundaries) {
    if (!help_only && b.kind != BoundaryKind::velocity) continue;
    char opt[256];
    PetscBool set;
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-fdem_%s_velocity", b.name.c_str()));
    PetscCall(OptionsRealVector(PetscOptionsObject, opt, "Prescribed velocity vx,vy (vx,vy,vz on a 3D mesh) of a -fdem_velocity_bc boundary (m/s)", "FDemSetUp", b.velocity, fd->dim,
                                fd->dim == 3 ? "vx,vy,vz in m/s" : "vx,vy in m/s", &set));
    PetscCheck(help_only || set, comm, PETSC_ERR_USER_INPUT, "Boundary '%s' is in -fdem_velocity_bc: give %s %s", b.name.c_str(), opt, fd->dim == 3 ? "vx,vy,vz" : "vx,vy");
    PetscReal sched[64];
    PetscInt  ns = 64;
    PetscCall(PetscSNPrintf(opt, sizeof opt, "-fdem_%s_velocity_schedule", b.name.c_str()));
    PetscCall(PetscOptionsRealArray(opt, "t1,s1,t2,s2,...: from time t_k (s) on, the prescribed velocity is s_k times -fdem_<boundary>_velocity (1 before t1; 0 holds the boundary)",
                                    "FDemSetUp", sched, &ns, &set));
    if (set && !help_only) {
      PetscCall(CheckListCapacity(comm, opt, ns, 64));
      PetscCheck(ns % 2 == 0 && ns > 0, comm, PETSC_ERR_USER_INPUT, "%s has %" PetscInt_FMT " value(s): give pairs t1,s1,t2,s2,... (time in s, factor)", opt, ns);
      for (PetscInt k = 0; k < ns; ++k) {
        char what[320];
        PetscCall(PetscSNPrintf(what, sizeof what, "%s (value %" PetscInt_FMT ")", opt, k + 1));
        PetscCall(CheckRealOption(comm, what, sched[k], k % 2 == 1 || (sched[k] >= 0 && (k == 0 || sched[k] > sched[k - 2])), k % 2 ? "a finite factor" : "a time >= 0 (s), after the previous one"));
      }
      b.schedule.assign(sched, sched + ns);
    }
  }
  PetscFunctionReturn(0);
}

} // namespace fdem
