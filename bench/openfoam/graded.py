#!/usr/bin/python3
"""graded.py - the graded block mesh of mpsflow's square-cylinder problem (blockMeshDict).

usage: /usr/bin/python3 bench/openfoam/graded.py N [--info]
  N       cells along each side of the square (an even integer >= 8); the refinement level
  --info  print one JSON line (cells, first-cell size, cells per segment) instead of the dict

The same 11-block topology as make-case.sh's uniform mesh (x breaks 0, 6.5D, 7.5D, 8.5D, 25D;
y breaks 0, 5.5D, 6.5D, 12D; the D x D block behind the body is the cellZone "kick"), every
segment graded by a rule whose total expansions are fixed and whose cell counts grow with N,
so the meshes of different N are one family (a systematic refinement; the corner cell and the
growth rates scale like 1/N):
  - along each side of the body: N cells in two geometric halves, fine at both corners, the
    corner-to-middle expansion 6.43 (corner cell D/60 at N = 20, D/78 at 26, D/101 at 34;
    the middle cell 6.43 times the corner one);
  - away from the body (wall-normal, and in the wake): the first cell equals the side's corner
    cell (the corner cells are square) and each next one grows by q = 1.1^(20/N) while below
    a cap, then uniform cells of about the cap fill the segment: 0.4 D (20/N) upstream and to
    the side walls, 0.15 D (20/N) in the wake; the kick block [7.5D, 8.5D] is one geometric
    run from the rear face (its growth solved so that a whole number of cells fills 1 D), the
    wake block continues it;
  - blockMesh multi-grading: one section (length fraction, cell fraction, expansion) per
    geometric or uniform run, so the points are the ones computed here.
Patches as make-case.sh's, except that the body is four patches named like mpsflow's faces
(docs/outputs.md): bodyA front (x = 6.5D), bodyB upper (y = 6.5D), bodyC rear (x = 7.5D),
bodyD lower (y = 5.5D).
N = 20, 26, 34: 17,840, 29,952, 50,684 cells; the largest growth between neighbours 1.23,
1.17, 1.12 (at the corners, along the side).
"""
import json
import math
import sys

D = 0.1
L, H = 2.5, 1.2
CX, CY = 0.7, 0.6
DEPTH = D
E_SIDE = 6.43  # corner-to-middle expansion of a half side: the corner cell D/60 at N = 20
Q0, N0 = 1.10, 20
CAP_FAR, CAP_WAKE = 0.4, 0.15  # in D, at N = N0


def geometric(first, q, n):
    return [first * q ** k for k in range(n)]


def side(n):
    """Sections (length, cells, expansion) and cell widths (in D) along one side of the
    body: two geometric halves, fine at both corners."""
    m = n // 2
    q = E_SIDE ** (1.0 / (m - 1))
    first = 0.5 * (q - 1.0) / (q ** m - 1.0)
    half = geometric(first, q, m)
    return [(0.5, m, E_SIDE), (0.5, m, 1.0 / E_SIDE)], half + half[::-1]


def away(length, first, q, cap):
    """Sections and cell widths (in D) over LENGTH from the body: FIRST, growing by Q while
    below CAP, then uniform cells of about CAP filling the rest exactly."""
    n_g, total, h = 0, 0.0, first
    while h < cap and total + h <= length:
        total += h
        h *= q
        n_g += 1
    secs, w = [], []
    if n_g:
        secs.append((total, n_g, q ** (n_g - 1)))
        w += geometric(first, q, n_g)
    rest = length - total
    if rest > 1e-12:
        k = max(1, round(rest / cap))
        secs.append((rest, k, 1.0))
        w += [rest / k] * k
    return secs, w


def fill(length, first, q0):
    """Sections and widths of a purely geometric run from FIRST over exactly LENGTH: the
    whole number of cells nearest to growth Q0, the growth then solved for (bisection)."""
    n = max(1, round(math.log(1.0 + length * (q0 - 1.0) / first) / math.log(q0)))
    lo, hi = 1.0 + 1e-12, 2.0
    for _ in range(200):
        q = 0.5 * (lo + hi)
        if first * (q ** n - 1.0) / (q - 1.0) > length:
            hi = q
        else:
            lo = q
    q = 0.5 * (lo + hi)
    return [(length, n, q ** (n - 1))], geometric(first, q, n)


def reverse(sw):
    secs, w = sw
    return [(a, b, 1.0 / e) for a, b, e in secs[::-1]], w[::-1]


def segments(n):
    """(sections, widths) of the four x and the three y segments."""
    sd = side(n)
    first = sd[1][0]
    q = Q0 ** (N0 / n)
    far, wake = CAP_FAR * N0 / n, CAP_WAKE * N0 / n
    up = reverse(away(6.5, first, q, far))
    kick = fill(1.0, first, q)
    last = kick[1][-1]
    rest = away(16.5, last * kick[0][0][2] ** (1.0 / max(1, kick[0][0][1] - 1)), q, wake)
    lat = away(5.5, first, q, far)
    return [up, sd, kick, rest], [reverse(lat), sd, lat]


def info(n):
    xs, ys = segments(n)
    xs, ys = [w for _, w in xs], [w for _, w in ys]
    nx, ny = [len(s) for s in xs], [len(s) for s in ys]
    cells = sum(nx) * sum(ny) - nx[1] * ny[1]
    allw = [c for s in xs for c in s] + [c for s in ys for c in s]
    growth = max(max(a / b, b / a) for s in (sum(xs, []), sum(ys, [])) for a, b in zip(s, s[1:]))
    return {
        'cells_per_d': n,
        'cells': cells,
        'first_cell_over_d': round(xs[1][0], 6),
        'd_over_first_cell': round(1.0 / xs[1][0], 2),
        'max_cell_over_d': round(max(allw), 4),
        'max_growth': round(growth, 4),
        'nx': nx,
        'ny': ny,
        'h_over_d': round(math.sqrt(L * H / D / D / cells), 6),  # (area / cells)^(1/2) / D
    }


def grading(sw):
    secs, w = sw
    total, n = sum(w), len(w)
    return '(' + ' '.join(f'({a / total:.15g} {k / n:.15g} {e:.15g})' for a, k, e in secs) + ')'


def blockmesh(n):
    xs, ys = segments(n)
    xb = [0.0, CX - D / 2, CX + D / 2, CX + 3 * D / 2, L]
    yb = [0.0, CY - D / 2, CY + D / 2, H]

    def v(i, j, k):
        return i + 5 * j + 20 * k

    def face(i, j, s):
        if s == 'xmin':
            return f'({v(i, j, 0)} {v(i, j, 1)} {v(i, j + 1, 1)} {v(i, j + 1, 0)})'
        if s == 'xmax':
            return f'({v(i + 1, j, 0)} {v(i + 1, j + 1, 0)} {v(i + 1, j + 1, 1)} {v(i + 1, j, 1)})'
        if s == 'ymin':
            return f'({v(i, j, 0)} {v(i + 1, j, 0)} {v(i + 1, j, 1)} {v(i, j, 1)})'
        return f'({v(i, j + 1, 0)} {v(i, j + 1, 1)} {v(i + 1, j + 1, 1)} {v(i + 1, j + 1, 0)})'

    meta = info(n)
    out = [f'// graded mesh, bench/openfoam/graded.py {n}: {json.dumps(meta)}', 'scale 1;', '',
           'vertices', '(']
    for k in (0, 1):
        z = 0 if k == 0 else DEPTH
        for j in range(4):
            for i in range(5):
                out.append(f'    ({xb[i]:.10g} {yb[j]:.10g} {z:.10g}) // {v(i, j, k)}')
    out += [');', '', 'blocks', '(']
    for j in range(3):
        for i in range(4):
            if (i, j) == (1, 1):
                continue
            zone = ' kick' if (i, j) == (2, 1) else ''
            hexv = (f'{v(i, j, 0)} {v(i + 1, j, 0)} {v(i + 1, j + 1, 0)} {v(i, j + 1, 0)} '
                    f'{v(i, j, 1)} {v(i + 1, j, 1)} {v(i + 1, j + 1, 1)} {v(i, j + 1, 1)}')
            out.append(f'    hex ({hexv}){zone} ({len(xs[i][1])} {len(ys[j][1])} 1)')
            out.append(f'        simpleGrading ({grading(xs[i])} {grading(ys[j])} 1)')
    out += [');', '', 'edges ();', '', 'boundary', '(']
    out.append(f'    inlet {{ type patch; faces ( {face(0, 0, "xmin")} {face(0, 1, "xmin")} {face(0, 2, "xmin")} ); }}')
    out.append(f'    outlet {{ type patch; faces ( {face(3, 0, "xmax")} {face(3, 1, "xmax")} {face(3, 2, "xmax")} ); }}')
    out.append('    bottom { type wall; faces ( ' + ' '.join(face(i, 0, 'ymin') for i in range(4)) + ' ); }')
    out.append('    top { type wall; faces ( ' + ' '.join(face(i, 2, 'ymax') for i in range(4)) + ' ); }')
    out.append(f'    bodyA {{ type wall; faces ( {face(0, 1, "xmax")} ); }}')
    out.append(f'    bodyB {{ type wall; faces ( {face(1, 2, "ymin")} ); }}')
    out.append(f'    bodyC {{ type wall; faces ( {face(2, 1, "xmin")} ); }}')
    out.append(f'    bodyD {{ type wall; faces ( {face(1, 0, "ymax")} ); }}')
    out += ['    frontAndBack', '    {', '        type empty;', '        faces', '        (']
    for j in range(3):
        for i in range(4):
            if (i, j) == (1, 1):
                continue
            out.append(f'            ({v(i, j, 0)} {v(i, j + 1, 0)} {v(i + 1, j + 1, 0)} {v(i + 1, j, 0)})')
            out.append(f'            ({v(i, j, 1)} {v(i + 1, j, 1)} {v(i + 1, j + 1, 1)} {v(i, j + 1, 1)})')
    out += ['        );', '    }', ');', '', 'mergePatchPairs ();']
    return '\n'.join(out) + '\n'


def main():
    args = sys.argv[1:]
    if not args or not args[0].isdigit() or int(args[0]) < 8 or int(args[0]) % 2:
        print(__doc__.split('\n\n')[0], file=sys.stderr)
        sys.exit(2)
    n = int(args[0])
    if '--info' in args[1:]:
        print(json.dumps(info(n)))
    else:
        sys.stdout.write(blockmesh(n))


if __name__ == '__main__':
    main()
