/* The LAMMPS plugin registration interface, declared here because the LAMMPS wheel does not
   ship its own header for it. Layout as documented for LAMMPS 22 Jul 2025 ("Writing plugins"
   in the LAMMPS developer guide): the loader calls lammpsplugin_init(lmp, handle, regfunc), and
   regfunc takes one descriptor per style. Written for dempipe; not a copy of LAMMPS's file. */
#ifndef DEMPIPE_PLUGIN_ABI_H
#define DEMPIPE_PLUGIN_ABI_H

extern "C" {
// factory for force styles (pair, bond, ...): takes the LAMMPS instance
typedef void *(dem_factory_force)(void *);
// factory for fix, compute and region styles: LAMMPS instance, argc, argv
typedef void *(dem_factory_fix)(void *, int, char **);
// factory for command styles
typedef void(dem_factory_command)(void *, int, char **);

struct dem_plugin_descriptor {
  const char *version;    // LAMMPS version string the plugin was built for
  const char *style;      // "bond", "fix", ...
  const char *name;       // the style's name in an input deck
  const char *info;
  const char *author;
  union {
    dem_factory_force *force;
    dem_factory_fix *fix;
    dem_factory_command *command;
  } creator;
  void *handle;    // the DSO handle the loader passes in
};

typedef void (*dem_plugin_register)(dem_plugin_descriptor *, void *);
}

#endif
