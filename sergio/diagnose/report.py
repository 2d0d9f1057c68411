"""Format a SERGIO-mode report (``diagnose torso`` / ``diagnose base``) as readable text."""

from __future__ import annotations

import math
from typing import Any

import yaml

from validate.report import finding_lines


def format_sergio_report(report: dict[str, Any]) -> str:
    """Render a torso or base report for a terminal."""
    mode, data, nominal = report["mode"], report["data"], report["nominal"]
    where = "joint" if mode == "torso" else "channel"
    lines = [f"diagnose {mode}: {data['name']}: {data['samples']} rows every "
             f"{1e3 * data['period']:.3g} ms; nominal model: {nominal['model']}"]
    unit = "Nm"
    lines.append(f"nominal model: rms residual {nominal['rms']:.4g} {unit} "
                 f"({100.0 * nominal['relative_error']:.1f} % of the rms effort)")
    for name, part in nominal.get("joints", nominal.get("channels", {})).items():
        lines.append(f"  {name}: rms {part['rms']:.4g} ({100.0 * part['relative_error']:.1f} %)")
    lines.append("")
    findings = report["findings"]
    if findings:
        lines.append("findings (in the order found):")
        for i, finding in enumerate(findings, start=1):
            lines += finding_lines(i, finding, finding.get(where, "-"))
    else:
        lines.append("findings: none (no candidate cause improves the model significantly)")
    lines += ["", "extended model:"]
    extended = {k: v for k, v in report["extended_model"].items() if k != "soem_physics"}
    dumped = yaml.safe_dump(extended, sort_keys=False, default_flow_style=None, width=100)
    lines += ["  " + line for line in dumped.strip().splitlines()]
    if report["extended_model"].get("soem_physics"):
        lines.append(f"  simulate it: --set 'Soem.physics={report['extended_model']['soem_physics']}'")
    validation = report["validation"]
    lines += ["", f"validation on {validation['source']}: rms nominal {validation['rms_nominal']:.4g} "
                  f"-> extended {validation['rms_extended']:.4g} (gain {100.0 * validation['gain']:.1f} %)"]
    ratios = report.get("residual_structure_ratio", {})
    shown = ", ".join(f"{k} {v:.2f}" for k, v in ratios.items() if isinstance(v, float) and math.isfinite(v))
    if report["unexplained"]:
        lines.append(f"unexplained: yes: structure remains that no candidate explains "
                     f"(residual variance over white noise: {shown})")
    else:
        lines.append(f"unexplained: no: what remains looks like white noise ({shown})")
    for key, value in report.get("not_tried", {}).items():
        if isinstance(value, str):
            lines.append(f"not tried: {key}: {value}")
    return "\n".join(lines) + "\n"
