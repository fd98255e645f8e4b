/* dempipe: per-bond state of the dem bond styles (dem/parallel, ...) (see fix_dem_bond_state.h). */
#include "fix_dem_bond_state.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"
#include "force.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <mpi.h>

#include <cstdio>
#include <cstring>

using namespace LAMMPS_NS;

static constexpr int kRecordFields = 9;

FixDemBondState::FixDemBondState(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), store(nullptr), dirty(false), list_valid(false), list_ncalls(-1),
    list_ptr(nullptr), list_n(-1), file_started(false)
{
  if (narg != 4 && narg != 5) error->all(FLERR, "fix dem/bond/state: expected NVALUES [NHOT]");
  nvalues = utils::inumeric(FLERR, arg[3], false, lmp);
  if (nvalues < 1) error->all(FLERR, "fix dem/bond/state: NVALUES must be >= 1");
  nhot = narg == 5 ? utils::inumeric(FLERR, arg[4], false, lmp) : nvalues;
  if (nhot < 1 || nhot > nvalues) error->all(FLERR, "fix dem/bond/state: NHOT must be 1 to NVALUES");
  ncold = nvalues - nhot;
  if (atom->molecular != 1 || atom->bond_per_atom < 1)
    error->all(FLERR, "fix dem/bond/state needs bonds (atom style with bonds, bond/per/atom >= 1)");
  maxbond = atom->bond_per_atom;
  stride = 1 + nvalues;
  nbreak[0] = nbreak[1] = nbreak[2] = 0;

  restart_peratom = 1;
  restart_global = 1;    // the break counts go on across a restart
  create_attribute = 1;
  maxexchange = maxbond * stride;
  vector_flag = 1;
  size_vector = 3;    // breaks so far: tension, shear, other
  extvector = 0;
  global_freq = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

FixDemBondState::~FixDemBondState()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(store);
}

int FixDemBondState::setmask()
{
  // hand the bond list's values back to the atoms before they migrate or are sorted
  return FixConst::PRE_EXCHANGE | FixConst::MIN_PRE_EXCHANGE;
}

void FixDemBondState::setup_pre_exchange()
{
  sync();
}

void FixDemBondState::pre_exchange()
{
  sync();
}

void FixDemBondState::min_pre_exchange()
{
  sync();
}

void FixDemBondState::grow_arrays(int nmax)
{
  memory->grow(store, nmax, maxbond * stride, "dem/bond/state:store");
}

void FixDemBondState::copy_arrays(int i, int j, int /*delflag*/)
{
  sync();
  list_valid = false;    // atoms are being renumbered
  std::memcpy(store[j], store[i], sizeof(double) * maxbond * stride);
}

void FixDemBondState::set_arrays(int i)
{
  sync();
  list_valid = false;    // an atom was added
  std::memset(store[i], 0, sizeof(double) * maxbond * stride);
}

int FixDemBondState::pack_exchange(int i, double *buf)
{
  sync();
  std::memcpy(buf, store[i], sizeof(double) * maxbond * stride);
  return maxbond * stride;
}

int FixDemBondState::unpack_exchange(int nlocal, double *buf)
{
  sync();
  list_valid = false;
  std::memcpy(store[nlocal], buf, sizeof(double) * maxbond * stride);
  return maxbond * stride;
}

int FixDemBondState::pack_restart(int i, double *buf)
{
  sync();
  const int n = maxbond * stride;
  buf[0] = n + 1;    // LAMMPS's convention: the first value is this fix's count, itself included
  std::memcpy(buf + 1, store[i], sizeof(double) * n);
  return n + 1;
}

void FixDemBondState::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int n = static_cast<int>(extra[nlocal][m]) - 1;
  if (n != maxbond * stride)
    error->one(FLERR, "fix dem/bond/state: restart holds {} values per atom, expected {} "
               "(bond/per/atom or the bond style changed)", n, maxbond * stride);
  std::memcpy(store[nlocal], &extra[nlocal][m + 1], sizeof(double) * n);
}

int FixDemBondState::size_restart(int /*i*/)
{
  return maxbond * stride + 1;
}

int FixDemBondState::maxsize_restart()
{
  return maxbond * stride + 1;
}

int FixDemBondState::create(int i, tagint partner)
{
  double *row = store[i];
  int slot = -1;
  for (int k = 0; k < maxbond && slot < 0; k++)
    if (row[k * stride] == 0.0) slot = k;
  if (slot < 0) {
    // reuse a slot whose partner is no longer bonded to i (its bond was deleted)
    for (int k = 0; k < maxbond && slot < 0; k++) {
      const tagint p = static_cast<tagint>(row[k * stride]);
      bool bonded = false;
      for (int m = 0; m < atom->num_bond[i]; m++)
        if (atom->bond_atom[i][m] == p) bonded = true;
      if (!bonded) slot = k;
    }
  }
  if (slot < 0) error->one(FLERR, "fix dem/bond/state: no free bond slot on atom {}", atom->tag[i]);
  std::memset(row + slot * stride, 0, sizeof(double) * stride);
  row[slot * stride] = static_cast<double>(partner);
  return slot;
}

void FixDemBondState::clear(int i, tagint partner)
{
  double *row = store[i];
  const double p = static_cast<double>(partner);
  for (int k = 0; k < maxbond; k++)
    if (row[k * stride] == p) std::memset(row + k * stride, 0, sizeof(double) * stride);
}

void FixDemBondState::record_break(double time, double x, double y, int mode, tagint a, tagint b,
                                   double v1, double v2, double v3)
{
  if (mode >= 1 && mode <= 3) nbreak[mode - 1]++;
  if (record_file.empty()) return;
  const double rec[kRecordFields] = {time, x, y, static_cast<double>(mode), static_cast<double>(a),
                                     static_cast<double>(b), v1, v2, v3};
  records.insert(records.end(), rec, rec + kRecordFields);
}

void FixDemBondState::set_record_file(const std::string &path, const std::string &columns)
{
  record_file = path;
  record_columns = columns;
}

void FixDemBondState::write_restart(FILE *fp)
{
  // called on every rank (the counts are summed); rank 0 writes
  double mine[3], all[3];
  for (int k = 0; k < 3; k++) mine[k] = static_cast<double>(nbreak[k]);
  MPI_Allreduce(mine, all, 3, MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0) {
    int size = 3 * sizeof(double);
    std::fwrite(&size, sizeof(int), 1, fp);
    std::fwrite(all, sizeof(double), 3, fp);
  }
}

void FixDemBondState::restart(char *buf)
{
  // every rank reads the totals; rank 0 carries them on, so the sums stay right
  auto *all = reinterpret_cast<double *>(buf);
  for (int k = 0; k < 3; k++) nbreak[k] = comm->me == 0 ? static_cast<bigint>(all[k]) : 0;
}

double FixDemBondState::compute_vector(int n)
{
  double mine = static_cast<double>(nbreak[n]), all = 0.0;
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

void FixDemBondState::post_run()
{
  sync();    // between runs commands may move, delete or write atoms
  if (record_file.empty()) return;
  // gather this run's break records on rank 0 and append them to the file
  int mine = static_cast<int>(records.size());
  std::vector<int> counts(comm->nprocs), displs(comm->nprocs);
  MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  std::vector<double> all;
  if (comm->me == 0) {
    int total = 0;
    for (int p = 0; p < comm->nprocs; p++) {
      displs[p] = total;
      total += counts[p];
    }
    all.resize(total > 0 ? total : 1);
  }
  MPI_Gatherv(records.data(), mine, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
              MPI_DOUBLE, 0, world);
  records.clear();
  if (comm->me != 0) return;
  FILE *fp = std::fopen(record_file.c_str(), file_started ? "a" : "w");
  if (!fp) error->one(FLERR, "fix dem/bond/state: cannot open {}", record_file);
  if (!file_started) std::fprintf(fp, "# %s\n", record_columns.c_str());
  file_started = true;
  const int total = displs[comm->nprocs - 1] + counts[comm->nprocs - 1];
  for (int r = 0; r < total; r += kRecordFields) {
    const double *v = &all[r];
    std::fprintf(fp, "%.10g %.10g %.10g %d %lld %lld %.8g %.8g %.8g\n", v[0], v[1], v[2],
                 static_cast<int>(v[3]), static_cast<long long>(v[4]),
                 static_cast<long long>(v[5]), v[6], v[7], v[8]);
  }
  std::fclose(fp);
}

double FixDemBondState::memory_usage()
{
  return static_cast<double>(atom->nmax) * maxbond * stride * sizeof(double) +
      records.capacity() * sizeof(double);
}

double *FixDemBondState::bond_values(int **bondlist, int nbondlist)
{
  if (!list_valid || neighbor->ncalls != list_ncalls || bondlist != list_ptr || nbondlist != list_n) {
    sync();    // the old list's indices are still right: no atom has moved since (see callbacks)
    gather(bondlist, nbondlist);
  }
  dirty = true;    // the caller updates them
  return bhot.data();
}

void FixDemBondState::gather(int **bondlist, int nbondlist)
{
  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;
  const bool both = !force->newton_bond;    // newton_bond off: each bond is on both atoms
  entries.resize(nbondlist);
  fresh_flags.assign(nbondlist, 0);
  flip_flags.assign(nbondlist, 0);
  bhot.assign(static_cast<size_t>(nbondlist) * nhot, 0.0);
  bcold.assign(static_cast<size_t>(nbondlist) * ncold, 0.0);
  for (int n = 0; n < nbondlist; n++) {
    Entry &e = entries[n];
    e.i1 = bondlist[n][0];
    e.i2 = bondlist[n][1];
    e.t1 = tag[e.i1];
    e.t2 = tag[e.i2];
    e.alive = bondlist[n][2] > 0;
    e.k1 = e.k2 = -1;
    flip_flags[n] = e.t2 < e.t1;
    if (!e.alive) continue;
    e.k1 = slot_of(e.i1, e.t2);
    if (e.k1 < 0) {
      e.k1 = create(e.i1, e.t2);
      fresh_flags[n] = 1;
    } else {
      const double *v = values(e.i1, e.k1);
      std::memcpy(&bhot[static_cast<size_t>(n) * nhot], v, sizeof(double) * nhot);
      std::memcpy(&bcold[static_cast<size_t>(n) * ncold], v + nhot, sizeof(double) * ncold);
    }
    if (both && e.i2 < nlocal) {
      e.k2 = slot_of(e.i2, e.t1);
      if (e.k2 < 0) e.k2 = create(e.i2, e.t1);
    }
  }
  list_valid = true;
  list_ncalls = neighbor->ncalls;
  list_ptr = bondlist;
  list_n = nbondlist;
  dirty = false;
}

void FixDemBondState::scatter()
{
  const tagint *tag = atom->tag;
  const int n = static_cast<int>(entries.size());
  for (int k = 0; k < n; k++) {
    const Entry &e = entries[k];
    if (!e.alive || fresh_flags[k]) continue;
    if (tag[e.i1] != e.t1 || (e.k2 >= 0 && tag[e.i2] != e.t2))
      error->one(FLERR, "fix dem/bond/state: bond list out of step with the atoms (bond {}-{})", e.t1, e.t2);
    const double *hot = &bhot[static_cast<size_t>(k) * nhot];
    const double *cold = &bcold[static_cast<size_t>(k) * ncold];
    for (int copy = 0; copy < (e.k2 >= 0 ? 2 : 1); copy++) {
      double *v = copy == 0 ? values(e.i1, e.k1) : values(e.i2, e.k2);
      std::memcpy(v, hot, sizeof(double) * nhot);
      std::memcpy(v + nhot, cold, sizeof(double) * ncold);
    }
  }
}

void FixDemBondState::sync()
{
  if (!dirty) return;
  if (list_valid) scatter();
  dirty = false;
}

void FixDemBondState::forget(int n)
{
  Entry &e = entries[n];
  e.alive = false;
  const int nlocal = atom->nlocal;
  if (e.i1 < nlocal) clear(e.i1, e.t2);
  if (e.i2 < nlocal) clear(e.i2, e.t1);
}
