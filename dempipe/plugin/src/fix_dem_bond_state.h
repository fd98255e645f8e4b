/* dempipe: per-bond state of the dem bond styles (dem/parallel, ...), kept in per-atom arrays.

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
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void min_pre_exchange() override;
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

  // The state of the bond list's entries, contiguous and in list order: gathered from the atoms'
  // slots when the list was rebuilt, handed back to them (scatter) before atoms can move
  // (pre_exchange, the end of a run) and, as a second guard, at the first per-atom callback
  // that moves data (exchange, sort, deletion) or writes it, and before single() reads it.
  // Returns the first NHOT values of each entry (nhot doubles per entry); cold_values() the
  // rest (ncold per entry), which a bond loop reads only now and then: kept apart, they do not
  // crowd the cache. fresh(n) says entry n's bond had no state yet (the bond style sets it).
  double *bond_values(int **bondlist, int nbondlist);
  double *cold_values() { return bcold.data(); }
  // kept in compact arrays beside the entries: the bond loop reads them for every bond
  bool fresh(int n) const { return fresh_flags[n] != 0; }
  // entry n's second atom has the lower ID (the styles compute in atom-ID order)
  bool flipped(int n) const { return flip_flags[n] != 0; }
  void set_initialised(int n) { fresh_flags[n] = 0; }
  // the same flags as arrays, for a bond loop that keeps them in locals (a call in its rare
  // branches would otherwise make the compiler reload them through the fix for every bond)
  unsigned char *fresh_data() { return fresh_flags.data(); }
  const unsigned char *flip_data() const { return flip_flags.data(); }
  // entry n's bond broke: forget it in the list and on the local atoms
  void forget(int n);
  // scatter now if the list holds newer values than the atoms
  void sync();

  // the slot (0..maxbond-1) of local atom i's bond with atom ID `partner`, or -1
  int slot_of(int i, tagint partner) const
  {
    const double *row = store[i];
    const double p = static_cast<double>(partner);
    for (int k = 0; k < maxbond; k++)
      if (row[k * stride] == p) return k;
    return -1;
  }
  double *values(int i, int slot) const { return store[i] + slot * stride + 1; }
  // one break: time, contact point, mode (1 tension, 2 shear, 3 other), IDs, extra values
  void record_break(double time, double x, double y, int mode, tagint a, tagint b,
                    double v1, double v2, double v3);
  void set_record_file(const std::string &path, const std::string &columns);

  int nvalues;    // doubles of state per bond
  int nhot, ncold;    // the leading values read every step, the rest (nvalues = nhot + ncold)
  int maxbond;    // slots per atom
  int stride;     // 1 (partner ID) + nvalues

 private:
  double **store;
  // the gathered list: atoms, their slots (-1: not local, or newton_bond on), IDs for checking
  struct Entry {
    int i1, i2, k1, k2;
    tagint t1, t2;
    bool alive;
  };
  std::vector<Entry> entries;
  std::vector<unsigned char> fresh_flags, flip_flags;
  std::vector<double> bhot, bcold;
  bool dirty;          // bhot, bcold newer than the atoms' slots
  bool list_valid;     // entries' atom indices still those of the atoms
  bigint list_ncalls;  // neighbor->ncalls when gathered
  int **list_ptr;
  int list_n;
  void gather(int **bondlist, int nbondlist);
  void scatter();
  // a zeroed slot for local atom i's bond with `partner` (an empty slot, or one whose bond is
  // gone); returns the slot
  int create(int i, tagint partner);
  void clear(int i, tagint partner);
  std::vector<double> records;    // kRecordFields per break, since the last write
  bigint nbreak[3];               // breaks found on this rank: tension, shear, other
  std::string record_file, record_columns;
  bool file_started;
};

}    // namespace LAMMPS_NS

#endif
