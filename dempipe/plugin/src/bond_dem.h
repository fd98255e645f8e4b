/* dempipe: what the dem bond styles share (dem/parallel, dem/flatjoint): per-type coefficients
   and their restart, the per-bond state fix, the `record FILE` setting, removing a broken bond
   from its atoms, and keeping atom->nbonds right on every rank. */
#ifndef DEMPIPE_BOND_DEM_H
#define DEMPIPE_BOND_DEM_H

#include "bond.h"

#include <cmath>

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixDemBondState;

// The bond loop's geometry and kinematics a chunk of bonds at a time: the atoms in atom-ID order
// (a the lower ID), their separation and its length and inverse, relative velocity and spins.
// Gathering the atoms' values in a loop of their own lets the CPU fetch many at once; the square
// roots and divisions of a chunk run in another, which the compiler vectorises. Inside the force
// loop each bond waited for its own (perf put about a fifth of that loop's time there).
struct BondChunk {
  static constexpr int kSize = 64;
  int first, count;
  int a[kSize], b[kSize];
  double dx[kSize], dy[kSize], L[kSize], inv_L[kSize];
  double dvx[kSize], dvy[kSize], wa[kSize], wb[kSize];

  // bonds first .. first + count - 1 of the list; x, v, omega are the atoms' contiguous 3-vectors
  void fill(int **bondlist, const unsigned char *flip, const double *x, const double *v,
            const double *omega, int first_, int nbondlist)
  {
    first = first_;
    count = nbondlist - first < kSize ? nbondlist - first : kSize;
    for (int k = 0; k < count; k++) {
      const int *bond = bondlist[first + k];
      const int i1 = bond[0], i2 = bond[1];
      const int ia = flip[first + k] ? i2 : i1, ib = flip[first + k] ? i1 : i2;
      a[k] = ia;
      b[k] = ib;
      dx[k] = x[3 * ib] - x[3 * ia];
      dy[k] = x[3 * ib + 1] - x[3 * ia + 1];
      dvx[k] = v[3 * ib] - v[3 * ia];
      dvy[k] = v[3 * ib + 1] - v[3 * ia + 1];
      wa[k] = omega[3 * ia + 2];
      wb[k] = omega[3 * ib + 2];
    }
    for (int k = count; k < kSize; k++) dx[k] = dy[k] = 1.0;
    // all kSize entries: a loop of fixed length, which -O2 vectorises
    for (int k = 0; k < kSize; k++) {
      // never zero, so the division is safe (1e-300 is far below the last digit of any real
      // bond's r^2: it changes nothing there; a broken entry's length is not used)
      const double r2 = dx[k] * dx[k] + dy[k] * dy[k] + 1e-300;
      L[k] = std::sqrt(r2);
      inv_L[k] = 1.0 / L[k];
    }
  }
};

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

  // doubles of state per bond, known once settings are read; the leading nstate_hot() of them
  // are read for every bond every step, the rest only now and then (the state fix keeps them apart)
  virtual int nstate() const = 0;
  virtual int nstate_hot() const { return nstate(); }
  virtual std::string record_columns() const = 0;
  // a style's own keyword in settings(): number of words used, 0 if not its keyword
  virtual int setting(int /*narg*/, char ** /*arg*/, int /*iarg*/) { return 0; }
  // check one type's coefficients (error->all on a bad value)
  virtual void check_coeffs(const double *values) = 0;
  virtual void write_settings(FILE *) {}
  virtual void read_settings(FILE *) {}

  void allocate();
  void find_or_create_state();
  // remove the bond between atoms i1 and i2 from each local one's bond list and special list
  // (so the next neighbour list lets them touch; unmask_pair lets the current one)
  void remove_bond(int i1, int i2);
  // bond list entry n (atoms i1, i2) broke or was deleted: out of the list, the atoms' bond
  // lists and the state fix
  void drop(int n, int i1, int i2);

  // What a bond loop reads of the atoms, taken into locals once (the calls in a loop's rare
  // branches would otherwise make the compiler reload them through `this` for every bond); the
  // per-atom 3-vectors through their contiguous blocks (as LAMMPS's OPENMP styles read them: one
  // load per value, not a row pointer and then the value); null on a rank without atoms yet
  // (its bond list is empty, but it still takes part in the collective calls after the loop)
  struct AtomArrays {
    double *x, *v, *omega, *f, *torque;
    const double *radius, *rmass;
    const tagint *tag;
    int nlocal, newton_bond;

    // a pair's force (fx, fy on b, the opposite on a) and z torques, on its atoms this rank
    // updates (both with newton_bond)
    void apply(int a, int b, double fx, double fy, double tq_a, double tq_b) const
    {
      if (newton_bond || b < nlocal) {
        f[3 * b] += fx;
        f[3 * b + 1] += fy;
        torque[3 * b + 2] += tq_b;
      }
      if (newton_bond || a < nlocal) {
        f[3 * a] -= fx;
        f[3 * a + 1] -= fy;
        torque[3 * a + 2] += tq_a;
      }
    }
  };
  AtomArrays atom_arrays() const;
  // let the pair style see local atom i and atom ID `partner` at once (see remove_bond)
  void unmask_pair(int i, tagint partner);
  // the simulation time of this step
  double now() const;
  // atom->nbonds is global: every rank subtracts the bonds removed on all ranks this step
  void count_removed(int nremoved);
};

}    // namespace LAMMPS_NS

#endif
