"""Format a diagnosis report (the JSON object) as readable text; the SERGIO modes' reports
use its finding lines too (sergio/diagnose/report.py)."""

from __future__ import annotations

import math
from typing import Any

import yaml


def value_text(value: Any) -> str:
    """A parameter value as the reports print it."""
    if isinstance(value, float):
        return f"{value:.5g}"
    if isinstance(value, list):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    return str(value)


def parameters_text(params: dict[str, Any], errors: dict[str, float] | None = None) -> str:
    """``name = value`` pairs, with ``+- standard error`` where known."""
    errors = errors or {}
    out = []
    for name, value in params.items():
        error = errors.get(name)
        if isinstance(error, float) and math.isfinite(error) and error > 0.0:
            out.append(f"{name} = {value_text(value)} +- {error:.2g}")
        else:
            out.append(f"{name} = {value_text(value)}")
    return ", ".join(out)


def finding_lines(i: int, finding: dict[str, Any], label: str | None = None) -> list[str]:
    """The lines of one finding: parameters, rms and gains, evidence, what it cannot be told
    from, alternatives. ``label`` (a joint, a wheel) goes in brackets before the cause."""
    evidence = finding["evidence"]
    where = f"[{label}] " if label is not None else ""
    lines = [f"  {i}. {where}{finding['cause']}: "
             f"{parameters_text(finding['parameters'], finding.get('uncertainty'))}"]
    if finding.get("rms_after") is not None:
        hold = evidence.get("holdout_gain")
        hold_text = f", held-out gain {100.0 * hold:.1f} %" if hold is not None else ""
        lines.append(f"     rms {finding['rms_after']:.4g}, gain {100.0 * finding['gain']:.1f} %"
                     f"{hold_text}, p = {evidence['p_value']:.2g}")
    else:
        lines.append(f"     p = {evidence['p_value']:.2g} (a detector, not an effort term)")
    lines.append(f"     evidence: {evidence['signature']}")
    if evidence.get("contains"):
        lines.append(f"     contains: {', '.join(evidence['contains'])} (its change both ways, "
                     f"and the Coulomb levels' difference, which an offset would make alike)")
    for name, text in evidence.get("separability", {}).items():
        lines.append(f"     {text}")
    if evidence.get("mass_or_amplitude"):
        lines.append(f"     mass or gravity amplitude: {evidence['mass_or_amplitude']['verdict']}")
    if evidence.get("offset_split"):
        lines.append(f"     offset or per-direction friction: {evidence['offset_split']['verdict']}")
    others = [(n, g) for n, g in evidence.get("alternatives", {}).items() if n != finding["cause"]]
    if others:
        lines.append("     alternatives at this step: "
                     + ", ".join(f"{n} {100.0 * g:.1f} %" for n, g in others[:3]))
    if evidence.get("replaces"):
        lines.append(f"     replaces {evidence['replaces']}, found first but not needed next to the others")
    if evidence.get("absorbed_by"):
        lines.append(f"     later absorbed by {evidence['absorbed_by']} (parameters as of this step)")
    return lines


def _conditioning_text(data: dict[str, Any]) -> str:
    parts = []
    for c in data.get("conditioning", []):
        if c.get("cutoff_hz") is None:
            continue
        parts.append(f"{c['rate_hz']:.4g} Hz low-passed at {c['cutoff_hz']:.3g} Hz (position and "
                     f"effort alike), every {c['decimation']}th sample kept")
    hold = data.get("hold_s") or 0.0
    held = (f"; the effort is a held command: compared {hold * 1e3:.3g} ms (half a sample) after "
            "it is logged (--effort measured: a sampled measurement)") if hold else ""
    if not parts:
        return f"states by Savitzky-Golay windows {data.get('savgol_windows')}{held}"
    return "; ".join(sorted(set(parts))) + held


def format_report(report: dict[str, Any]) -> str:
    """Render the report for a terminal: nominal fit, findings, extended model, validation."""
    data, nominal, validation = report["data"], report["nominal"], report["validation"]
    lines = [
        f"diagnose axis: {data['name']}: {data['samples']} samples in {data['segments']} segment(s); "
        f"fitted on {data['fit_samples']}, {data['holdout_samples']} held out",
        f"conditioning: {_conditioning_text(data)}",
        f"nominal model: rms residual {nominal['rms']:.4g} "
        f"({100.0 * nominal['relative_error']:.1f} % of the rms effort; the effort noise in the "
        f"band is {data['noise_rms']:.3g})",
        "",
    ]
    findings = report["findings"]
    if not findings:
        lines.append("findings: none (no candidate cause improves the model significantly)")
    else:
        lines.append("findings (in the order found; +- one standard error):")
    for i, finding in enumerate(findings, start=1):
        lines += finding_lines(i, finding)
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
            f"of the noise ({data['noise_rms']:.3g} rms); no candidate cause explains the rest")
    else:
        lines.append("unexplained: no: what remains looks like noise "
                     f"({data['noise_rms']:.3g} rms)")
    return "\n".join(lines) + "\n"
