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

  // state per bond: reference length r0 (m), shear force Fs (N), moment M (N m); Fs along
  // t = z x n with n from the lower-ID atom to the higher
  enum { R0 = 0, FS = 1, MOM = 2, NSTATE = 3 };
  // coefficients per bond type, in bond_coeff order
  enum { KN, KS, LAMBDA, SIGMA_C, COHESION, PHI, GAMMA_N, GAMMA_S, NCOEFF };

 protected:
  int nstate() const override { return NSTATE; }
  bool contact_in_parallel() const override { return true; }
  std::string record_columns() const override;
  void check_coeffs(const double *v) override;
  std::vector<double> tan_phi;    // per type
};

}    // namespace LAMMPS_NS

#endif
