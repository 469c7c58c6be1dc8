"""Plot for `mtc footplace --plot OUT.png`: y_des over the step, lut against direct.

Reads JSON on stdin: {"terrain", "time_left": [...], "curves": [{"label", "lut": [...],
"direct": [...]}]} (m), writes the PNG atomically (temporary file, then rename).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m mtc_codegen.plot_footplace OUT.png < data.json", file=sys.stderr)
        return 2
    out = argv[0]
    d = json.load(sys.stdin)
    t = d["time_left"]
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for c in d["curves"]:
        (line,) = a.plot(t, c["direct"], label=c["label"] + " direct")
        a.plot(t, c["lut"], "--", color=line.get_color(), label=c["label"] + " lut")
        b.plot(t, [1e3 * (x - y) for x, y in zip(c["lut"], c["direct"])], color=line.get_color())
    a.set_ylabel("y_des (m)")
    a.set_title("lateral foot placement, terrain %s (right stance)" % d["terrain"])
    a.legend(fontsize=7)
    b.set_ylabel("lut - direct (mm)")
    b.set_xlabel("time left in the step (s)")
    b.axhline(2.0, color="r", lw=0.5)
    b.axhline(-2.0, color="r", lw=0.5)
    a.invert_xaxis()
    fig.tight_layout()
    tmp = "%s.tmp%d.png" % (out, os.getpid())
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    print("wrote %s" % out, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
