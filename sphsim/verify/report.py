"""What every verification case reports in: rows (case, quantity, SPH value, exact value,
relative error, wall seconds), the series a case records step by step, and the table and CSV
`sphsim verify` prints and writes."""
import numpy as np


def row(case, quantity, sph, exact, wall):
    error = abs(sph - exact) / abs(exact) if exact != 0 else abs(sph)
    return dict(case=case, quantity=quantity, sph=float(sph), exact=float(exact), error=float(error),
                wall_s=float(wall))


def record(sim, measure):
    """Advance to t_end, returning times and measure(state) after every step (and at t = 0)."""
    times, values = [sim.time], [measure(sim.state)]
    while not sim.finished:
        sim.advance()
        times.append(sim.time)
        values.append(measure(sim.state))
    return np.array(times), np.array(values)


def format_table(rows):
    head = f"{'case':<34} {'quantity':<24} {'SPH':>11} {'exact':>11} {'error':>9} {'wall s':>7}"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['case']:<34} {r['quantity']:<24} {r['sph']:>11.5g} {r['exact']:>11.5g} "
                     f"{r['error']:>9.2e} {r['wall_s']:>7.2f}")
    return "\n".join(lines)


def write_table(rows, path):
    """The rows as CSV at `path`; returns the path."""
    import csv

    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path
