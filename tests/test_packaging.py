"""A built wheel is complete: installed outside the source tree, it finds the robot
description and the scene presets it carries, and the commands run. (Building it fetches
setuptools from the package index, as any pip install of the project does.)"""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import amoeba_bullet.scanner

ROOT = Path(__file__).resolve().parent.parent

CHECK = """
import json, sys
from pathlib import Path
import amoeba_bullet
import amoeba_bullet.scanner
from amoeba_bullet.robot_model import URDF_PATH
from amoeba_bullet.scene import preset_names
from amoeba_bullet.cli import main
site = Path(sys.argv[1]).resolve()
out = {"package": str(Path(amoeba_bullet.__file__).resolve()), "urdf": str(URDF_PATH),
       "urdf_exists": URDF_PATH.is_file(), "presets": preset_names(),
       "compiled": getattr(amoeba_bullet.scanner._raycast, "__file__", None),
       "configs": main(["configs", "--json"]),
       "run": main(["run", "--scene", "narrow-passage", "--engine", "planar",
                    "--max-decisions", "3", "--out", sys.argv[2]])}
print("RESULT " + json.dumps(out))
"""


def _source_copy(dest: Path) -> Path:
    """The checkout's tracked files (as a clone has them) copied to ``dest``: the build
    writes its build/ and egg-info folders there, not into the checkout."""
    import shutil

    listed = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True,
                            check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        if (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)
    return dest


def test_wheel_carries_its_data_and_runs_outside_the_tree(tmp_path):
    wheels = tmp_path / "wheels"
    source = _source_copy(tmp_path / "source")
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
                            "-w", str(wheels), str(source)], capture_output=True, text=True,
                           timeout=600)
    assert build.returncode == 0, build.stderr
    (wheel,) = wheels.glob("amoeba_bullet-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "amoeba_bullet/_data/urdf/amoeba_i.urdf" in names
    for preset in ("narrow-passage", "building-s7", "building-small"):
        assert f"amoeba_bullet/_data/assets/scenes/{preset}/{preset}.yaml" in names
    assert "amoeba_bullet/_data/assets/scenes/narrow-passage/rocks.obj" in names
    assert any(n.endswith("licenses/LICENSE") for n in names)
    # a checkout whose C module was built has a compiler: the wheel must carry the module
    # (without one, test_scanner's check of the module fails instead)
    compiled = amoeba_bullet.scanner._raycast is not None
    assert not compiled or any(
        n.startswith("amoeba_bullet/_raycast.") and n.endswith((".so", ".pyd")) for n in names
    ), "the scanner's C steps were not built into the wheel"
    assert not compiled or any(
        n.startswith("planner/_astar.") and n.endswith((".so", ".pyd")) for n in names
    ), "the route search's C steps were not built into the wheel"
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    env = dict(os.environ, PYTHONPATH=str(site), MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, "-c", CHECK, str(site), str(tmp_path / "out")],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    line = next(x for x in run.stdout.splitlines() if x.startswith("RESULT "))
    out = json.loads(line[len("RESULT "):])
    assert out["package"].startswith(str(site.resolve())), out["package"]
    assert out["urdf"].startswith(str(site.resolve())) and out["urdf_exists"]
    assert {"narrow-passage", "building-s7", "building-small"} <= set(out["presets"])
    assert not compiled or out["compiled"].startswith(str(site.resolve()))
    assert out["configs"] == 0 and out["run"] == 0
    assert json.loads((tmp_path / "out" / "result.json").read_text())["decisions"] == 3
