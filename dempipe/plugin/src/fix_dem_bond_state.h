/* dempipe: per-bond state of the dem/* bond styles, kept in per-atom arrays.

   Every bond of a local atom may own a slot of NVALUES doubles, found by the partner's atom ID
   (so the slots survive bond-list compaction by delete_atoms and bond breaks). The arrays move
   with their atoms between MPI ranks (pack_exchange) and are written to binary restarts
   (pack_restart). The fix also keeps the break records of its bond style and writes them, from
   rank 0, to a text file after each run. Created by the bond style; not meant for a deck. */
#ifndef DEMPIPE_FIX_DEM_BOND_STATE_H
#define DEMPIPE_FIX_DEM_BOND_STATE_H

#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixDemBondState : public Fix {
 public:
  FixDemBondState(class LAMMPS *, int, char **);
  ~FixDemBondState() override;
  int setmask() override;
  void post_run() override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double compute_vector(int) override;
  double memory_usage() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  // the state of local atom i's bond with atom ID `partner`, or nullptr if it has none
  double *find(int i, tagint partner, int hint) const
  {
    const double *row = store[i];
    const double p = static_cast<double>(partner);
    if (hint >= 0 && hint < maxbond && row[hint * stride] == p) return store[i] + hint * stride + 1;
    for (int k = 0; k < maxbond; k++)
      if (row[k * stride] == p) return store[i] + k * stride + 1;
    return nullptr;
  }
  // a zeroed slot for that bond (an empty slot, or one whose bond is gone)
  double *create(int i, tagint partner, int hint);
  // forget local atom i's bond with `partner`
  void clear(int i, tagint partner);

  // one break: time, contact point, mode (1 tension, 2 shear, 3 other), IDs, extra values
  void record_break(double time, double x, double y, int mode, tagint a, tagint b,
                    double v1, double v2, double v3);
  void set_record_file(const std::string &path, const std::string &columns);

  int nvalues;    // doubles of state per bond
  int maxbond;    // slots per atom
  int stride;     // 1 (partner ID) + nvalues

 private:
  double **store;
  std::vector<double> records;    // kRecordFields per break, since the last write
  bigint nbreak[3];               // breaks found on this rank: tension, shear, other
  std::string record_file, record_columns;
  bool file_started;
};

}    // namespace LAMMPS_NS

#endif
