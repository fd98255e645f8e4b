"""Model only what a scene needs (issue 6): every built-in scenario rendered with its optional
components switched off holds none of their fixes, computes and dumps; switched on, it does (so
the check can fail). The cutting scene's cleaning, damping layer and force control are also
checked in test_cutting.py; here every scene, with the components each has. No engine needed."""

import re
import tomllib

import pytest
import tomli_w

from dempipe.components.material import builtin_materials
from dempipe.render import package_templates
from dempipe.runs import resolve

DEFINES = re.compile(r"^\s*(?:fix|compute|dump|region)\s+(\w+)", re.M)


def ids_of(partial: str) -> set[str]:
    """The fix, compute, dump and region IDs a partial defines (the partial is wholly optional)."""
    return set(DEFINES.findall((package_templates() / partial).read_text()))


COMPONENTS = {
    "seating": ids_of("_seating.j2"),
    "break record": ids_of("_bond_breaks.j2"),
    "confinement": ids_of("_confinement.j2"),
    "bottom-hole pressure": ids_of("_surface_pressure.j2"),
    "cleaning": ids_of("_cleaning.j2"),
    "damping layer": {"damp_layer", "rock_inner"},
    "particle dump": {"particles"},
}


@pytest.fixture(scope="module")
def spring_material(tmp_path_factory):
    """The medium concrete with spring bonds: they break on strain alone, so no break record."""
    data = tomllib.loads(builtin_materials()["medium"].read_text())
    data["name"] = "medium-spring"
    data["bond"]["model"] = "spring"
    path = tmp_path_factory.mktemp("materials") / "medium-spring.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def defined(ref: str, overrides) -> set[str]:
    decks = resolve(ref, list(overrides)).prepared.decks
    return {i for text in decks.values() for i in DEFINES.findall(text)}


# scenario -> (overrides switching every optional component off, overrides switching them on
# (None: the scene never has them), the components concerned); "{spring}" is the spring-bond
# material file. The specimen deck has none of the tests' or the cut's components, whatever its
# material: a bonded box of disks, servo walls, nothing else.
CASES = {
    "specimen": (["material=medium-rotational"], None, sorted(COMPONENTS)),
    # the deck's own break record is bpm/rotational's (the plugin's bonds record their breaks)
    "ucs": (['material="{spring}"'], ["loading.seat_stress=1e6", "material=medium-rotational"],
            ["seating", "break record"]),
    "tension": (['material="{spring}"'], ["material=medium-rotational"], ["break record"]),
    "ccs": (['material="{spring}"', "confinement.pressures=[0.0]"], ["material=medium-rotational"],
            ["confinement", "break record"]),
    "cutting-demo": (["cleaning.enabled=false", "damping_layer.enabled=false", "output.dump_interval=0"],
                     ["bottom_hole.pressure=1e6"],
                     ["cleaning", "damping layer", "particle dump", "bottom-hole pressure"]),
    "cutting-reference": (["cleaning.enabled=false", "damping_layer.enabled=false", "output.dump_interval=0"],
                          ["bottom_hole.pressure=1e6"],
                          ["cleaning", "damping layer", "particle dump", "bottom-hole pressure"]),
    "cutting-ch4": (["cleaning.enabled=false", "damping_layer.enabled=false", "output.dump_interval=0",
                     "bottom_hole.pressure=0"], [],
                    ["cleaning", "damping layer", "particle dump", "bottom-hole pressure"]),
    # the shaking table: the rock, the table, its pins; none of the tests' or the cut's components
    "shaking": ([], None, ["seating", "confinement", "cleaning", "damping layer", "particle dump",
                           "bottom-hole pressure", "break record"]),
}


def test_every_builtin_scenario_is_covered():
    from dempipe.scenario import builtin_scenarios

    assert set(builtin_scenarios()) == set(CASES)


@pytest.mark.engine  # renders a deck of a plugin rock: the plugin is compiled (a C++ compiler)
@pytest.mark.parametrize("ref", sorted(CASES))
def test_switched_off_components_leave_no_command_in_the_deck(ref, spring_material):
    off, on, components = CASES[ref]
    off = [o.format(spring=spring_material) for o in off]
    without = defined(ref, off)
    with_ = defined(ref, on) if on is not None else set()
    assert components
    for name in components:
        ids = COMPONENTS[name]
        assert ids and not ids & without, f"{ref}: {name} switched off but {sorted(ids & without)} in the deck"
        assert on is None or ids & with_, f"{ref}: {name} switched on but none of {sorted(ids)} in the deck"


@pytest.mark.engine  # renders a deck of a plugin rock: the plugin is compiled (a C++ compiler)
@pytest.mark.parametrize("ref", ["specimen", "ucs", "tension", "cutting-demo"])
def test_neighbor_skin_and_bin_size_follow_the_particle_size(ref):
    from dempipe.components.neighbor import SKIN_FRACTION

    def neighbor(d_min):
        deck = resolve(ref, [f"rock.min_diameter={d_min}"]).prepared.decks["in.lammps"]
        skin = float(re.search(r"^neighbor\s+(\S+) bin", deck, re.M).group(1))
        binsize = float(re.search(r"^neigh_modify .* binsize (\S+)", deck, re.M).group(1))
        return skin, binsize

    d_max = 6e-4 * 1.66  # rock.diameter_ratio's default
    skin, binsize = neighbor(6e-4)
    assert skin == pytest.approx(SKIN_FRACTION * d_max) and binsize == pytest.approx(0.5 * (d_max + skin))
    assert neighbor(4e-4) == pytest.approx((skin * 4 / 6, binsize * 4 / 6))
