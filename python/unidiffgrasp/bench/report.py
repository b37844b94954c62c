"""Markdown and a bar chart (OpenCV, no plotting library) of a benchmark table."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

COLOURS = [(200, 120, 40), (60, 160, 230), (80, 180, 80), (60, 60, 200)]  # BGR, one per method


def markdown(table: dict, paper_gsr: dict, paper_cfr: dict, paper_row: dict, title: str) -> str:
    """GSR and CFR per category and method, the paper's beside each, plus part hit and latency."""
    cats = [c for c in next(iter(table.values())) if c != "average"] + ["average"]
    lines = [f"### {title}", "", "| method | " + " | ".join(cats) + " |", "|---|" + "---|" * len(cats)]
    for m, row in table.items():
        p = paper_row[m]
        cells = []
        for c in cats:
            r = row[c]
            gsr = "-" if np.isnan(r["gsr"]) else f"{r['gsr']:.2f}"
            cells.append(f"{gsr} / {r['cfr']:.2f} ({paper_gsr[p].get(c, float('nan')):.2f} / "
                         f"{paper_cfr[p].get(c, float('nan')):.2f})")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    lines += ["", "Cells: GSR / CFR measured (the paper's in brackets, rows " +
              ", ".join(f"{m} = {p}" for m, p in paper_row.items()) + ").", "",
              "| method | part hit | samples on Pt | median s |", "|---|---|---|---|"]
    for m, row in table.items():
        a = row["average"]
        lines.append(f"| {m} | {a['part_hit']:.2f} | {a['sample_efficiency']:.2f} | {a['median_s']:.2f} |")
    return "\n".join(lines) + "\n"


def bar_chart(table: dict, paper_gsr: dict, paper_row: dict, title: str) -> np.ndarray:
    """GSR per category, one bar per method, the paper's value as a black tick on each bar."""
    cats = [c for c in next(iter(table.values())) if c != "average"] + ["average"]
    methods = list(table)
    W, H, left, bottom, top = 140 * len(cats) + 120, 480, 70, 70, 60
    img = np.full((H, W, 3), 255, np.uint8)
    plot_h = H - bottom - top
    for k in range(6):  # grid every 0.2
        y = H - bottom - int(plot_h * k / 5)
        cv2.line(img, (left, y), (W - 20, y), (225, 225, 225), 1)
        cv2.putText(img, f"{k / 5:.1f}", (left - 45, y + 5), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (80, 80, 80), 1, cv2.LINE_AA)
    group = (W - left - 20) / len(cats)
    bar = group * 0.8 / len(methods)
    for i, c in enumerate(cats):
        x0 = left + i * group + group * 0.1
        for j, m in enumerate(methods):
            v = table[m][c]["gsr"]
            v = 0.0 if np.isnan(v) else v
            xa, xb = int(x0 + j * bar), int(x0 + (j + 1) * bar) - 2
            cv2.rectangle(img, (xa, H - bottom - int(plot_h * v)), (xb, H - bottom), COLOURS[j % len(COLOURS)], -1)
            paper = paper_gsr[paper_row[m]].get(c)
            if paper is not None:
                y = H - bottom - int(plot_h * paper)
                cv2.line(img, (xa, y), (xb, y), (0, 0, 0), 2)
        cv2.putText(img, c, (int(x0), H - bottom + 25), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (40, 40, 40), 1, cv2.LINE_AA)
    cv2.putText(img, title, (left, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (0, 0, 0), 2, cv2.LINE_AA)
    for j, m in enumerate(methods):
        x = left + 10 + j * 200
        cv2.rectangle(img, (x, H - 28), (x + 18, H - 12), COLOURS[j % len(COLOURS)], -1)
        cv2.putText(img, m, (x + 24, H - 14), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (40, 40, 40), 1, cv2.LINE_AA)
    cv2.putText(img, "GSR (black tick: paper)", (W - 260, H - 14), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (40, 40, 40), 1,
                cv2.LINE_AA)
    return img


def write_report(out_dir: Path, name: str, table: dict, paper_gsr: dict, paper_cfr: dict, paper_row: dict,
                 title: str) -> list[Path]:
    """OUT/<name>.md and OUT/<name>.png; their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    md, png = out_dir / f"{name}.md", out_dir / f"{name}.png"
    md.write_text(markdown(table, paper_gsr, paper_cfr, paper_row, title))
    cv2.imwrite(str(png), bar_chart(table, paper_gsr, paper_row, title))
    return [md, png]
