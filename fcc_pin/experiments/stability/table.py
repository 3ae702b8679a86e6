"""The stability report as JSON (keyed by controller and quantity) and as a text table."""

from __future__ import annotations

from typing import Any

from fcc_pin.experiments.stability.bisection import Boundary

__all__ = ["format_table", "report_json", "value_of"]


def value_of(boundary: Boundary | None, what: str) -> tuple[float | None, str]:
    """(boundary value, note) of a search: the stable end of its final bracket.

    ``None`` with a note when the boundary is not in the search range (stable up to its
    end, or unstable everywhere tried).
    """
    if boundary is None:
        return None, "not computed"
    if boundary.limited:
        if boundary.stable is not None:
            return None, f"no boundary: stable up to the range end {what} = {boundary.stable:g}"
        return None, f"unstable at every value tried, down to {what} = {boundary.unstable:g}"
    if boundary.stable is None:
        return None, "no stable value found"
    note = "" if boundary.monotone else "not monotone: first crossing from the nominal value"
    return boundary.stable, note


def _number(value: float | None, integer: bool) -> float | int | None:
    return int(value) if integer and value is not None else value


def _entry(sim: Boundary | None, pred: dict[str, dict[str, Boundary]], key: str, what: str,
           predicted: bool) -> dict[str, Any]:  # fmt: skip
    integer = key == "delay_max"  # samples
    value, note = value_of(sim, what)
    out: dict[str, Any] = {"simulated": _number(value, integer)}
    if sim is not None:
        out["simulated_bracket"] = [_number(sim.stable, integer), _number(sim.unstable, integer)]
    if note:
        out["simulated_note"] = note
    if predicted:
        for kind, name in (("frozen", "predicted"), ("periodic", "predicted_periodic")):
            if kind in pred:
                v, n = value_of(pred[kind][key], what)
                out[name] = _number(v, integer)
                if n:
                    out[f"{name}_note"] = n
    return out


def _range(lo: Boundary | None, hi: Boundary | None) -> tuple[list[float | None], str]:
    a, na = value_of(lo, "c")
    b, nb = value_of(hi, "c")
    notes = "; ".join(f"{side}: {n}" for side, n in (("lower", na), ("upper", nb)) if n)
    return [a, b], notes


def report_json(report: Any) -> dict[str, Any]:
    """The report's JSON: ``{"tdc": {...}, "fcc": {...}, "settings": {...}, ...}``."""
    sim, pred = report.simulated, report.predicted
    out: dict[str, Any] = {"robot": report.nominal["robot"], "nominal": report.nominal}
    for c in ("tdc", "fcc"):
        predicted = c == "tdc"
        entry: dict[str, Any] = {
            "L_max": _entry(sim.get(f"{c}/L_max"), pred, "L_max", "L", predicted),
            "delay_max": _entry(sim.get(f"{c}/delay_max"), pred, "delay_max", "d", predicted),
        }
        scale, note = _range(sim.get(f"{c}/mbar_min"), sim.get(f"{c}/mbar_max"))
        mb: dict[str, Any] = {"simulated": scale}
        if note:
            mb["simulated_note"] = note
        if predicted:
            for kind, name in (("frozen", "predicted"), ("periodic", "predicted_periodic")):
                if kind in pred:
                    rng, n = _range(pred[kind]["mbar_min"], pred[kind]["mbar_max"])
                    mb[name] = rng
                    if n:
                        mb[f"{name}_note"] = n
            entry["radius"] = dict(report.radius)
        entry["mbar_scale"] = mb
        out[c] = entry
    eta: dict[str, Any] = {}
    notes: dict[str, str] = {}
    for key, boundary in sim.items():
        if key.startswith("fcc/eta_max/"):
            span = key.rsplit("/", 1)[1]
            eta[span], note = value_of(boundary, "η")
            if note:
                notes[span] = note
    out["fcc"]["eta_max"] = eta
    if notes:
        out["fcc"]["eta_max_notes"] = notes
    out["settings"] = report.settings
    out["searches"] = {k: b.to_json() for k, b in sim.items()}
    out["predicted_searches"] = {
        kind: {k: b.to_json() for k, b in found.items()} for kind, found in pred.items()
    }
    out["wall_time"] = report.wall_time
    if report.region is not None:
        out["region"] = report.region.to_json()
    return out


def _fmt(value: float | None, scale: float = 1.0, spec: str = ".3g") -> str:
    return "—" if value is None else format(value * scale, spec)


def _missing(boundary: Boundary | None, scale: float = 1.0) -> str:
    """Cell text of a boundary outside the search range."""
    if boundary is not None and boundary.limited and boundary.stable is not None:
        return f"none: stable to {_fmt(boundary.stable, scale)}"
    if boundary is not None and boundary.unstable is not None:
        return f"none: unstable to {_fmt(boundary.unstable, scale)}"
    return "—"


def _cell(boundary: Boundary | None, scale: float = 1.0, integer: bool = False) -> str:
    value, note = value_of(boundary, "x")
    if value is None:
        return _missing(boundary, scale)
    text = f"{int(value)}" if integer else _fmt(value, scale)
    if boundary is not None and boundary.unstable is not None and not integer:
        text += f" (unstable {_fmt(boundary.unstable, scale)})"
    return text + (" *" if note else "")


def _scale_cell(lo: Boundary | None, hi: Boundary | None) -> str:
    def side(b: Boundary | None, low: bool) -> str:
        value, _ = value_of(b, "c")
        if value is not None:
            return _fmt(value)
        if b is not None and b.limited and b.stable is not None:
            return f"< {_fmt(b.stable)}" if low else f"> {_fmt(b.stable)}"
        if b is not None and b.unstable is not None:
            return "none stable"
        return "—"

    return f"[{side(lo, True)}, {side(hi, False)}]"


def format_table(report: Any) -> str:
    """A readable table: simulated beside predicted, per controller and quantity."""
    n, sim, pred = report.nominal, report.simulated, report.predicted
    mbar = ", ".join(f"{v:.4g}" for v in n["mbar"])
    lines = [
        f"stability of {n['robot']}: L = {n['period'] * 1e3:g} ms, h = {n['step'] * 1e3:g} ms "
        f"({report.settings.get('substeps', '')}), M̄ = [{mbar}] kg·m², k1 = {n['k1']}, "
        f"k2 = {n['k2']}, FCC η = {n['eta']} 1/s², s_max = {n['s_max']} rad/s",
        f"runs of {report.settings['duration']:g} s (metrics: last half), bracket "
        f"tolerance {report.settings['rtol'] * 100:g} %; "
        f"{report.settings['runs']} runs in {report.wall_time:.0f} s",
        f"criterion: {report.settings['criterion']}",
        "",
        f"{'quantity':<28}{'simulated':<30}{'predicted (frozen)':<22}{'predicted (periodic)':<22}",
    ]
    rows = [("L_max (ms)", "L_max", 1e3, False), ("delay_max (samples)", "delay_max", 1.0, True)]
    for c in ("tdc", "fcc"):
        for label, key, scale, integer in rows:
            cells = [_cell(sim.get(f"{c}/{key}"), scale, integer)]
            for kind in ("frozen", "periodic"):
                found = pred.get(kind) if c == "tdc" else None
                cells.append(_cell(found[key], scale, integer) if found else "")
            lines.append(f"{c.upper() + ' ' + label:<28}{cells[0]:<30}{cells[1]:<22}{cells[2]:<22}")
        cells = [_scale_cell(sim.get(f"{c}/mbar_min"), sim.get(f"{c}/mbar_max"))]
        for kind in ("frozen", "periodic"):
            found = pred.get(kind) if c == "tdc" else None
            cells.append(_scale_cell(found["mbar_min"], found["mbar_max"]) if found else "")
        lines.append(f"{c.upper() + ' M̄ scale c':<28}{cells[0]:<30}{cells[1]:<22}{cells[2]:<22}")
    for key, boundary in sim.items():
        if key.startswith("fcc/eta_max/"):
            label = f"FCC η_max, s_max = {key.rsplit('/', 1)[1]}"
            lines.append(f"{label:<28}{_cell(boundary):<30}")
    rho = report.radius
    if rho:
        lines.append("")
        lines.append(
            f"TDC at the nominal point: frozen max ρ = {_fmt(rho.get('frozen'), spec='.6f')}, "
            f"periodic ρ = {_fmt(rho.get('periodic'), spec='.6f')} (stable < 1)"
        )
    if any(not b.monotone for b in sim.values()):
        lines.append("* not monotone: the first crossing from the nominal value is reported")
    for key, b in sim.items():
        if b.stable is None and b.unstable is not None:
            lines.append(f"{key}: unstable at every value tried (nominal included)")
        elif b.limited:
            lines.append(f"{key}: no boundary within the search range (stable to {b.stable:g})")
    return "\n".join(lines)
