"""Format a diagnosis report (the JSON object) as readable text."""

from __future__ import annotations

from typing import Any

import yaml


def _params(params: dict[str, float]) -> str:
    return ", ".join(f"{name} = {value:.5g}" for name, value in params.items())


def format_report(report: dict[str, Any]) -> str:
    """Render the report for a terminal: nominal fit, findings, extended model, validation."""
    data, nominal, validation = report["data"], report["nominal"], report["validation"]
    lines = [
        f"diagnose axis: {data['name']}: {data['samples']} samples in {data['segments']} segment(s); "
        f"fitted on {data['fit_samples']}, {data['holdout_samples']} held out",
        f"nominal model: rms residual {nominal['rms']:.4g} "
        f"({100.0 * nominal['relative_error']:.1f} % of the rms effort)",
        "",
    ]
    findings = report["findings"]
    if not findings:
        lines.append("findings: none (no candidate cause improves the model significantly)")
    else:
        lines.append("findings (in the order found):")
    for i, finding in enumerate(findings, start=1):
        evidence = finding["evidence"]
        lines.append(f"  {i}. {finding['cause']}: {_params(finding['parameters'])}")
        lines.append(f"     rms {finding['rms_after']:.4g}, gain {100.0 * finding['gain']:.1f} %, "
                     f"held-out gain {100.0 * evidence['holdout_gain']:.1f} %, "
                     f"p = {evidence['p_value']:.2g}")
        lines.append(f"     evidence: {evidence['signature']}")
        others = [(name, g) for name, g in evidence["alternatives"].items() if name != finding["cause"]]
        if others:
            best = ", ".join(f"{name} {100.0 * g:.1f} %" for name, g in others[:3])
            lines.append(f"     alternatives at this step: {best}")
        if evidence.get("replaces"):
            lines.append(f"     replaces {evidence['replaces']}, found first but not needed next to the others")
        if evidence.get("absorbed_by"):
            lines.append(f"     later absorbed by {evidence['absorbed_by']} (parameters as of this step)")
    lines += ["", "extended model:"]
    dumped = yaml.safe_dump(report["extended_model"], sort_keys=False, default_flow_style=False)
    lines += ["  " + line for line in dumped.strip().splitlines()] if report["extended_model"] else ["  {}"]
    lines += [
        "",
        f"validation on {validation['source']} ({validation['samples']} samples): "
        f"rms nominal {validation['rms_nominal']:.4g} -> extended {validation['rms_extended']:.4g} "
        f"(gain {100.0 * validation['gain']:.1f} %)",
    ]
    if report["unexplained"]:
        lines.append(
            f"unexplained: yes: the residual has {report['residual_structure_ratio']:.1f}x the variance "
            f"of white noise ({data['noise_rms']:.3g} rms); no candidate cause explains the rest")
    else:
        lines.append("unexplained: no: what remains looks like white noise "
                     f"({data['noise_rms']:.3g} rms)")
    return "\n".join(lines) + "\n"
