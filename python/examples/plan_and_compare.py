# %% [markdown]
# # Plan a scene, plot it, compare two methods
#
# A notebook in cells (`# %%`, as Jupyter, VS Code and Spyder read them); run it whole with
# `python examples/plan_and_compare.py [OUT_DIR]`. It needs `pip install ./python matplotlib`.

# %%
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; drop this line in a notebook
import matplotlib.pyplot as plt
from matplotlib.patches import Circle, Wedge

import uavplan

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out_dir.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# The paper's first scene: two sectors and four circles that cover the whole arrival circle.

# %%
sc = uavplan.Scenario.preset("static-1")
print(sc.name, "-", sc.description)

# %% [markdown]
# Plan it with the paper's method (Through-out) and with Cross Gaps, which never enters a
# threat, and check both with the independent checker.

# %%
results = {m: uavplan.plan(sc, method=m) for m in ("through-out", "cross-gaps")}
print(f"{'method':<12} {'reached':>7} {'L km':>8} {'E km':>7} {'cost':>8} {'flight s':>9} {'verified':>8}")
for method, res in results.items():
    m = res.metrics
    ok = uavplan.verify(sc, res).ok
    print(
        f"{method:<12} {str(res.reached_goal):>7} {m['length_km']:8.2f} {m['exposure_km']:7.3f} "
        f"{m['cost']:8.2f} {m['flight_time_s']:9.0f} {str(ok):>8}"
    )
    if not res.reached_goal:
        print(f"  {method}: {res.reason}")

# %% [markdown]
# Plot the threats from the scenario's own description and both flown paths from their
# samples (NumPy arrays).

# %%
scene = sc.to_dict()
fig, (ax, ax_speed) = plt.subplots(1, 2, figsize=(12, 5.5))
for t in scene["threats"]:
    (x, y), r = t["center_km"], t["radius_km"]
    if t["kind"] == "circle":
        ax.add_patch(Circle((x, y), r, color="tab:red", alpha=0.25))
    elif t["kind"] == "sector":
        a, s = t["axis_deg"], t["span_deg"]
        ax.add_patch(Wedge((x, y), r, a - s / 2, a + s / 2, color="tab:orange", alpha=0.3))
goal = scene["goal"]
ax.add_patch(Circle(goal["center_km"], goal["radius_km"], fill=False, ls="--", color="k", label="arrival circle"))
for method, res in results.items():
    s = res.samples
    ax.plot(s["x_km"], s["y_km"], label=f"{method} ({res.metrics['length_km']:.1f} km)")
    ax_speed.plot(s["t_s"], s["speed_kmh"], label=method)
ax.set_aspect("equal")
ax.set_xlim(scene["area"]["min_km"][0] - 5, scene["area"]["max_km"][0] + 15)
ax.set_ylim(scene["area"]["min_km"][1] - 5, scene["area"]["max_km"][1] + 15)
ax.set_xlabel("east, km")
ax.set_ylabel("north, km")
ax.set_title(sc.name)
ax.legend(loc="upper left")
ax_speed.set_xlabel("time, s")
ax_speed.set_ylabel("airspeed, km/h")
ax_speed.legend()
fig.tight_layout()
figure = out_dir / "plan_and_compare.png"
fig.savefig(figure, dpi=100)
print("plot:", figure)

# %% [markdown]
# The straight line from start to the arrival circle's rim, for scale.

# %%
start = scene["start"]["position_km"]
direct = math.dist(start, goal["center_km"]) - goal["radius_km"]
print(f"straight line to the rim: {direct:.2f} km")
