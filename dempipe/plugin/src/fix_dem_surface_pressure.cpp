/* dempipe: a fluid pressure on the exposed surface, along its normal (see fix_dem_surface_pressure.h). */
#include "fix_dem_surface_pressure.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "group.h"
#include "memory.h"
#include "update.h"
#include "utils.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>

using namespace LAMMPS_NS;

// MPI_DOUBLE_INT pairs carry the owner's atom ID as an int
static_assert(sizeof(tagint) == sizeof(int), "dem/surface/pressure: built for 32-bit atom IDs (LAMMPS_SMALLBIG)");

FixDemSurfacePressure::FixDemSurfacePressure(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), cell_req(0.0), dilate(0.0), ramp(0.0), seal(0.0), xlo(0.0), xhi(0.0), ylo(0.0), yhi(0.0),
    every(1), right_open(false), obstacle_group(-1), obstacle_bit(0), nx(0), ny(0), cx(0.0), cy(0.0),
    wetted(0.0), last_update(-1), applied_reduced(false), load_atom(nullptr), maxatom(0)
{
  if (narg < 4) error->all(FLERR, "fix dem/surface/pressure: expected P keyword value ...");
  pressure = utils::numeric(FLERR, arg[3], false, lmp);
  if (pressure < 0.0) error->all(FLERR, "fix dem/surface/pressure: P must be >= 0");
  bool have_x = false, have_y = false;
  int iarg = 4;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    auto need = [&](int n) {
      if (iarg + n >= narg) error->all(FLERR, "fix dem/surface/pressure: {} needs {} value(s)", key, n);
    };
    if (key == "x" || key == "y") {
      need(2);
      const double lo = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      const double hi = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (hi <= lo) error->all(FLERR, "fix dem/surface/pressure: {} needs LO < HI", key);
      if (key == "x") xlo = lo, xhi = hi, have_x = true;
      else ylo = lo, yhi = hi, have_y = true;
      iarg += 3;
    } else if (key == "cell" || key == "dilate" || key == "ramp" || key == "seal") {
      need(1);
      const double v = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (v < 0.0) error->all(FLERR, "fix dem/surface/pressure: {} must be >= 0", key);
      (key == "cell" ? cell_req : key == "dilate" ? dilate : key == "ramp" ? ramp : seal) = v;
      iarg += 2;
    } else if (key == "every") {
      need(1);
      every = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (every < 1) error->all(FLERR, "fix dem/surface/pressure: every must be >= 1");
      iarg += 2;
    } else if (key == "right") {
      need(1);
      right_open = utils::logical(FLERR, arg[iarg + 1], false, lmp) == 1;
      iarg += 2;
    } else if (key == "obstacle") {
      need(1);
      obstacle_group = group->find(arg[iarg + 1]);
      if (obstacle_group < 0) error->all(FLERR, "fix dem/surface/pressure: no group {}", arg[iarg + 1]);
      obstacle_bit = group->bitmask[obstacle_group];
      iarg += 2;
    } else {
      error->all(FLERR, "fix dem/surface/pressure: unknown keyword {}", key);
    }
  }
  if (!have_x || !have_y) error->all(FLERR, "fix dem/surface/pressure: x XLO XHI and y YLO YHI are required");
  if (cell_req <= 0.0) error->all(FLERR, "fix dem/surface/pressure: cell C > 0 is required");
  const double nxd = std::ceil((xhi - xlo) / cell_req), nyd = std::ceil((yhi - ylo) / cell_req);
  if (nxd * nyd > 2.0e8) error->all(FLERR, "fix dem/surface/pressure: more than 2e8 cells; use a larger cell");
  nx = static_cast<int>(nxd);
  ny = static_cast<int>(nyd);
  // cells tile the region exactly: the face lengths then add up to the region's sides
  cx = (xhi - xlo) / nx;
  cy = (yhi - ylo) / ny;
  if (!atom->radius_flag) error->all(FLERR, "fix dem/surface/pressure needs per-atom radius (a sphere atom style)");

  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 2;
  peratom_freq = 1;
  applied[0] = applied[1] = 0.0;
  applied_all[0] = applied_all[1] = 0.0;
  maxatom = atom->nmax;
  memory->create(load_atom, maxatom, 2, "dem/surface/pressure:load_atom");
  array_atom = load_atom;
  for (int i = 0; i < maxatom; i++) load_atom[i][0] = load_atom[i][1] = 0.0;
}

FixDemSurfacePressure::~FixDemSurfacePressure()
{
  memory->destroy(load_atom);
}

int FixDemSurfacePressure::setmask()
{
  return FixConst::POST_FORCE;
}

void FixDemSurfacePressure::init()
{
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "fix dem/surface/pressure needs an atom map (atom_modify map array or yes)");
  if (obstacle_group >= 0) {
    // the group may have been redefined since the fix was made
    obstacle_bit = group->bitmask[obstacle_group];
  }
}

void FixDemSurfacePressure::setup(int vflag)
{
  last_update = -1;    // positions may have changed between runs
  post_force(vflag);
}

double FixDemSurfacePressure::scale() const
{
  if (ramp <= 0.0) return 1.0;
  const double t = static_cast<double>(update->ntimestep) * update->dt;
  return t < ramp ? t / ramp : 1.0;
}

void FixDemSurfacePressure::update_surface()
{
  const size_t ncell = static_cast<size_t>(nx) * ny;
  owner.assign(ncell, Owner{-1.0e300, 0});
  solid.assign(ncell, 0);

  const double *const *x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    const bool rock = (mask[i] & groupbit) != 0;
    const bool obstacle = obstacle_bit && (mask[i] & obstacle_bit);
    if (!rock && !obstacle) continue;
    const double reach = radius[i] + dilate;
    const int i0 = std::max(0, static_cast<int>(std::floor((x[i][0] - reach - xlo) / cx)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::floor((x[i][0] + reach - xlo) / cx)));
    const int j0 = std::max(0, static_cast<int>(std::floor((x[i][1] - reach - ylo) / cy)));
    const int j1 = std::min(ny - 1, static_cast<int>(std::floor((x[i][1] + reach - ylo) / cy)));
    for (int j = j0; j <= j1; j++) {
      const double dy = ylo + (j + 0.5) * cy - x[i][1];
      for (int ii = i0; ii <= i1; ii++) {
        const double dx = xlo + (ii + 0.5) * cx - x[i][0];
        const double depth = reach - std::sqrt(dx * dx + dy * dy);
        if (depth < 0.0) continue;
        const size_t c = static_cast<size_t>(j) * nx + ii;
        if (obstacle) solid[c] = 1;
        if (rock) {
          Owner &o = owner[c];
          // ties to the lower ID, as MPI_MAXLOC breaks them
          if (depth > o.depth || (depth == o.depth && tag[i] < o.tag)) o = Owner{depth, static_cast<int>(tag[i])};
        }
      }
    }
  }
  const Owner *own = owner.data();
  const int *sol = solid.data();
  if (comm->nprocs > 1) {
    owner_all.resize(ncell);
    solid_all.resize(ncell);
    MPI_Allreduce(owner.data(), owner_all.data(), static_cast<int>(ncell), MPI_DOUBLE_INT, MPI_MAXLOC, world);
    MPI_Allreduce(solid.data(), solid_all.data(), static_cast<int>(ncell), MPI_INT, MPI_MAX, world);
    own = owner_all.data();
    sol = solid_all.data();
  }

  // a closed side (the left; the right unless open) keeps the fluid out of the gaps between it and
  // the rock: in the columns within `seal` of it, nothing up to the row of the highest rock cell
  // of those columns is fluid
  sealed.assign(ncell, 0);
  const int nseal = std::min(nx, static_cast<int>(std::ceil(seal / cx - 1e-9)));
  for (int side = 0; side < (right_open ? 1 : 2); side++) {
    auto column = [&](int k) { return side == 0 ? k : nx - 1 - k; };
    int top = -1;
    for (int k = 0; k < nseal; k++)
      for (int j = ny - 1; j > top; j--)
        if (own[static_cast<size_t>(j) * nx + column(k)].tag != 0) top = j;
    for (int k = 0; k < nseal; k++)
      for (int j = 0; j <= top; j++) sealed[static_cast<size_t>(j) * nx + column(k)] = 1;
  }
  // a sealed cell is the rock's for the load: the nearest rock cell of its row, inward, carries
  // what its faces on the fluid take (so the columns beside a closed side keep their top's load)
  proxy.assign(ncell, 0);
  for (int side = 0; side < (right_open ? 1 : 2); side++) {
    for (int j = 0; j < ny; j++) {
      int tag = 0;
      for (int k = nx - 1; k >= 0; k--) {    // from the interior toward the side: the last rock seen
        const size_t c = static_cast<size_t>(j) * nx + (side == 0 ? k : nx - 1 - k);
        if (own[c].tag != 0) tag = own[c].tag;
        if (k < nseal && sealed[c] && own[c].tag == 0) proxy[c] = tag;
      }
    }
  }

  // the fluid: uncovered cells reached from the open sides (top; right if open), 4-connected
  fluid.assign(ncell, 0);
  queue.clear();
  auto open = [&](size_t c) { return own[c].tag == 0 && !sol[c] && !sealed[c]; };
  auto seed = [&](size_t c) {
    if (!fluid[c] && open(c)) {
      fluid[c] = 1;
      queue.push_back(static_cast<int>(c));
    }
  };
  for (int ii = 0; ii < nx; ii++) seed(static_cast<size_t>(ny - 1) * nx + ii);
  if (right_open)
    for (int j = 0; j < ny; j++) seed(static_cast<size_t>(j) * nx + nx - 1);
  for (size_t q = 0; q < queue.size(); q++) {
    const int c = queue[q];
    const int ii = c % nx, j = c / nx;
    if (ii > 0) seed(c - 1);
    if (ii < nx - 1) seed(c + 1);
    if (j > 0) seed(c - nx);
    if (j < ny - 1) seed(c + nx);
  }

  // every rock face on the fluid carries P x its length, from the fluid into the rock
  std::map<int, std::pair<double, double>> sum;
  double length = 0.0;
  for (int j = 0; j < ny; j++) {
    for (int ii = 0; ii < nx; ii++) {
      const size_t c = static_cast<size_t>(j) * nx + ii;
      const int t = own[c].tag != 0 ? own[c].tag : (sealed[c] ? proxy[c] : 0);
      if (t == 0) continue;
      double fx = 0.0, fy = 0.0;
      const bool up = j == ny - 1 ? true : fluid[c + nx] != 0;
      const bool down = j > 0 && fluid[c - nx];
      const bool right = ii == nx - 1 ? right_open : fluid[c + 1] != 0;
      const bool left = ii > 0 && fluid[c - 1];
      if (up) fy -= cx, length += cx;
      if (down) fy += cx, length += cx;
      if (right) fx -= cy, length += cy;
      if (left) fx += cy, length += cy;
      if (up || down || right || left) {
        auto &s = sum[t];
        s.first += fx;
        s.second += fy;
      }
    }
  }
  loads.clear();
  loads.reserve(sum.size());
  for (const auto &kv : sum) loads.push_back(Load{kv.first, pressure * kv.second.first, pressure * kv.second.second});
  wetted = length;
  last_update = update->ntimestep;
}

void FixDemSurfacePressure::post_force(int /*vflag*/)
{
  if (last_update < 0 || update->ntimestep - last_update >= every) update_surface();
  const double s = scale();
  double **f = atom->f;
  const int nlocal = atom->nlocal;
  if (atom->nmax > maxatom) {
    maxatom = atom->nmax;
    memory->destroy(load_atom);
    memory->create(load_atom, maxatom, 2, "dem/surface/pressure:load_atom");
    array_atom = load_atom;
  }
  for (int i = 0; i < nlocal; i++) load_atom[i][0] = load_atom[i][1] = 0.0;
  applied[0] = applied[1] = 0.0;
  for (const Load &l : loads) {
    const int i = atom->map(l.tag);
    if (i < 0 || i >= nlocal) continue;    // on another rank, or deleted since the update
    f[i][0] += s * l.fx;
    f[i][1] += s * l.fy;
    load_atom[i][0] = s * l.fx;
    load_atom[i][1] = s * l.fy;
    applied[0] += s * l.fx;
    applied[1] += s * l.fy;
  }
  applied_reduced = false;
}

double FixDemSurfacePressure::compute_vector(int n)
{
  if (n == 2) return wetted;
  if (!applied_reduced) {
    MPI_Allreduce(applied, applied_all, 2, MPI_DOUBLE, MPI_SUM, world);
    applied_reduced = true;
  }
  return applied_all[n];
}

double FixDemSurfacePressure::memory_usage()
{
  const double ncell = static_cast<double>(nx) * ny;
  return ncell * (2.0 * sizeof(Owner) + 2.0 * sizeof(int) + 1.0 + sizeof(int)) + loads.size() * sizeof(Load) +
      2.0 * maxatom * sizeof(double);
}
