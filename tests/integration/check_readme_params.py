#!/usr/bin/python3
"""Checks every plugin's and source's README parameter table against the parameters it declares.

    check_readme_params.py BIN SRC

A README table (| parameter | default | unit | meaning |) must list each declared parameter once, with the
declared default and unit (fusion_host --describe NAME), and nothing that is not declared. A default changed in
its options struct then fails here until the README says so too.
"""
import glob
import os
import re
import subprocess
import sys

LINE = re.compile(r"^  (\w+) \(([^)]+)\)(?: (required)| default (\[[^\]]*\]|\"\"|[^\s,]+))(?: ([^,]+))?(?:, range .*)?(?:, one of:.*)?$")


def declared(bin_dir, name):
    out = subprocess.run([f"{bin_dir}/fusion_host", "--describe", name], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"FAIL: fusion_host --describe {name}: {out.stderr.strip()}")
    params, on = {}, False
    for line in out.stdout.splitlines():
        if line.startswith("parameters:"):
            on = True
        elif on and (m := LINE.match(line)):
            params[m.group(1)] = ("(required)" if m.group(3) else m.group(4), (m.group(5) or "").strip())
    return params


def documented(readme):
    rows, header = {}, None
    for line in open(readme, encoding="utf-8"):
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else None
        if not cells:
            header = None
            continue
        if cells[0] == "parameter":
            header = cells
        elif header and not set(cells[0]) <= set("-: "):
            row = dict(zip(header, cells))
            names = [n.strip().strip("`") for n in row["parameter"].split(",")]
            defaults = [d.strip() for d in row.get("default", "").strip("`").split(",")] if len(names) > 1 else None
            for k, n in enumerate(names):
                rows[n] = (defaults[k] if defaults and len(defaults) == len(names) else row.get("default", "").strip("`"),
                           row.get("unit", "").strip("`"))
    return rows


def same_value(a, b):
    norm = lambda v: v.replace(" ", "").strip('"')
    if norm(a) == norm(b):
        return True
    try:
        x, y = float(a), float(b)
        return abs(x - y) <= 1e-12 * max(1.0, abs(x))
    except ValueError:
        return False


def main():
    bin_dir, src = sys.argv[1], sys.argv[2]
    failures, checked = [], 0
    for readme in sorted(glob.glob(f"{src}/plugins/*/README.md") + glob.glob(f"{src}/sensors/*/README.md")):
        rows = documented(readme)
        if not rows:
            continue
        name = os.path.basename(os.path.dirname(readme))
        spec = declared(bin_dir, name)
        where = os.path.relpath(readme, src)
        for p, (default, unit) in spec.items():
            if p not in rows:
                failures.append(f"{where}: parameter '{p}' (default {default} {unit}) is not in the table")
                continue
            d, u = rows[p]
            if not same_value(d, default):
                failures.append(f"{where}: '{p}' default is {default}, the table says {d}")
            if u.replace(" ", "") != unit.replace(" ", ""):
                failures.append(f"{where}: '{p}' unit is '{unit}', the table says '{u}'")
        failures += [f"{where}: '{p}' is in the table but not declared" for p in rows if p not in spec]
        checked += 1
    for f in failures:
        print("FAIL:", f)
    if failures:
        sys.exit(1)
    print(f"ok   {checked} READMEs agree with the parameters their plugins declare")


if __name__ == "__main__":
    main()
