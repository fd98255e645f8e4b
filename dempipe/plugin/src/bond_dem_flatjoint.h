/* dempipe: the flat-joint contact (Potyondy 2012; seed 3.5.2, Table 3-1) for 2D disks of unit
   thickness. Style `dem/flatjoint`; see bond_dem_flatjoint.cpp for the force law. */
#ifndef DEMPIPE_BOND_DEM_FLATJOINT_H
#define DEMPIPE_BOND_DEM_FLATJOINT_H

#include "bond_dem.h"

namespace LAMMPS_NS {

class BondDemFlatJoint : public BondDem {
 public:
  BondDemFlatJoint(class LAMMPS *);
  void compute(int, int) override;
  void init_style() override;
  double single(int, double, int, int, double &) override;

  static constexpr int kMaxSegments = 16;
  // state per bond: reference distance L0 (m), relative rotation theta (rad), accumulated shear
  // displacement us (m), kind, then per segment its shear stress tau (Pa) and whether it is
  // bonded (1/0). Kinds: 1 bonded (some segment broken: the segments' values hold), 2 gapped,
  // 3 slit, 4 intact (bonded, no segment broken yet: tau[0] is every segment's shear stress and
  // the other per-segment values are not kept, so the bond loop reads 5 doubles, not 4 + 2N)
  enum { L0 = 0, THETA = 1, US = 2, KIND = 3, SEG = 4 };
  enum { BONDED = 1, GAPPED = 2, SLIT = 3, INTACT = 4 };
  // coefficients per bond type, in bond_coeff order
  enum { KN, KS, LAMBDA, MU, GAP, PHI_B, PHI_G, SEED, SIGMA_B, COH_B, PHI_BOND, NCOEFF };

 protected:
  int nseg;    // segments per joint (bond_style setting `segments N`)
  // per bond type, read by the bond loop (filled in init_style)
  struct TypeCoeffs {
    double kn, ks, lambda, mu, gap, sigma_b, c_b, tan_phi_b;
  };
  std::vector<TypeCoeffs> type_coeffs;
  int nstate() const override { return SEG + 2 * nseg; }
  bool contact_in_parallel() const override { return false; }
  std::string record_columns() const override;
  int setting(int narg, char **arg, int iarg) override;
  void check_coeffs(const double *v) override;
  void write_settings(FILE *) override;
  void read_settings(FILE *) override;
  int draw_kind(tagint a, tagint b, int type) const;
};

}    // namespace LAMMPS_NS

#endif
