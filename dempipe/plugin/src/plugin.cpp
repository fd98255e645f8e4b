/* dempipe's LAMMPS plugin: registers the dem bond styles, their state fix and the surface-pressure fix. */
#include "plugin_abi.h"

#include "bond_dem_flatjoint.h"
#include "bond_dem_parallel.h"
#include "fix_dem_bond_state.h"
#include "fix_dem_surface_pressure.h"

using namespace LAMMPS_NS;

#ifndef DEMPIPE_LAMMPS_VERSION
#error "build with -DDEMPIPE_LAMMPS_VERSION=\"<the LAMMPS version string, e.g. 22 Jul 2025>\""
#endif

static Bond *make_parallel(LAMMPS *lmp)
{
  return new BondDemParallel(lmp);
}

static Bond *make_flatjoint(LAMMPS *lmp)
{
  return new BondDemFlatJoint(lmp);
}

static Fix *make_state(LAMMPS *lmp, int narg, char **arg)
{
  return new FixDemBondState(lmp, narg, arg);
}

static Fix *make_surface_pressure(LAMMPS *lmp, int narg, char **arg)
{
  return new FixDemSurfacePressure(lmp, narg, arg);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto reg = reinterpret_cast<dem_plugin_register>(regfunc);
  dem_plugin_descriptor d;
  d.version = DEMPIPE_LAMMPS_VERSION;
  d.author = "dempipe";
  d.handle = handle;

  d.style = "bond";
  d.name = "dem/parallel";
  d.info = "linear parallel bond, 2D (Potyondy & Cundall 2004)";
  d.creator.force = reinterpret_cast<dem_factory_force *>(&make_parallel);
  reg(&d, lmp);

  d.name = "dem/flatjoint";
  d.info = "flat-joint contact, 2D (Potyondy 2012)";
  d.creator.force = reinterpret_cast<dem_factory_force *>(&make_flatjoint);
  reg(&d, lmp);

  d.style = "fix";
  d.name = "dem/bond/state";
  d.info = "per-bond state of the dem/* bond styles";
  d.creator.fix = reinterpret_cast<dem_factory_fix *>(&make_state);
  reg(&d, lmp);

  d.name = "dem/surface/pressure";
  d.info = "a fluid pressure along the exposed surface's normal, 2D (seed 5.2.5)";
  d.creator.fix = reinterpret_cast<dem_factory_fix *>(&make_surface_pressure);
  reg(&d, lmp);
}
