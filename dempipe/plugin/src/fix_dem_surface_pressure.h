/* dempipe: a fluid pressure on the exposed surface of a 2D granular body, along the surface's
   local normal (the bottom-hole pressure of seed 5.2.5; PFC applies it along a chain of surface
   balls).

     fix ID group dem/surface/pressure P keyword value ...
       x XLO XHI, y YLO YHI   the region the fluid and the rock share (required): its bottom and
                              left sides are walls, its top is open to the fluid
       cell C                 grid cell size (required), m
       dilate D               each disk counts as covering the cells within r + D of its centre,
                              m: gaps narrower than 2D between neighbours are sealed (default 0)
       every N                re-find the surface every N steps (default 1)
       right yes|no           the right side is open to the fluid too (default no)
       ramp T                 the pressure rises linearly from 0 to P over the first T seconds
                              of simulated time (default 0: at once)
       obstacle GROUP         disks of GROUP (a tool) keep the fluid out but carry no load
       seal S                 a closed side (the left; the right unless open) keeps the fluid out
                              of the gaps between it and the rock: in the columns within S of it,
                              no cell up to the row of their highest rock cell is fluid, and
                              such a cell's faces on the fluid load the row's nearest rock disk
                              inward (default 0)

   Every N steps the disks of the fix's group, each dilated by D, are rasterized on the grid
   (cell centre within r + D of a disk centre); the fluid is every uncovered cell reachable from
   the open sides through uncovered cells (4-connected). Every face between a covered cell and a
   fluid cell (or an open side) carries P x face length, pushing from the fluid into the rock, on
   the disk whose surface lies farthest outside the cell's centre (the one that covers it most).
   Summed over the faces, the load on a body is exactly P times the projection of its wetted
   boundary in each direction (a discrete divergence theorem): a closed chip gets none net, the
   groove's walls get their sideways share. Between updates the same loads act on the same disks
   (found by atom ID, so they follow them across ranks; a deleted disk's share lapses).

   Global vector: 1, 2 the load applied this step, summed over the disks (N per metre of
   thickness in a 2D model); 3 the wetted length at the last update (the faces' lengths: on a
   staircase of cells, the sum of the boundary's |dx| and |dy|), m.
   Per-atom array: 1, 2 the load on each disk this step (0 for disks the fluid does not touch). */
#ifndef DEMPIPE_FIX_DEM_SURFACE_PRESSURE_H
#define DEMPIPE_FIX_DEM_SURFACE_PRESSURE_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixDemSurfacePressure : public Fix {
 public:
  FixDemSurfacePressure(class LAMMPS *, int, char **);
  ~FixDemSurfacePressure() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_vector(int) override;
  double memory_usage() override;

 private:
  double pressure, cell_req, dilate, ramp, seal;
  double xlo, xhi, ylo, yhi;
  int every;
  bool right_open;
  int obstacle_group, obstacle_bit;

  int nx, ny;
  double cx, cy;    // the cells' size in x and y (the region tiled exactly)
  // per cell, reduced over ranks: the covering disk's (r - distance)/r-free measure and tag
  struct Owner {
    double depth;    // how far the cell's centre lies inside the disk's dilated surface, m
    int tag;         // the disk's atom ID (0: none)
  };
  std::vector<Owner> owner, owner_all;
  std::vector<int> solid, solid_all;    // covered by an obstacle
  std::vector<unsigned char> fluid, sealed;
  std::vector<int> proxy;    // a sealed cell's load goes to this disk (atom ID)
  std::vector<int> queue;

  // the loads found at the last update: one entry per loaded disk
  struct Load {
    int tag;
    double fx, fy;
  };
  std::vector<Load> loads;
  double wetted;
  bigint last_update;
  double applied[2], applied_all[2];
  bool applied_reduced;
  double **load_atom;
  int maxatom;

  void update_surface();
  double scale() const;
};

}    // namespace LAMMPS_NS

#endif
