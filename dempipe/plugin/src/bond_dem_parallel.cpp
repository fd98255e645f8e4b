/* dempipe: linear parallel bond model (Potyondy & Cundall 2004; seed 3.2.3.2), 2D, unit thickness.

   As PFC's linear parallel bond model, one entry carries both of a bonded pair's interfaces: the
   linear contact (PFC's linear model, the material's contact) and the finite-size bond beside it.
   The pair style skips bonded pairs (special_bonds lj 0 1 1 coul 1 1 1) and takes the contact
   over when the bond breaks (its neighbour list is told at once, not at the next rebuild).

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
   The contact, while the disks overlap by delta = r_a + r_b - L > 0 (the pair style's hooke,
   linear_history and coeff_restitution damping, written for 2D):
     normal         Fc = k_c delta - c Vn              (on b along n; c = d sqrt(m_eff k_c), d from
                                                        the restitution e: -2 ln e / sqrt(pi^2 + ln^2 e))
     shear          Ec += -k_t Vs dt, Ft = Ec - x_t c Vs, |Ft| <= mu |Fc| (Coulomb: Ec follows)
   It breaks (PFC's maximum-stress rule) when
     sigma = Fn / A + |M| R / I >= sigma_c                         (tension), or else
     tau   = |Fs| / A >= c + sigma_n tan(phi), sigma_n = -Fn / A   (shear, Mohr-Coulomb),
   and is then removed from both atoms' bond lists; that step's contact force still acts.

   bond_style dem/parallel [record FILE]
   bond_coeff T kn_bar ks_bar lambda sigma_c cohesion phi_deg gamma_n gamma_s k_c k_t mu e x_t
     kn_bar, ks_bar in Pa/m (stiffness per area), sigma_c and cohesion in Pa, phi in degrees,
     gamma_n, gamma_s in N s/m; the contact's k_c, k_t in N/m, friction mu, restitution e (0 < e
     <= 1) and tangential damping x_t as a fraction of the normal (the pair_coeff's values). */
#include "bond_dem_parallel.h"

#include "atom.h"
#include "error.h"
#include "fix_dem_bond_state.h"
#include "force.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>

using namespace LAMMPS_NS;

BondDemParallel::BondDemParallel(LAMMPS *lmp) :
    BondDem(lmp, "dem/parallel", "DEMPIPE_PARALLEL_STATE",
            {"kn_bar", "ks_bar", "lambda", "sigma_c", "cohesion", "phi_deg", "gamma_n", "gamma_s",
             "k_contact", "kt_contact", "mu_contact", "e_contact", "xt_contact"})
{
}

void BondDemParallel::init_style()
{
  BondDem::init_style();
  if (!atom->rmass_flag) error->all(FLERR, "bond_style dem/parallel needs per-atom masses (rmass)");
  type_coeffs.assign(atom->nbondtypes + 1, TypeCoeffs{});
  for (int t = 1; t <= atom->nbondtypes; t++)
    type_coeffs[t] = {2.0 * coeffs[KN][t],      2.0 * coeffs[KS][t],     coeffs[KN][t] * 8.0 / 12.0,
                      coeffs[LAMBDA][t],        coeffs[SIGMA_C][t],      coeffs[COHESION][t],
                      std::tan(coeffs[PHI][t] * M_PI / 180.0), coeffs[GAMMA_N][t], coeffs[GAMMA_S][t],
                      coeffs[K_C][t],           coeffs[KT_C][t],         coeffs[MU_C][t],
                      coeffs[XT_C][t],          restitution_damping(coeffs[E_C][t]) * std::sqrt(coeffs[K_C][t])};
}

std::string BondDemParallel::record_columns() const
{
  return "time_s x_m y_m mode(1=tension,2=shear) id_a id_b sigma_Pa tau_Pa sigma_n_Pa";
}

double BondDemParallel::restitution_damping(double e)
{
  // the linear spring-dashpot's damping for restitution e, per sqrt(m_eff k) (as LAMMPS's
  // coeff_restitution damping gives a hooke contact)
  if (e >= 1.0) return 0.0;
  const double ln_e = std::log(e);
  return -2.0 * ln_e / std::sqrt(M_PI * M_PI + ln_e * ln_e);
}

void BondDemParallel::check_coeffs(const double *v)
{
  for (int k = 0; k < NCOEFF; k++)
    if (v[k] < 0.0) error->all(FLERR, "bond_coeff dem/parallel: {} = {} must be >= 0", coeff_names[k], v[k]);
  if (v[KN] <= 0.0 || v[KS] <= 0.0 || v[LAMBDA] <= 0.0)
    error->all(FLERR, "bond_coeff dem/parallel: kn_bar, ks_bar and lambda must be > 0");
  if (v[PHI] >= 90.0) error->all(FLERR, "bond_coeff dem/parallel: phi_deg = {} must be < 90", v[PHI]);
  if (v[E_C] <= 0.0 || v[E_C] > 1.0)
    error->all(FLERR, "bond_coeff dem/parallel: e_contact = {} must be in (0, 1]", v[E_C]);
}

void BondDemParallel::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  const AtomArrays A = atom_arrays();    // locals, see AtomArrays
  const double *const x = A.x, *const radius = A.radius;
  const tagint *const tag = A.tag;
  int **bondlist = neighbor->bondlist;
  const int nbondlist = neighbor->nbondlist;
  const int nlocal = A.nlocal;
  const TypeCoeffs *tcs = type_coeffs.data();
  // the forces a run's setup recomputes at unchanged positions must not increment the state
  const bool setup = update->setupflag;
  const double inc = setup ? 0.0 : update->dt;
  int nbroken = 0;
  double r0max = r0_max;

  double *sv = state->bond_values(bondlist, nbondlist);
  unsigned char *fresh = state->fresh_data();
  const unsigned char *flip = state->flip_data();
  BondChunk chunk;
  for (int first = 0; first < nbondlist; first += BondChunk::kSize) {
    chunk.fill(bondlist, flip, x, A.v, A.omega, first, nbondlist);
    for (int k = 0; k < chunk.count; k++) {
      const int n = first + k;
      const int type = bondlist[n][2];
      if (type <= 0) continue;
      const int i1 = bondlist[n][0], i2 = bondlist[n][1];    // i1 is always local
      const TypeCoeffs &c = tcs[type];
      double *s = sv + n * NSTATE;
      // in atom-ID order: ranks holding either copy then get identical numbers
      const int a = chunk.a[k], b = chunk.b[k];
      const double dx = chunk.dx[k], dy = chunk.dy[k];
      const double L = chunk.L[k];
      const bool is_fresh = fresh[n] != 0;
      if (is_fresh) {
        s[R0] = L;    // the bond's reference state: as it is when first seen
        fresh[n] = 0;
      }
      if (setup || is_fresh) {
        // the contact dashpot's mass term, once per run (masses change only between runs)
        const double ma = A.rmass[a], mb = A.rmass[b];
        s[SQRT_MEFF] = std::sqrt(ma * mb / (ma + mb));
      }
      if (s[R0] > r0max) r0max = s[R0];
      const double inv_L = chunk.inv_L[k];
      const double nx = dx * inv_L, ny = dy * inv_L;
      const double tx = -ny, ty = nx;
      const double ra = radius[a], rb = radius[b];
      const double la = ra + 0.5 * (L - ra - rb), lb = L - la;

      const double R = c.lambda * (ra < rb ? ra : rb);

      const double dvx = chunk.dvx[k], dvy = chunk.dvy[k], wa = chunk.wa[k], wb = chunk.wb[k];
      const double vn = dvx * nx + dvy * ny;
      const double vs = dvx * tx + dvy * ty - wa * la - wb * lb;

      // the contact: while the disks overlap (its force also acts in a step the bond breaks)
      double fcn = 0.0, fct = 0.0;    // on b, along n (push apart: positive) and t
      const double delta = ra + rb - L;
      if (delta > 0.0) {
        const double damp = c.damp_sqrt_k * s[SQRT_MEFF];    // d sqrt(m_eff k_c)
        fcn = c.k_c * delta - damp * vn;
        double ec = s[EC] - c.kt_c * vs * inc;
        fct = ec - c.xt_c * damp * vs;
        const double limit = c.mu_c * std::fabs(fcn);
        if (std::fabs(fct) > limit) {    // sliding: the elastic part follows the Coulomb limit
          fct = std::copysign(limit, fct);
          ec = fct + c.xt_c * damp * vs;
        }
        s[EC] = ec;
      } else {
        s[EC] = 0.0;
      }

      const double fn = c.kn_area * R * (L - s[R0]);    // tension positive
      const double fs = s[FS] - c.ks_area * R * vs * inc;
      const double mom = s[MOM] - c.kn_inertia * R * R * R * (wb - wa) * inc;
      s[FS] = fs;
      s[MOM] = mom;

      // PFC's stresses, sigma = Fn / A + |M| R / I and tau = |Fs| / A with 1/A = 0.5/R and R/I =
      // 1.5/R^2, compared times R^2 and R (divisions are the slow part of this loop); the
      // stresses themselves only for a break's record
      const double tension = 0.5 * fn * R + 1.5 * std::fabs(mom);    // sigma R^2
      const double shear = 0.5 * std::fabs(fs);                      // tau R
      int mode = 0;
      if (tension >= c.sigma_c * R * R)
        mode = 1;
      else if (shear >= c.cohesion * R - 0.5 * fn * c.tan_phi)    // (c + sigma_n tan phi) R
        mode = 2;

      // along n and t on b: the contact, and the bond unless it broke now
      double fnn = fcn, fsn = fct, mb = 0.0;
      if (mode) {
        if (a < nlocal) {
          // one record per bond: by the rank that owns the lower-ID atom
          const double sigma_n = -0.5 * fn / R, sigma = tension / (R * R), tau = shear / R;
          state->record_break(now(), x[3 * a + 0] + la * nx, x[3 * a + 1] + la * ny, mode, tag[a], tag[b],
                              sigma, tau, sigma_n);
          nbroken++;
        }
        drop(n, i1, i2);
      } else {
        fsn += fs - c.gamma_s * vs;
        fnn += -fn - c.gamma_n * vn;
        mb = mom;
      }
      const double fbx = fnn * nx + fsn * tx, fby = fnn * ny + fsn * ty;
      const double tq_b = -lb * fsn + mb;
      const double tq_a = -la * fsn - mb;

      A.apply(a, b, fbx, fby, tq_a, tq_b);

      if (evflag) {
        double ebond = 0.0;
        if (eflag && !mode) {
          const double ka = c.kn_area * R, kb = c.ks_area * R, ki = c.kn_inertia * R * R * R;
          ebond = 0.5 * fn * fn / ka + 0.5 * fs * fs / kb + 0.5 * mom * mom / ki;
        }
        // force on a, separation x_a - x_b
        ev_tally_xyz(a, b, nlocal, A.newton_bond, ebond, -fbx, -fby, 0.0, -dx, -dy, 0.0);
      }
    }
  }
  r0_max = r0max;
  count_removed(nbroken);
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
  const double R = coeffs[LAMBDA][type] * std::fmin(atom->radius[i], atom->radius[j]);
  const double fn = coeffs[KN][type] * 2.0 * R * (L - s[R0]);
  const double delta = atom->radius[i] + atom->radius[j] - L;    // the contact's overlap
  fforce = (-fn + (delta > 0.0 ? coeffs[K_C][type] * delta : 0.0)) / L;
  return 0.5 * fn * fn / (coeffs[KN][type] * 2.0 * R);
}

