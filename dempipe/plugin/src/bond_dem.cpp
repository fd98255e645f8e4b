/* dempipe: what the dem bond styles share (see bond_dem.h). */
#include "bond_dem.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_dem_bond_state.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <mpi.h>

#include <cstring>

using namespace LAMMPS_NS;

BondDem::BondDem(LAMMPS *lmp, const char *style, const char *id, std::vector<std::string> names) :
    Bond(lmp), style_name(style), state_id(id), coeff_names(std::move(names)), state(nullptr),
    r0_max(0.0)
{
  partial_flag = 1;
  writedata = 0;
}

BondDem::~BondDem()
{
  if (allocated) {
    memory->destroy(setflag);
    for (auto *c : coeffs) memory->destroy(c);
  }
}

void BondDem::allocate()
{
  allocated = 1;
  const int np1 = atom->nbondtypes + 1;
  coeffs.assign(coeff_names.size(), nullptr);
  for (size_t k = 0; k < coeff_names.size(); k++) memory->create(coeffs[k], np1, "dem:coeff");
  memory->create(setflag, np1, "bond:setflag");
  for (int i = 1; i < np1; i++) setflag[i] = 0;
}

void BondDem::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "record") == 0 && iarg + 1 < narg) {
      record_file = arg[iarg + 1];
      iarg += 2;
    } else if (int used = setting(narg, arg, iarg)) {
      iarg += used;
    } else {
      error->all(FLERR, "bond_style {}: unknown or incomplete keyword {}", style_name, arg[iarg]);
    }
  }
  // the fix exists from here on, so a deck can refer to its break counts at once
  if (domain->box_exist && atom->bond_per_atom > 0) find_or_create_state();
}

void BondDem::coeff(int narg, char **arg)
{
  const int nc = static_cast<int>(coeff_names.size());
  if (narg != nc + 1) {
    std::string names;
    for (auto &n : coeff_names) names += " " + n;
    error->all(FLERR, "bond_coeff {}: expected TYPE{}, got {} values", style_name, names, narg);
  }
  if (!allocated) allocate();
  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);
  std::vector<double> v(nc);
  for (int k = 0; k < nc; k++) v[k] = utils::numeric(FLERR, arg[k + 1], false, lmp);
  check_coeffs(v.data());
  for (int t = ilo; t <= ihi; t++) {
    for (int k = 0; k < nc; k++) coeffs[k][t] = v[k];
    setflag[t] = 1;
  }
}

void BondDem::init_style()
{
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "bond_style {} needs radius, omega and torque (atom_style bpm/sphere)",
               style_name);
  // the granular pair styles weigh bonded pairs by special_lj only
  if (force->special_lj[1] != 0.0)
    error->all(FLERR, "bond_style {}: set special_bonds lj 0 1 1 (it replaces the pair style's contact "
               "between its disks while it exists)", style_name);
  if (comm->ghost_velocity == 0) error->all(FLERR, "bond_style {} needs comm_modify vel yes", style_name);
  find_or_create_state();
}

void BondDem::find_or_create_state()
{
  // after read_restart the fix must be created only now, when the atoms (and their saved
  // per-bond state, which LAMMPS hands to a fix of this ID when it is created) are in place
  Fix *fix = modify->get_fix_by_id(state_id);
  if (!fix)
    fix = modify->add_fix(fmt::format("{} all dem/bond/state {} {}", state_id, nstate(), nstate_hot()));
  state = dynamic_cast<FixDemBondState *>(fix);
  if (!state || state->nvalues != nstate() || state->nhot != nstate_hot())
    error->all(FLERR, "bond_style {}: fix {} is not its state fix (or holds another number of "
               "values per bond)", style_name, state_id);
  state->set_record_file(record_file, record_columns());
}

void BondDem::remove_bond(int i1, int i2)
{
  const int nlocal = atom->nlocal;
  tagint *tag = atom->tag;
  const int ends[2] = {i1, i2};
  for (int e = 0; e < 2; e++) {
    const int i = ends[e];
    if (i >= nlocal) continue;
    const tagint partner = tag[ends[1 - e]];
    int *nb = &atom->num_bond[i];
    for (int m = 0; m < *nb; m++) {
      if (atom->bond_atom[i][m] == partner) {
        atom->bond_atom[i][m] = atom->bond_atom[i][*nb - 1];
        atom->bond_type[i][m] = atom->bond_type[i][*nb - 1];
        (*nb)--;
        break;
      }
    }
    if (!atom->special) continue;
    // the 1-2 entries come first in special[i]; nspecial[i] holds the cumulative counts
    int *ns = atom->nspecial[i];
    tagint *sp = atom->special[i];
    for (int k = 0; k < ns[0]; k++) {
      if (sp[k] == partner) {
        for (int q = k; q < ns[2] - 1; q++) sp[q] = sp[q + 1];
        ns[0]--;
        ns[1]--;
        ns[2]--;
        break;
      }
    }
    unmask_pair(i, partner);
  }
}

void BondDem::unmask_pair(int i, tagint partner)
{
  // With lj 0 and coul 1 weights LAMMPS keeps bonded pairs in the pair neighbour lists, marked
  // by special bits that make the pair style skip them. The special list above is read only at
  // the next rebuild, so clear the pair's bits in the lists now: the contact acts from the next
  // force call (as LAMMPS's own fix update/special/bonds does for the bpm styles).
  const tagint *tag = atom->tag;
  const int clear = ~(3 << SBBITS);
  for (int l = 0; l < neighbor->nlist; l++) {
    NeighList *list = neighbor->lists[l];
    if (!list || list->copy || list->kokkos || !list->firstneigh || !list->numneigh) continue;
    if (list->inum < atom->nlocal) continue;    // a list of a group only: not the pair style's
    int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    for (int jj = 0; jj < jnum; jj++)
      if ((jlist[jj] >> SBBITS & 3) && tag[jlist[jj] & NEIGHMASK] == partner) jlist[jj] &= clear;
  }
}

void BondDem::drop(int n, int i1, int i2)
{
  neighbor->bondlist[n][2] = 0;
  remove_bond(i1, i2);
  state->forget(n);
}

BondDem::AtomArrays BondDem::atom_arrays() const
{
  const bool any = atom->nmax > 0;
  return {any ? atom->x[0] : nullptr,      any ? atom->v[0] : nullptr, any ? atom->omega[0] : nullptr,
          any ? atom->f[0] : nullptr,      any ? atom->torque[0] : nullptr,
          atom->radius,                    atom->rmass,                atom->tag,
          atom->nlocal,                    force->newton_bond};
}

double BondDem::now() const
{
  return update->atime + (update->ntimestep - update->atimestep) * update->dt;
}

void BondDem::count_removed(int nremoved)
{
  bigint mine = nremoved, all = nremoved;
  if (comm->nprocs > 1) MPI_Allreduce(&mine, &all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  atom->nbonds -= all;
}

void BondDem::write_restart(FILE *fp)
{
  // LAMMPS asks a bond style only for write_restart/read_restart, so the style's own settings
  // (the flat joint's segment count) go first in the same record
  write_settings(fp);
  const int nt = atom->nbondtypes;
  for (auto *c : coeffs) fwrite(&c[1], sizeof(double), nt, fp);
}

void BondDem::read_restart(FILE *fp)
{
  read_settings(fp);
  allocate();
  const int nt = atom->nbondtypes;
  if (comm->me == 0)
    for (auto *c : coeffs) utils::sfread(FLERR, &c[1], sizeof(double), nt, fp, nullptr, error);
  for (auto *c : coeffs) MPI_Bcast(&c[1], nt, MPI_DOUBLE, 0, world);
  for (int i = 1; i <= nt; i++) setflag[i] = 1;
}
