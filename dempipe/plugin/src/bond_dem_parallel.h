/* dempipe: the linear parallel bond of Potyondy & Cundall (2004) for 2D disks of unit thickness
   (seed 3.2.3.2). Style `dem/parallel`; see bond_dem_parallel.cpp for the force law. */
#ifndef DEMPIPE_BOND_DEM_PARALLEL_H
#define DEMPIPE_BOND_DEM_PARALLEL_H

#include "bond_dem.h"

namespace LAMMPS_NS {

class BondDemParallel : public BondDem {
 public:
  BondDemParallel(class LAMMPS *);
  void compute(int, int) override;
  void init_style() override;
  double single(int, double, int, int, double &) override;

  // state per bond: reference length r0 (m), shear force Fs (N), moment M (N m), the contact's
  // elastic shear force Ec (N), sqrt(m_eff) of its disks (sqrt kg, set in each run's setup); Fs
  // and Ec along t = z x n with n from the lower-ID atom to the higher
  enum { R0 = 0, FS = 1, MOM = 2, EC = 3, SQRT_MEFF = 4, NSTATE = 5 };
  // coefficients per bond type, in bond_coeff order
  enum { KN, KS, LAMBDA, SIGMA_C, COHESION, PHI, GAMMA_N, GAMMA_S, K_C, KT_C, MU_C, E_C, XT_C, NCOEFF };

 protected:
  int nstate() const override { return NSTATE; }
  static double restitution_damping(double e);
  std::string record_columns() const override;
  void check_coeffs(const double *v) override;
  // per bond type, read by the bond loop (filled in init_style): kn_bar A / R, ks_bar A / R,
  // kn_bar I / R^3 (A = 2 R t, I = (2R)^3 t / 12), lambda, strengths, tan(phi), dashpots; the
  // contact's stiffnesses, friction, tangential damping fraction and dashpot per sqrt(m_eff),
  // d sqrt(k_c)
  struct TypeCoeffs {
    double kn_area, ks_area, kn_inertia, lambda, sigma_c, cohesion, tan_phi, gamma_n, gamma_s;
    double k_c, kt_c, mu_c, xt_c, damp_sqrt_k;
  };
  std::vector<TypeCoeffs> type_coeffs;
};

}    // namespace LAMMPS_NS

#endif
