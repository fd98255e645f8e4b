/* dempipe: linear parallel bond (Potyondy & Cundall 2004; seed 3.2.3.2), 2D, unit thickness.

   Per bond (disks a, b; a the lower atom ID): radius R = lambda min(r_a, r_b), area A = 2 R t,
   moment of inertia I = (2R)^3 t / 12 (t = 1 m). With n the unit vector a->b, t = z x n, L the
   centre distance and a contact point that splits L into lever arms l_a, l_b (half the gap on
   each side, so a rigid rotation of the pair loads nothing):
     normal force   Fn = kn A (L - r0)                 (tension positive; r0: L at bonding)
     shear force    Fs += -ks A Vs dt                  (Vs: tangential relative velocity at the
                                                        contact point; Fs is stored along t, so
                                                        it turns with the bond axis)
     moment         M  += -kn I (w_b - w_a) dt
   (no increment in the force call of a run's setup, which sees unchanged positions).
   Force on b: -Fn n + Fs t, torque on b: -l_b Fs + M; equal and opposite force on a, torque
   -l_a Fs - M. Optional dashpots gamma_n, gamma_s add -gamma Vn, -gamma Vs (not stored).
   It breaks (PFC's maximum-stress rule) when
     sigma = Fn / A + |M| R / I >= sigma_c                         (tension), or else
     tau   = |Fs| / A >= c + sigma_n tan(phi), sigma_n = -Fn / A   (shear, Mohr-Coulomb),
   and is then removed from both atoms' bond lists. It acts in parallel with the pair style's
   contact, which must see bonded pairs (special_bonds lj 1 1 1 coul 1 1 1), as in PFC.

   bond_style dem/parallel [record FILE]
   bond_coeff T kn_bar ks_bar lambda sigma_c cohesion phi_deg gamma_n gamma_s
     kn_bar, ks_bar in Pa/m (stiffness per area), sigma_c and cohesion in Pa, phi in degrees,
     gamma_n, gamma_s in N s/m. */
#include "bond_dem_parallel.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_dem_bond_state.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <mpi.h>

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

static const char *const kStateFixID = "DEMPIPE_PARALLEL_STATE";

BondDemParallel::BondDemParallel(LAMMPS *lmp) :
    Bond(lmp), kn(nullptr), ks(nullptr), lambda(nullptr), sigma_c(nullptr), cohesion(nullptr),
    tan_phi(nullptr), gamma_n(nullptr), gamma_s(nullptr), r0_max(0.0), state(nullptr)
{
  partial_flag = 1;
  writedata = 0;
}

BondDemParallel::~BondDemParallel()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(kn);
    memory->destroy(ks);
    memory->destroy(lambda);
    memory->destroy(sigma_c);
    memory->destroy(cohesion);
    memory->destroy(tan_phi);
    memory->destroy(gamma_n);
    memory->destroy(gamma_s);
  }
}

void BondDemParallel::allocate()
{
  allocated = 1;
  const int np1 = atom->nbondtypes + 1;
  memory->create(kn, np1, "dem/parallel:kn");
  memory->create(ks, np1, "dem/parallel:ks");
  memory->create(lambda, np1, "dem/parallel:lambda");
  memory->create(sigma_c, np1, "dem/parallel:sigma_c");
  memory->create(cohesion, np1, "dem/parallel:cohesion");
  memory->create(tan_phi, np1, "dem/parallel:tan_phi");
  memory->create(gamma_n, np1, "dem/parallel:gamma_n");
  memory->create(gamma_s, np1, "dem/parallel:gamma_s");
  memory->create(setflag, np1, "bond:setflag");
  for (int i = 1; i < np1; i++) setflag[i] = 0;
}

void BondDemParallel::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "record") == 0 && iarg + 1 < narg) {
      record_file = arg[iarg + 1];
      iarg += 2;
    } else {
      error->all(FLERR, "bond_style dem/parallel: unknown keyword {} (allowed: record FILE)",
                 arg[iarg]);
    }
  }
  // the fix exists from here on, so a deck can refer to its break counts at once
  if (domain->box_exist && atom->bond_per_atom > 0) find_or_create_state();
}

void BondDemParallel::coeff(int narg, char **arg)
{
  if (narg != 9)
    error->all(FLERR, "bond_coeff dem/parallel: expected TYPE kn_bar ks_bar lambda sigma_c "
               "cohesion phi_deg gamma_n gamma_s, got {} values", narg);
  if (!allocated) allocate();
  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);
  double v[8];
  for (int k = 0; k < 8; k++) v[k] = utils::numeric(FLERR, arg[k + 1], false, lmp);
  const char *names[8] = {"kn_bar", "ks_bar", "lambda", "sigma_c", "cohesion", "phi_deg",
                          "gamma_n", "gamma_s"};
  for (int k = 0; k < 8; k++)
    if (v[k] < 0.0) error->all(FLERR, "bond_coeff dem/parallel: {} = {} must be >= 0", names[k], v[k]);
  if (v[0] <= 0.0 || v[1] <= 0.0 || v[2] <= 0.0)
    error->all(FLERR, "bond_coeff dem/parallel: kn_bar, ks_bar and lambda must be > 0");
  if (v[5] >= 90.0) error->all(FLERR, "bond_coeff dem/parallel: phi_deg = {} must be < 90", v[5]);
  for (int t = ilo; t <= ihi; t++) {
    kn[t] = v[0];
    ks[t] = v[1];
    lambda[t] = v[2];
    sigma_c[t] = v[3];
    cohesion[t] = v[4];
    tan_phi[t] = std::tan(v[5] * M_PI / 180.0);
    gamma_n[t] = v[6];
    gamma_s[t] = v[7];
    setflag[t] = 1;
  }
}

void BondDemParallel::init_style()
{
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "bond_style dem/parallel needs radius, omega and torque (atom_style "
               "bpm/sphere or sphere + bond)");
  if (force->special_lj[1] != 1.0 || force->special_coul[1] != 1.0)
    error->all(FLERR, "bond_style dem/parallel acts in parallel with the contact: set "
               "special_bonds lj 1 1 1 coul 1 1 1 (bonded disks must still touch)");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "bond_style dem/parallel needs comm_modify vel yes");
  find_or_create_state();
}

void BondDemParallel::find_or_create_state()
{
  // after read_restart the fix must be created only now, when the atoms (and their saved
  // per-bond state, which LAMMPS hands to a fix of this ID when it is created) are in place
  Fix *fix = modify->get_fix_by_id(kStateFixID);
  if (!fix)
    fix = modify->add_fix(fmt::format("{} all dem/bond/state {}", kStateFixID, static_cast<int>(NSTATE)));
  state = dynamic_cast<FixDemBondState *>(fix);
  if (!state || state->nvalues != NSTATE)
    error->all(FLERR, "bond_style dem/parallel: fix {} is not its state fix", kStateFixID);
  state->set_record_file(record_file,
                         "time_s x_m y_m mode(1=tension,2=shear) id_a id_b sigma_Pa tau_Pa sigma_n_Pa");
}

double BondDemParallel::equilibrium_distance(int /*type*/)
{
  return r0_max;
}

void BondDemParallel::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x, **v = atom->v, **omega = atom->omega;
  double **f = atom->f, **torque = atom->torque;
  double *radius = atom->radius;
  tagint *tag = atom->tag;
  int **bondlist = neighbor->bondlist;
  const int nbondlist = neighbor->nbondlist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  const double dt = update->dt;
  // the forces a run's setup recomputes at unchanged positions must not increment the state
  const double inc = update->setupflag ? 0.0 : dt;
  int nbroken = 0;
  double r0max = r0_max;

  double *sv = state->bond_values(bondlist, nbondlist);
  for (int n = 0; n < nbondlist; n++) {
    const int type = bondlist[n][2];
    if (type <= 0) continue;
    const int i1 = bondlist[n][0], i2 = bondlist[n][1];    // i1 is always local
    // compute in atom-ID order: ranks holding either copy then get identical numbers
    const int a = tag[i1] < tag[i2] ? i1 : i2;
    const int b = a == i1 ? i2 : i1;
    double *s = sv + n * NSTATE;
    const bool fresh = state->fresh(n);

    const double dx = x[b][0] - x[a][0], dy = x[b][1] - x[a][1];
    const double L = std::sqrt(dx * dx + dy * dy);
    if (fresh) {
      s[R0] = L;    // the bond's reference state: as it is when first seen
      state->set_initialised(n);
    }
    if (s[R0] > r0max) r0max = s[R0];
    const double inv_L = 1.0 / L;
    const double nx = dx * inv_L, ny = dy * inv_L;
    const double tx = -ny, ty = nx;
    const double ra = radius[a], rb = radius[b];
    const double la = ra + 0.5 * (L - ra - rb), lb = L - la;

    const double R = lambda[type] * (ra < rb ? ra : rb);
    const double inv_R = 1.0 / R;
    const double area = 2.0 * R;
    const double inertia = 8.0 * R * R * R / 12.0;

    const double dvx = v[b][0] - v[a][0], dvy = v[b][1] - v[a][1];
    const double vn = dvx * nx + dvy * ny;
    const double vs = dvx * tx + dvy * ty - omega[a][2] * la - omega[b][2] * lb;

    const double fn = kn[type] * area * (L - s[R0]);    // tension positive
    s[FS] -= ks[type] * area * vs * inc;
    s[MOM] -= kn[type] * inertia * (omega[b][2] - omega[a][2]) * inc;

    // 1/A = 0.5/R and R/I = 1.5/R^2 (divisions are the slow part of this loop)
    const double sigma_n = -0.5 * fn * inv_R;
    const double sigma = -sigma_n + 1.5 * std::fabs(s[MOM]) * inv_R * inv_R;
    const double tau = 0.5 * std::fabs(s[FS]) * inv_R;
    int mode = 0;
    if (sigma >= sigma_c[type])
      mode = 1;
    else if (tau >= cohesion[type] + sigma_n * tan_phi[type])
      mode = 2;

    if (mode) {
      if (a < nlocal) {
        // one record per bond: by the rank that owns the lower-ID atom
        const double time = update->atime + (update->ntimestep - update->atimestep) * dt;
        state->record_break(time, x[a][0] + la * nx, x[a][1] + la * ny, mode, tag[a], tag[b],
                            sigma, tau, sigma_n);
        nbroken++;
      }
      bondlist[n][2] = 0;
      break_bond(n, i1, i2);
      state->forget(n);
      continue;
    }

    const double fsn = s[FS] - gamma_s[type] * vs;
    const double fnn = -fn - gamma_n[type] * vn;    // along n, on b
    const double fbx = fnn * nx + fsn * tx, fby = fnn * ny + fsn * ty;
    const double tq_b = -lb * fsn + s[MOM];
    const double tq_a = -la * fsn - s[MOM];

    if (newton_bond || b < nlocal) {
      f[b][0] += fbx;
      f[b][1] += fby;
      torque[b][2] += tq_b;
    }
    if (newton_bond || a < nlocal) {
      f[a][0] -= fbx;
      f[a][1] -= fby;
      torque[a][2] += tq_a;
    }

    if (evflag) {
      double ebond = 0.0;
      if (eflag)
        ebond = 0.5 * fn * fn / (kn[type] * area) + 0.5 * s[FS] * s[FS] / (ks[type] * area) +
            0.5 * s[MOM] * s[MOM] / (kn[type] * inertia);
      // force on a, separation x_a - x_b
      ev_tally_xyz(a, b, nlocal, newton_bond, ebond, -fbx, -fby, 0.0, -dx, -dy, 0.0);
    }
  }
  r0_max = r0max;

  // atom->nbonds is global: every rank subtracts the breaks of all ranks
  bigint mine = nbroken, all = nbroken;
  if (comm->nprocs > 1) MPI_Allreduce(&mine, &all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  atom->nbonds -= all;
}

void BondDemParallel::break_bond(int /*n*/, int i1, int i2)
{
  // remove the bond from the bond list of each local endpoint (its state: FixDemBondState::forget)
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
  }
}

double BondDemParallel::single(int type, double rsq, int i, int j, double &fforce)
{
  // the normal force only (for compute bond/local): fforce is F / r along the separation
  fforce = 0.0;
  if (type <= 0 || !state) return 0.0;
  const int loc = i < atom->nlocal ? i : j;
  const int oth = loc == i ? j : i;
  state->sync();    // the atoms' copies are current only after a sync
  const int k = state->slot_of(loc, atom->tag[oth]);
  if (k < 0) return 0.0;
  const double *s = state->values(loc, k);
  const double L = std::sqrt(rsq);
  const double R = lambda[type] * std::fmin(atom->radius[i], atom->radius[j]);
  const double fn = kn[type] * 2.0 * R * (L - s[R0]);
  fforce = -fn / L;
  return 0.5 * fn * fn / (kn[type] * 2.0 * R);
}

void BondDemParallel::write_restart(FILE *fp)
{
  const int nt = atom->nbondtypes + 1;
  double *arrays[8] = {kn, ks, lambda, sigma_c, cohesion, tan_phi, gamma_n, gamma_s};
  for (auto *a : arrays) fwrite(&a[1], sizeof(double), nt - 1, fp);
}

void BondDemParallel::read_restart(FILE *fp)
{
  allocate();
  const int nt = atom->nbondtypes + 1;
  double *arrays[8] = {kn, ks, lambda, sigma_c, cohesion, tan_phi, gamma_n, gamma_s};
  if (comm->me == 0)
    for (auto *a : arrays) utils::sfread(FLERR, &a[1], sizeof(double), nt - 1, fp, nullptr, error);
  for (auto *a : arrays) MPI_Bcast(&a[1], nt - 1, MPI_DOUBLE, 0, world);
  for (int i = 1; i < nt; i++) setflag[i] = 1;
}

void BondDemParallel::write_restart_settings(FILE *) {}

void BondDemParallel::read_restart_settings(FILE *) {}
