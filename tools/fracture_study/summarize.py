#!/usr/bin/env python3
"""summarize.py RUN_DIR...: one line per run of what docs/fracture.md tabulates (from RUN/out/result.json)."""
import json
import sys

for run in sys.argv[1:]:
    r = json.load(open(run + "/out/result.json"))
    m, cf = r["morphology"], r["crack_front"]
    print(f'{run.rstrip("/").split("/")[-1]}: nodes {r["nodes"]} steps {r["steps"]} broken {r["broken_facets"]} '
          f'area {r["crack_area"] * 1e12:.0f} um2 class {m["class"]} fragments {m["fragments"]["count"]} '
          f'debris {m["debris"]["volume"] * 1e18:.1f} um3 chip {m["chip"]["exists"]} depth {m["max_depth"] * 1e6:.1f} um '
          f'sheet {m["sheet_dimension"]:.2f} front {cf["max_speed"]:.0f} m/s nucleations {cf["nucleations"]} '
          f'crushed {m["crushed_zone"]["volume"] * 1e18:.1f} um3 to {m["crushed_zone"]["depth"] * 1e6:.1f} um '
          f'coarse_share {r["resolution"]["coarse_crack_share"]:.3f} F/F_Hertz {r["peak_force"] / r["hertz_peak_force"]:.3f} '
          f'wall {r["wall_time"]:.0f} s fracture {r["stage_seconds"]["fracture"]:.0f} s')
