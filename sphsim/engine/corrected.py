"""The corrected gradients of `kernel.gradient: iad` as pieces of the generated loops
(sphsim.engine.scheme): the integral approach to derivatives (Garcia-Senz, Cabezon & Escartin
2012, A&A 538, A9) in the conservative IAD0 form of Rosswog (2015, MNRAS 448, 3628).

Per particle, C_i = (sum_j V_j (x_j - x_i)(x_j - x_i)^T W(r_ij, h_i))^-1 with V_j = m_j / rho_j,
from a pass over the neighbours before the force loop (gradients_source, in blocks like the
other passes, so one and two threads agree bitwise); in the force loop the terms that have a
corrected form (term_corrected) take G_i = C_i (x_j - x_i) W(r_ij, h_i) and G_j = C_j (x_j - x_i)
W(r_ij, h_j) for grad_i W(h_i) and grad_i W(h_j) (pair_pieces). sum_j V_j (f_j - f_i) G_ij is
exact for a linear f; the momentum equation's -sum_j m_j (P_i/rho_i^2 G_i + P_j/rho_j^2 G_j) keeps
each pair's forces equal and opposite. Only a scene naming it gets any of this in its module.
"""


def _indent(lines, n):
    return "\n".join(" " * n + line for line in lines)


def corrected_terms(terms):
    """Of the effects' modules, those with a form for corrected gradients (term_corrected): under
    kernel.gradient: iad they take it, the others (conductivity, gravity) keep their term."""
    return [mod for mod in terms if mod.STAGE == "pair" and hasattr(mod, "term_corrected")]


def _matrix_entries(dim):
    """The (a, b), a <= b, of a symmetric dim x dim matrix, in the order C stores them."""
    return [(a, b) for a in range(dim) for b in range(a, dim)]


def _entry(a, b):
    return f"{min(a, b)}{max(a, b)}"


def pair_pieces(pieces, dim):
    """The scheme's pair pieces with the corrected gradients of W(h_i) and W(h_j) at i,
    G_i = C_i (x_j - x_i) W(r_ij, h_i) and G_j = C_j (x_j - x_i) W(r_ij, h_j) (Garcia-Senz et al.
    2012; Rosswog 2015's IAD0), as tuples gi, gj: C_i read once per particle, C_j per pair."""
    slot = {e: n for n, e in enumerate(_matrix_entries(dim))}
    c_of = lambda a, b, who: f"C[{slot[(min(a, b), max(a, b))]}, {who}]"
    per_i = [f"ci{_entry(a, b)} = {c_of(a, b, 'i')}" for a, b in _matrix_entries(dim)]
    wi, wj = pieces["corrected_w"]
    lines = [f"wjc = {wj}"]
    for a in range(dim):
        lines.append(f"gi{a} = -(" + " + ".join(f"ci{_entry(a, b)} * dx{b}" for b in range(dim)) + f") * {wi}")
        lines.append(f"gj{a} = -(" + " + ".join(f"{c_of(a, b, 'j')} * dx{b}" for b in range(dim)) + ") * wjc")
    pad = ["0.0"] * (3 - dim)
    tup = lambda g: "(" + ", ".join([f"{g}{a}" for a in range(dim)] + pad) + ")"
    return dict(pieces, args=pieces["args"] + ", C", per_i="\n".join(filter(None, [pieces["per_i"], *per_i])),
                body=pieces["body"] + "\n" + "\n".join(lines), corrected=f"{tup('gi')}, {tup('gj')}")


def _inverse(dim):
    """Lines inverting the symmetric t (entries tab) into C[:, i]; a particle whose neighbours
    do not span the space (det <= 0) gets C = 0: no corrected force on it."""
    if dim == 1:
        return ["det = t00", "idet = 1.0 / det if det > 0.0 else 0.0", "C[0, i] = idet"]
    if dim == 2:
        return ["det = t00 * t11 - t01 * t01", "idet = 1.0 / det if det > 0.0 else 0.0",
                "C[0, i] = t11 * idet", "C[1, i] = -t01 * idet", "C[2, i] = t00 * idet"]
    cof = {"00": "t11 * t22 - t12 * t12", "01": "t02 * t12 - t01 * t22", "02": "t01 * t12 - t02 * t11",
           "11": "t00 * t22 - t02 * t02", "12": "t01 * t02 - t00 * t12", "22": "t00 * t11 - t01 * t01"}
    lines = [f"k{e} = {expr}" for e, expr in cof.items()]
    lines += ["det = t00 * k00 + t01 * k01 + t02 * k02", "idet = 1.0 / det if det > 0.0 else 0.0"]
    lines += [f"C[{n}, i] = k{_entry(a, b)} * idet" for n, (a, b) in enumerate(_matrix_entries(3))]
    return lines


def _velocity_gradient(dim):
    """div v, the size of curl v and the tensor gradv[3a + c] = dv_a/dx_c (a, c < dim) from D
    (dab = sum_j V_j dv_a dx_b W) and C: dv_a/dx_c = sum_b D_ab C_bc, exact for a linear v."""
    dv = lambda a, c: "(" + " + ".join(f"d{a}{b} * C[{_matrix_entries(dim).index((min(b, c), max(b, c)))}, i]"
                                        for b in range(dim)) + ")"
    lines = [f"gradv[{3 * a + c}, i] = {dv(a, c)}" for a in range(dim) for c in range(dim)]
    lines += ["divv[i] = " + " + ".join(f"gradv[{4 * a}, i]" for a in range(dim))]
    curls = {2: [(1, 0, 0, 1)], 3: [(2, 1, 1, 2), (0, 2, 2, 0), (1, 0, 0, 1)]}.get(dim, [])
    for n, (a, c, b, e) in enumerate(curls):
        lines.append(f"w{n} = gradv[{3 * a + c}, i] - gradv[{3 * b + e}, i]")
    lines.append("curl[i] = sqrt(" + (" + ".join(f"w{n} * w{n}" for n in range(len(curls))) or "0.0") + ")")
    return lines


def gradients_source(traversal, velocity, block):
    """corrected_gradients: each particle's IAD matrix C_i = (sum_j V_j (x_j - x_i)(x_j - x_i)^T
    W(r_ij, h_i))^-1, V_j = m_j / rho_j, stored as its upper triangle; with `velocity` (a term
    reads GRADIENTS) also div v, the size of curl v and the whole gradient (gradv, a row per
    entry of a 3 x 3 tensor) from the same corrected gradient, sum_j V_j (v_j - v_i) (x) G_ij,
    exact for a linear velocity field."""
    dim = traversal.dim
    hd = " * ".join(["hinv"] * dim)
    t = [f"t{a}{b}" for a, b in _matrix_entries(dim)]
    d = [f"d{a}{b}" for a in range(dim) for b in range(dim)] if velocity else []
    body = ["w, g = kernel(sqrt(r2) * hinv)", "vw = m[j] / rho[j] * w"]
    body += [f"t{a}{b} += vw * dx{a} * dx{b}" for a, b in _matrix_entries(dim)]
    if velocity:
        body += [f"dv{k} = vi{k} - v[{k}, j]" for k in range(dim)]
        body += [f"d{a}{b} += vw * dv{a} * dx{b}" for a in range(dim) for b in range(dim)]
    per_i = (["hinv = 1.0 / hh[i]", f"wnorm = sigma * {hd}"] + [f"vi{k} = v[{k}, i]" for k in range(dim) if velocity]
             + [f"{name} = 0.0" for name in t + d])
    finish = [f"{name} *= wnorm" for name in t + d] + _inverse(dim) + (_velocity_gradient(dim) if velocity else [])
    outputs = "C, divv, curl, gradv" if velocity else "C"
    return f'''

@jit_term
def corrected_gradients_rows(lo, hi, S, {traversal.ARGS}, sigma, {outputs}):
    """C (and div v, curl v) of particles lo..hi-1 (gather form, each particle's own h)."""
    x = S.x
    v = S.v
    m = S.m
    rho = S.rho
    hh = S.h
    for i in range(lo, hi):
{traversal.xi(8)}
{_indent(per_i, 8)}
{traversal.pairs(chr(10).join(body), 8)}
{_indent(finish, 8)}


@jit(parallel=True)
def corrected_gradients(S, {traversal.ARGS}, sigma, {outputs}):
    """corrected_gradients_rows over blocks of {block} particles."""
    n = S.x.shape[1]
    for b in prange((n + {block} - 1) // {block}):
        corrected_gradients_rows(b * {block}, min(n, (b + 1) * {block}), S, {traversal.ARGS}, sigma, {outputs})
'''
