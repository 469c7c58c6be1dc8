"""Draw a gait's outputs over the phase: JSON on stdin, PNG on stdout (called by `mtc gait plot`).

Input: {"title": str, "s": [phase...], "outputs": [{"name": str, "right": [y...], "left": [y...]}]}.
The curves are evaluated by the Rust runtime; this only draws them (matplotlib, Agg backend).
"""
import io
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    d = json.load(sys.stdin)
    outs = d["outputs"]
    n = len(outs)
    cols = 3 if n > 4 else max(1, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.6 * rows), squeeze=False)
    for k, o in enumerate(outs):
        ax = axes[k // cols][k % cols]
        ax.plot(d["s"], o["right"], label="right stance", color="tab:blue")
        ax.plot(d["s"], o["left"], label="left stance", color="tab:orange", linestyle="--")
        ax.set_title(o["name"], fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=7)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    for k in range(n):
        if k + cols >= n:
            axes[k // cols][k % cols].set_xlabel("phase s", fontsize=8)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(d.get("title", ""), fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    sys.stdout.buffer.write(buf.getvalue())


if __name__ == "__main__":
    main()
