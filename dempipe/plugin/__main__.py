"""`python -m dempipe.plugin [path|build [--force]]`: where dempipe's LAMMPS plugin is, or build it."""

import sys

from ..errors import InputError
from . import build, plugin_path


def main(argv: list[str]) -> int:
    cmd = argv[0] if argv else "path"
    try:
        if cmd == "path":
            path = plugin_path(build=False)
            print(path if path.exists() else f"{path} (not built yet: python -m dempipe.plugin build)")
        elif cmd == "build":
            print(build(force="--force" in argv[1:]))
        else:
            print("usage: python -m dempipe.plugin [path|build [--force]]", file=sys.stderr)
            return 2
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
