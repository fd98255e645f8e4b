/* dempipe: what the dem bond styles share (dem/parallel, dem/flatjoint): per-type coefficients
   and their restart, the per-bond state fix, the `record FILE` setting, removing a broken bond
   from its atoms, and keeping atom->nbonds right on every rank. */
#ifndef DEMPIPE_BOND_DEM_H
#define DEMPIPE_BOND_DEM_H

#include "bond.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixDemBondState;

class BondDem : public Bond {
 public:
  BondDem(class LAMMPS *, const char *style, const char *state_id,
          std::vector<std::string> coeff_names);
  ~BondDem() override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override { return r0_max; }
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;

 protected:
  const std::string style_name, state_id;
  const std::vector<std::string> coeff_names;
  std::vector<double *> coeffs;    // coeffs[k][type], in the order of coeff_names
  std::string record_file;
  FixDemBondState *state;
  double r0_max;

  // doubles of state per bond, known once settings are read
  virtual int nstate() const = 0;
  // true: the pair contact acts on bonded disks too (special_bonds lj 1 1 1); false: the bond
  // replaces the contact while it exists (special_bonds lj 0 1 1) and gives it back on deletion
  virtual bool contact_in_parallel() const = 0;
  virtual std::string record_columns() const = 0;
  // a style's own keyword in settings(): number of words used, 0 if not its keyword
  virtual int setting(int /*narg*/, char ** /*arg*/, int /*iarg*/) { return 0; }
  // check one type's coefficients (error->all on a bad value)
  virtual void check_coeffs(const double *values) = 0;
  virtual void write_settings(FILE *) {}
  virtual void read_settings(FILE *) {}

  void allocate();
  void find_or_create_state();
  // remove the bond between atoms i1 and i2 from each local one's bond list (and, when the
  // bond replaced the contact, from its special list, so the next neighbour list lets them touch)
  void remove_bond(int i1, int i2);
  // the simulation time of this step
  double now() const;
  // atom->nbonds is global: every rank subtracts the bonds removed on all ranks this step
  void count_removed(int nremoved);
};

}    // namespace LAMMPS_NS

#endif
