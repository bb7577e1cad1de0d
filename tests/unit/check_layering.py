#!/usr/bin/python3
"""The folders' layering (docs/design.md, "Folders are libraries"): a file
includes headers only of its own folder and of the folders below it.
Usage: check_layering.py SOURCE_DIR. Prints each include that breaks it."""
import pathlib
import re
import sys

# folder -> the folders it may include besides itself
BELOW = {
    "common/system": set(),
    "common/config": set(),
    "common/volume": {"common/system"},
    "common/render": {"common/volume", "common/system"},
    "common/image": {"common/render", "common/volume", "common/system"},
    "proto": {"common/render", "common/volume", "common/system", "common/config"},
    "net": {"proto", "common/render", "common/volume", "common/system", "common/config"},
}
INCLUDE = re.compile(r'^#include "((?:common/[a-z]+|[a-z]+)/[^"]+)"', re.M)

root = pathlib.Path(sys.argv[1])
bad = []
for folder, allowed in BELOW.items():
    for f in sorted((root / folder).glob("*.[hc]*")):
        for inc in INCLUDE.findall(f.read_text()):
            where = str(pathlib.PurePath(inc).parent)
            if where != folder and where not in allowed:
                bad.append(f"{f.relative_to(root)}: includes {inc}, above {folder}")
print("\n".join(bad) if bad else f"check_layering: {len(BELOW)} folders, every include below its own")
sys.exit(1 if bad else 0)
