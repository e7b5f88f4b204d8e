"""Running CalculiX: the ``ccx`` version (:func:`ccx_version`), a run of an input
deck (:func:`run_ccx`) and the reader of its ``.dat`` file (:func:`parse_dat`:
buckling factors, eigenvalues in rad^2/s^2, frequencies in Hz and the probe-node
displacements, in).  Used by the panel (:mod:`engine.fem.calculix_plate`) and the wing
(:mod:`engine.fem.calculix_wing`) models; times in seconds.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np


# ----------------------------------------------------------------------------- runner
def ccx_version(exe: str = "ccx") -> str:
    """The CalculiX version string (e.g. '2.20'), or '' when ccx is not available."""
    if shutil.which(exe) is None:
        return ""
    try:
        out = subprocess.run([exe, "-v"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return ""
    m = re.search(r"Version\s+(\S+)", out)
    return m.group(1) if m else out.strip()


def parse_dat(text: str) -> dict:
    """Eigenvalues from a CalculiX .dat file.

    Returns {"buckling_factors": [...]} and/or {"eigenvalues": [...] (rad^2/s^2),
    "frequencies_hz": [...]}, plus "probe_u": list of (n_probe, 3) arrays, one per mode.
    """
    res: dict = {}
    lines = text.splitlines()
    i = 0
    probe_blocks = []
    while i < len(lines):
        s = lines[i]
        if "B U C K L I N G" in s:
            vals = []
            i += 1
            while i < len(lines):
                t = lines[i].split()
                if len(t) == 2 and t[0].isdigit():
                    vals.append(float(t[1].replace("D", "E")))
                elif vals and not lines[i].strip():
                    break
                i += 1
            res["buckling_factors"] = vals
            continue
        if "E I G E N V A L U E   O U T P U T" in s:
            ev, fr = [], []
            i += 1
            while i < len(lines):
                t = lines[i].split()
                if len(t) >= 4 and t[0].isdigit():
                    ev.append(float(t[1]))
                    fr.append(float(t[3]))
                elif ev and not lines[i].strip():
                    break
                i += 1
            res["eigenvalues"] = ev
            res["frequencies_hz"] = fr
            continue
        if s.strip().startswith("displacements (vx,vy,vz)"):
            blk = []
            i += 1
            while i < len(lines):
                t = lines[i].split()
                if len(t) == 4 and t[0].isdigit():
                    blk.append([float(v) for v in t[1:]])
                elif blk and not lines[i].strip():
                    break
                elif t and not t[0].isdigit() and blk:
                    break
                i += 1
            probe_blocks.append(np.asarray(blk))
            continue
        i += 1
    res["probe_u"] = probe_blocks
    return res


def run_ccx(inp_path, threads: int = 2, timeout: float = 1800.0, exe: str = "ccx") -> dict:
    """Run ``ccx -i job`` in the input's directory; return the parsed eigen results.

    Keys: buckling_factors or eigenvalues + frequencies_hz, out_of_plane (per mode:
    fraction of w^2 in the probe displacements; 1 = pure bending mode), time_s,
    ccx_version, stdout_tail.  Raises RuntimeError when ccx fails.
    """
    inp = Path(inp_path)
    if shutil.which(exe) is None:
        raise RuntimeError("CalculiX (ccx) is not on PATH")
    job = inp.with_suffix("").name
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), CCX_NPROC_EQUATION_SOLVER=str(threads))
    t0 = time.perf_counter()
    proc = subprocess.run([exe, "-i", job], cwd=inp.parent, env=env, capture_output=True,
                          text=True, timeout=timeout)
    dt = time.perf_counter() - t0
    out = proc.stdout + proc.stderr
    dat = inp.with_suffix(".dat")
    if proc.returncode != 0 or "*ERROR" in out or not dat.exists():
        raise RuntimeError(f"ccx failed (rc {proc.returncode}) for {inp}:\n{out[-3000:]}")
    res = parse_dat(dat.read_text(errors="replace"))
    if not res.get("buckling_factors") and not res.get("frequencies_hz"):
        raise RuntimeError(f"no eigenvalues in {dat}:\n{out[-3000:]}")
    blocks = res.pop("probe_u")
    nb = len(res.get("buckling_factors") or ())
    if nb and len(blocks) == nb + 1:
        blocks = blocks[1:]                                  # *BUCKLE prints the static pre-buckling state first
    oop = []
    for blk in blocks:
        tot = float((blk ** 2).sum()) if blk.size else 0.0
        oop.append(float((blk[:, 2] ** 2).sum() / tot) if tot > 0 else float("nan"))
    res["out_of_plane"] = oop
    res["time_s"] = dt
    res["ccx_version"] = ccx_version(exe)
    res["stdout_tail"] = out[-1500:]
    return res
