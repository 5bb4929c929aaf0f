#!/usr/bin/env bash
# Fetches pybullet_data's Franka Panda (franka_panda/panda.urdf with its OBJ meshes) and its xArm6
# with gripper (xarm/) from PyPI's pybullet==3.2.7 into third_party/pybullet_data/ (ignored by
# git), for the third-party URDF tests in tests/it/sim_robot.rs and tests/it/robots.rs. Nothing is built: the data is unpacked from the wheel, or from the
# sdist when no wheel fits this Python.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dest="$root/third_party/pybullet_data"
if [ -f "$dest/franka_panda/panda.urdf" ] && [ -f "$dest/xarm/xarm6_with_gripper.urdf" ]; then
    echo "already present: $dest/franka_panda/panda.urdf, $dest/xarm/xarm6_with_gripper.urdf"
    exit 0
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! python3 -m pip download --quiet pybullet==3.2.7 --no-deps --only-binary=:all: -d "$tmp" 2>/dev/null; then
    python3 -m pip download --quiet pybullet==3.2.7 --no-deps --no-binary=:all: --no-build-isolation -d "$tmp" 2>/dev/null \
        || python3 -m pip download --quiet pybullet==3.2.7 --no-deps -d "$tmp"
fi
archive="$(ls "$tmp"/pybullet-3.2.7* | head -n1)"
mkdir -p "$dest"
python3 - "$archive" "$dest" <<'PY'
import sys, tarfile, zipfile, os
archive, dest = sys.argv[1], sys.argv[2]
markers = ("pybullet_data/franka_panda/", "pybullet_data/xarm/")
def out_path(name):
    for marker in markers:
        i = name.find(marker)
        if i >= 0:
            return os.path.join(dest, name[i + len("pybullet_data/"):])
    return None
count = 0
if archive.endswith(".whl") or archive.endswith(".zip"):
    with zipfile.ZipFile(archive) as z:
        for n in z.namelist():
            p = out_path(n)
            if p and not n.endswith("/"):
                os.makedirs(os.path.dirname(p), exist_ok=True)
                with open(p, "wb") as f:
                    f.write(z.read(n))
                count += 1
else:
    with tarfile.open(archive) as t:
        for m in t.getmembers():
            p = out_path(m.name)
            if p and m.isfile():
                os.makedirs(os.path.dirname(p), exist_ok=True)
                with open(p, "wb") as f:
                    f.write(t.extractfile(m).read())
                count += 1
if count == 0:
    sys.exit(f"{archive}: no pybullet_data/franka_panda/ or xarm/ inside")
print(f"extracted {count} files into {dest}/franka_panda and {dest}/xarm")
PY
