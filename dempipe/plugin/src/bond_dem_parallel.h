/* dempipe: the linear parallel bond of Potyondy & Cundall (2004) for 2D disks of unit thickness
   (seed 3.2.3.2). Style `dem/parallel`; see bond_dem_parallel.cpp for the force law. */
#ifndef DEMPIPE_BOND_DEM_PARALLEL_H
#define DEMPIPE_BOND_DEM_PARALLEL_H

#include "bond.h"

#include <string>

namespace LAMMPS_NS {

class FixDemBondState;

class BondDemParallel : public Bond {
 public:
  BondDemParallel(class LAMMPS *);
  ~BondDemParallel() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double single(int, double, int, int, double &) override;

  // state per bond: reference length r0 (m), shear force Fs (N), moment M (N m); all on the
  // higher-ID atom, Fs along t = z x n with n from the lower-ID atom to the higher
  enum { R0 = 0, FS = 1, MOM = 2, NSTATE = 3 };

 protected:
  double *kn, *ks, *lambda, *sigma_c, *cohesion, *tan_phi, *gamma_n, *gamma_s;
  double r0_max;
  std::string record_file;
  FixDemBondState *state;
  void allocate();
  void find_or_create_state();
  void break_bond(int n, int i, int j);
};

}    // namespace LAMMPS_NS

#endif
