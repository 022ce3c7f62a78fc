"""The seed paper's Figure 7 from the Python API: the C7-T1 moment for Δv = 10, 15, 20, 25
and 30 km/h, the default model's scenario otherwise (as `whiplash figures` draws it in
fig07_delta_v.svg, runtime/src/present/figures.rs).

    python python/examples/figure7.py [OUT.png]

Prints each run's C7-T1 moment peaks; with matplotlib installed it also draws the figure
(to OUT.png, default fig07_delta_v.png).
"""

import sys

import whiplash

DELTA_V_KMH = [10, 15, 20, 25, 30]
CHANNEL = "moment_c7_t1"  # the lower-neck pivot of the four-segment model, N*m, + flexion


def main() -> None:
    runs = {kmh: whiplash.simulate(delta_v=f"{kmh} km/h") for kmh in DELTA_V_KMH}
    for kmh, run in runs.items():
        peak = run.summary["channels"][CHANNEL]
        print(
            f"Δv = {kmh:2d} km/h: {CHANNEL} max {peak['max']:8.3f} N*m at {peak['t_max'] * 1e3:5.1f} ms, "
            f"min {peak['min']:8.3f} N*m at {peak['t_min'] * 1e3:5.1f} ms"
        )
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure drawn (pip install matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(8, 5))
    for kmh, run in runs.items():
        ax.plot(run.t * 1e3, run.channels[CHANNEL], label=f"Δv = {kmh} km/h")
    ax.set_title("Figure 7: effect of Δv on the C7-T1 moment")
    ax.set_xlabel("t (ms)")
    ax.set_ylabel(f"C7-T1 moment ({run.units[CHANNEL]}), + flexion")
    ax.axhline(0, color="grey", linewidth=0.5)
    ax.legend(loc="lower right")
    out = sys.argv[1] if len(sys.argv) > 1 else "fig07_delta_v.png"
    fig.savefig(out, dpi=150, bbox_inches="tight")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
