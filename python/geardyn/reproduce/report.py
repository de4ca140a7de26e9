"""report.md and a self-contained report.html (figures embedded)."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from ..atomic import write_text
from .claims import NOT, PARTLY, REASON, REPRODUCED, Verdict, sensitivity_summary
from .studies import STUDIES


def _counts(verdicts: list[Verdict]) -> str:
    n = {k: sum(v.verdict == k for v in verdicts) for k in (REPRODUCED, PARTLY, NOT)}
    return f"{n[REPRODUCED]} reproduced, {n[PARTLY]} partly, {n[NOT]} not reproduced (of {len(verdicts)} claims)"


def sensitivity_lines(sens: dict) -> list[str]:
    rows = sens["rows"]
    out = ["| eps | k_d/k_s | onset of chaos e_r (m) | chaotic fraction of the sweep |", "|---|---|---|---|"]
    for r in rows:
        onset = "none" if r["onset_er"] is None else f"{r['onset_er']:.3g}"
        out.append(f"| {r['eps']:g} | {r['kd_ks']:g} | {onset} | {r['chaotic_fraction']:.2f} |")
    out += ["", sensitivity_summary(sens)]
    return out


def write_markdown(out: Path, verdicts: list[Verdict], figures: dict, sens: dict, header: str) -> Path:
    lines = ["# geardyn reproduction of Zhou et al. (2015)", "", header, "", f"**Summary:** {_counts(verdicts)}.", "",
             "Verdicts: *reproduced* when at least 70 % of the values in the paper's range (or the paper's trend) agree, "
             "*partly* from 30 %, otherwise *not reproduced*. " + REASON, ""]
    for st in STUDIES:
        lines += [f"## {st.fig.replace('fig', 'Fig. ')}: {st.title}", "", f"![{st.fig}]({figures[st.fig].name})", ""]
        mine = [v for v in verdicts if st.fig in v.fig.split("+")]
        for v in mine:
            lines += [f"- **Claim {v.claim_id}** ({v.fig}): {v.claim}", f"  - geardyn: {v.evidence}",
                      f"  - **verdict: {v.verdict}**"]
        lines.append("")
    lines += ["## Sensitivity: the onset of chaos in the Fig. 5 sweep", "", f"![sensitivity]({figures['sensitivity'].name})",
              ""] + sensitivity_lines(sens) + [""]
    lines += ["## All verdicts", "", "| claim | figure | verdict |", "|---|---|---|"]
    lines += [f"| {v.claim_id} | {v.fig} | {v.verdict} |" for v in verdicts]
    path = out / "report.md"
    write_text(path, "\n".join(lines) + "\n")
    return path


def write_html(out: Path, verdicts: list[Verdict], figures: dict, sens: dict, header: str) -> Path:
    def img(p: Path) -> str:
        data = base64.b64encode(p.read_bytes()).decode()
        return f'<img src="data:image/png;base64,{data}" style="max-width:100%">'

    color = {REPRODUCED: "#1a7f37", PARTLY: "#9a6700", NOT: "#cf222e"}
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>geardyn reproduction of Zhou et al. (2015)</title>",
             "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
             "td,th{border:1px solid #ccc;padding:4px 8px}table{border-collapse:collapse}.v{font-weight:bold}</style>",
             "</head><body>", "<h1>geardyn reproduction of Zhou et al. (2015)</h1>", f"<p>{html.escape(header)}</p>",
             f"<p><b>Summary:</b> {html.escape(_counts(verdicts))}.</p>",
             "<p>Verdicts: <i>reproduced</i> when at least 70 % of the values in the paper's range (or the paper's trend) "
             f"agree, <i>partly</i> from 30 %, otherwise <i>not reproduced</i>. {html.escape(REASON)}</p>"]
    for st in STUDIES:
        parts.append(f"<h2>{html.escape(st.fig.replace('fig', 'Fig. '))}: {html.escape(st.title)}</h2>")
        parts.append(img(figures[st.fig]))
        parts.append("<ul>")
        for v in (v for v in verdicts if st.fig in v.fig.split("+")):
            parts.append(f"<li><b>Claim {v.claim_id}</b>: {html.escape(v.claim)}<br>geardyn: {html.escape(v.evidence)}<br>"
                         f"<span class='v' style='color:{color[v.verdict]}'>verdict: {v.verdict}</span></li>")
        parts.append("</ul>")
    parts.append("<h2>Sensitivity: the onset of chaos in the Fig. 5 sweep</h2>")
    parts.append(img(figures["sensitivity"]))
    rows = sens["rows"]
    parts.append("<table><tr><th>eps</th><th>k_d/k_s</th><th>onset of chaos e_r (m)</th><th>chaotic fraction</th></tr>")
    for r in rows:
        onset = "none" if r["onset_er"] is None else f"{r['onset_er']:.3g}"
        parts.append(f"<tr><td>{r['eps']:g}</td><td>{r['kd_ks']:g}</td><td>{onset}</td><td>{r['chaotic_fraction']:.2f}</td></tr>")
    parts.append("</table>")
    tail = sensitivity_lines(sens)[len(rows) + 2:]
    parts += [f"<p>{html.escape(t)}</p>" for t in tail if t]
    parts.append("<h2>All verdicts</h2><table><tr><th>claim</th><th>figure</th><th>verdict</th></tr>")
    parts += [f"<tr><td>{v.claim_id}</td><td>{v.fig}</td><td style='color:{color[v.verdict]}'>{v.verdict}</td></tr>" for v in verdicts]
    parts.append("</table></body></html>")
    path = out / "report.html"
    write_text(path, "\n".join(parts))
    return path
