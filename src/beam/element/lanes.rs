//! The element forces of the residual (`f64`) with the element's Gauss points in vector
//! lanes: the arithmetic of [`BeamElement::add_internal_forces`] (strains of eq. 14, loads
//! C* ε, nodal forces of eq. 32–33) and [`BeamElement::add_inertial_forces`] (f_I and m_I of
//! eq. 37–38) per point, written as one array over the points per quantity, so that each
//! operation compiles to vector instructions over the points (a cubic element: three
//! stiffness and four mass points, one 256-bit AVX2 register each). The generic code stays the
//! reference and the dual-number path of the tangents; a test compares the two.

use super::{BeamElement, GaussPoint, Interpolation};
use nalgebra::{Matrix3, Vector3, Vector6};

/// The most nodes of an element whose forces the kernels here compute (quintic).
pub(super) const MAX_LANE_NODES: usize = 5;

/// A vector per point of `G`: components, then points.
type Lanes3<const G: usize> = [[f64; G]; 3];

/// A matrix per point of `G`: `m[r][c][g]`.
type Lanes33<const G: usize> = [[[f64; G]; 3]; 3];

/// The shape functions of a set of Gauss points by node, in one compact buffer (it is read
/// at every residual, element after element: a model of many elements must not spill the
/// cache): the tables `N_i(ξ_g)`, `N_i(ξ_g) w_g` and, for the stiffness points, `N_i′(ξ_g)`,
/// `N_i′(ξ_g) w_g` (node-major, `points` values per node), then the reference strains by
/// component (`6 × points`).
#[derive(Clone, Debug, Default)]
pub(super) struct PointLanes {
    data: Vec<f64>,
    nodes: usize,
    points: usize,
}

/// The tables of a [`PointLanes`].
#[derive(Clone, Copy)]
enum Table {
    N = 0,
    Nw = 1,
    Dn = 2,
    Dnw = 3,
}

impl PointLanes {
    /// The lanes of the Gauss points `points` of an element of `nodes` nodes; with
    /// `Some(eps0)` (the stiffness points) also the derivative tables and the reference
    /// strains.
    pub(super) fn new(points: &[GaussPoint], nodes: usize, eps0: Option<&[Vector6<f64>]>) -> Self {
        let g_count = points.len();
        let tables = if eps0.is_some() { 4 } else { 2 };
        let mut data =
            vec![0.0; tables * nodes * g_count + if eps0.is_some() { 6 * g_count } else { 0 }];
        for (g, gp) in points.iter().enumerate() {
            for i in 0..nodes {
                let at = |t: Table| (t as usize * nodes + i) * g_count + g;
                data[at(Table::N)] = gp.n[i];
                data[at(Table::Nw)] = gp.n[i] * gp.weight;
                if eps0.is_some() {
                    data[at(Table::Dn)] = gp.dn[i];
                    data[at(Table::Dnw)] = gp.dn[i] * gp.weight;
                }
            }
        }
        if let Some(eps0) = eps0 {
            let base = 4 * nodes * g_count;
            for (g, e) in eps0.iter().enumerate() {
                for (k, &v) in e.iter().enumerate() {
                    data[base + k * g_count + g] = v;
                }
            }
        }
        PointLanes {
            data,
            nodes,
            points: g_count,
        }
    }

    /// Table `t` of an element of `N` nodes: `N` rows of `G` values.
    #[inline(always)]
    fn table<const N: usize, const G: usize>(&self, t: Table) -> &[f64] {
        debug_assert_eq!((self.nodes, self.points), (N, G));
        let len = N * G;
        &self.data[t as usize * len..(t as usize + 1) * len]
    }

    /// The reference strains of an element of `N` nodes, component `k` at the points.
    #[inline(always)]
    fn eps0<const N: usize, const G: usize>(&self, k: usize) -> [f64; G] {
        let base = 4 * N * G + k * G;
        first(&self.data[base..base + G])
    }
}

/// The first `G` values of a row.
#[inline(always)]
fn first<const G: usize>(row: &[f64]) -> [f64; G] {
    let mut out = [0.0; G];
    out.copy_from_slice(&row[..G]);
    out
}

/// `Σᵢ Nᵢ(ξ_g) vᵢ` at each point, over the nodes of `v`, for a table `n` of rows of `G`.
#[inline(always)]
fn interpolate<const G: usize>(v: &[Vector3<f64>], n: &[f64]) -> Lanes3<G> {
    let mut out = [[0.0; G]; 3];
    for (vi, ni) in v.iter().zip(n.chunks_exact(G)) {
        let ni = first::<G>(ni);
        for (d, o) in out.iter_mut().enumerate() {
            for g in 0..G {
                o[g] += vi[d] * ni[g];
            }
        }
    }
    out
}

/// `m v` per point.
#[inline(always)]
fn mul<const G: usize>(m: &Lanes33<G>, v: &Lanes3<G>) -> Lanes3<G> {
    let mut out = [[0.0; G]; 3];
    for (o, row) in out.iter_mut().zip(m) {
        for g in 0..G {
            o[g] = row[0][g] * v[0][g] + row[1][g] * v[1][g] + row[2][g] * v[2][g];
        }
    }
    out
}

/// `mᵀ v` per point.
#[inline(always)]
fn tr_mul<const G: usize>(m: &Lanes33<G>, v: &Lanes3<G>) -> Lanes3<G> {
    let mut out = [[0.0; G]; 3];
    for (c, o) in out.iter_mut().enumerate() {
        for g in 0..G {
            o[g] = m[0][c][g] * v[0][g] + m[1][c][g] * v[1][g] + m[2][c][g] * v[2][g];
        }
    }
    out
}

/// `k v` per point for a constant matrix `k`.
#[inline(always)]
fn mul_const<const G: usize>(k: &Matrix3<f64>, v: &Lanes3<G>) -> Lanes3<G> {
    let mut out = [[0.0; G]; 3];
    for (r, o) in out.iter_mut().enumerate() {
        let (k0, k1, k2) = (k[(r, 0)], k[(r, 1)], k[(r, 2)]);
        for g in 0..G {
            o[g] = k0 * v[0][g] + k1 * v[1][g] + k2 * v[2][g];
        }
    }
    out
}

/// `m v` per point for a constant vector `v`.
#[inline(always)]
fn times_vector<const G: usize>(m: &Lanes33<G>, v: &Vector3<f64>) -> Lanes3<G> {
    let mut out = [[0.0; G]; 3];
    for (o, row) in out.iter_mut().zip(m) {
        for g in 0..G {
            o[g] = row[0][g] * v[0] + row[1][g] * v[1] + row[2][g] * v[2];
        }
    }
    out
}

/// `ι v = Λ ι* Λᵀ v` per point (eq. 38).
#[inline(always)]
fn inertia<const G: usize>(
    frame: &Lanes33<G>,
    iota_star: &Matrix3<f64>,
    v: &Lanes3<G>,
) -> Lanes3<G> {
    mul(frame, &mul_const(iota_star, &tr_mul(frame, v)))
}

/// `a × b` per point.
#[inline(always)]
fn cross<const G: usize>(a: &Lanes3<G>, b: &Lanes3<G>) -> Lanes3<G> {
    let mut out = [[0.0; G]; 3];
    for g in 0..G {
        out[0][g] = a[1][g] * b[2][g] - a[2][g] * b[1][g];
        out[1][g] = a[2][g] * b[0][g] - a[0][g] * b[2][g];
        out[2][g] = a[0][g] * b[1][g] - a[1][g] * b[0][g];
    }
    out
}

/// `a + b` per point.
#[inline(always)]
fn add<const G: usize>(a: &Lanes3<G>, b: &Lanes3<G>) -> Lanes3<G> {
    let mut out = *a;
    for (o, bd) in out.iter_mut().zip(b) {
        for g in 0..G {
            o[g] += bd[g];
        }
    }
    out
}

/// The section frames Λ = Λ_r R(l) at the points, with R(l) of the interpolated WM
/// parameters as in [`crate::rotation::rotation_matrix`].
#[inline(always)]
fn frames<const G: usize>(frame_r: &Matrix3<f64>, l: &Lanes3<G>) -> Lanes33<G> {
    let mut r = [[[0.0; G]; 3]; 3];
    for g in 0..G {
        let (x, y, z) = (l[0][g], l[1][g], l[2][g]);
        let cc = x * x + y * y + z * z;
        let c0 = 2.0 - cc / 8.0;
        let d = 2.0 + cc / 8.0;
        let f = 2.0 / (d * d);
        let diag = 1.0 - f * cc;
        let (fx, fy, fz) = (f * x, f * y, f * z);
        let (sx, sy, sz) = (fx * c0, fy * c0, fz * c0);
        r[0][0][g] = diag + fx * x;
        r[0][1][g] = fx * y - sz;
        r[0][2][g] = fx * z + sy;
        r[1][0][g] = fx * y + sz;
        r[1][1][g] = diag + fy * y;
        r[1][2][g] = fy * z - sx;
        r[2][0][g] = fx * z - sy;
        r[2][1][g] = fy * z + sx;
        r[2][2][g] = diag + fz * z;
    }
    let mut out = [[[0.0; G]; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        let (a0, a1, a2) = (frame_r[(i, 0)], frame_r[(i, 1)], frame_r[(i, 2)]);
        for (j, o) in row.iter_mut().enumerate() {
            for g in 0..G {
                o[g] = a0 * r[0][j][g] + a1 * r[1][j][g] + a2 * r[2][j][g];
            }
        }
    }
    out
}

/// Adds `Σ_g v[d][g] w[g]` (a force per point, weighted by node `node`'s shape function
/// times the point's weight) to component `at + d` of node `node` in `out`.
#[inline(always)]
fn add_nodal<const G: usize>(out: &mut [f64], at: usize, node: usize, v: &Lanes3<G>, w: &[f64; G]) {
    for d in 0..3 {
        let mut f = 0.0;
        for g in 0..G {
            f += v[d][g] * w[g];
        }
        out[6 * node + at + d] += f;
    }
}

impl BeamElement {
    /// [`add_internal_forces`](Self::add_internal_forces) (no strain output) of an element of
    /// `N` nodes and `G` stiffness points for `f64` states, the points in lanes (module
    /// documentation), with the sectional loads `extra` added: the same forces up to
    /// round-off.
    #[inline(always)]
    pub(super) fn add_internal_forces_lanes<const N: usize, const G: usize>(
        &self,
        x: &[Vector3<f64>],
        ip: &Interpolation<f64>,
        extra: Option<&[Vector6<f64>]>,
        out: &mut [f64],
    ) {
        debug_assert_eq!((self.gauss.len(), x.len()), (G, N));
        let p = &self.stiffness_lanes;
        let (n, dn) = (p.table::<N, G>(Table::N), p.table::<N, G>(Table::Dn));
        let dx: Lanes3<G> = interpolate(&x[..N], dn);
        let l: Lanes3<G> = interpolate(&ip.local[..N], n);
        let dl: Lanes3<G> = interpolate(&ip.local[..N], dn);
        let frame = frames(&ip.frame_r, &l);
        // e* = Λᵀ x′ − ī1; κ* = H(l)ᵀ l′ = 2/Δ² (c₀ l′ − l × l′ + l (lᵀl′)/4)
        let e = tr_mul(&frame, &dx);
        let l_dl = cross(&l, &dl);
        let mut eps0 = [[0.0; G]; 6];
        for (k, e) in eps0.iter_mut().enumerate() {
            *e = p.eps0::<N, G>(k);
        }
        let mut strain = [[0.0; G]; 6];
        for g in 0..G {
            let (x0, x1, x2) = (l[0][g], l[1][g], l[2][g]);
            let cc = x0 * x0 + x1 * x1 + x2 * x2;
            let c0 = 2.0 - cc / 8.0;
            let delta = 4.0 - c0;
            let f = 2.0 / (delta * delta);
            let dot = (x0 * dl[0][g] + x1 * dl[1][g] + x2 * dl[2][g]) / 4.0;
            strain[0][g] = e[0][g] - 1.0 - eps0[0][g];
            strain[1][g] = e[1][g] - eps0[1][g];
            strain[2][g] = e[2][g] - eps0[2][g];
            for d in 0..3 {
                let kappa = f * (c0 * dl[d][g] - l_dl[d][g] + l[d][g] * dot);
                strain[3 + d][g] = kappa - eps0[3 + d][g];
            }
        }
        let mut loads = [[0.0; G]; 6];
        for (r, lr) in loads.iter_mut().enumerate() {
            for (c, sc) in strain.iter().enumerate() {
                let k = self.stiffness[(r, c)];
                for g in 0..G {
                    lr[g] += k * sc[g];
                }
            }
        }
        if let Some(extra) = extra {
            for (g, ex) in extra[..G].iter().enumerate() {
                for (lr, v) in loads.iter_mut().zip(ex.iter()) {
                    lr[g] += v;
                }
            }
        }
        let nf = mul(&frame, &[loads[0], loads[1], loads[2]]);
        let mf = mul(&frame, &[loads[3], loads[4], loads[5]]);
        let arm = cross(&dx, &nf);
        let (nw_table, dnw_table) = (p.table::<N, G>(Table::Nw), p.table::<N, G>(Table::Dnw));
        for i in 0..N {
            let (nw, dnw) = (
                first::<G>(&nw_table[i * G..]),
                first::<G>(&dnw_table[i * G..]),
            );
            add_nodal(out, 0, i, &nf, &dnw);
            let mut moment = [[0.0; G]; 3];
            for d in 0..3 {
                for g in 0..G {
                    moment[d][g] = mf[d][g] * dnw[g] - arm[d][g] * nw[g];
                }
            }
            add_nodal(out, 3, i, &moment, &[1.0; G]);
        }
    }

    /// [`add_inertial_forces`](Self::add_inertial_forces) of an element of `G` nodes (and so
    /// `G` mass points, full integration) for `f64` states, the points in lanes (module
    /// documentation): the same forces up to round-off.
    #[inline(always)]
    pub(super) fn add_inertial_forces_lanes<const G: usize>(
        &self,
        ip: &Interpolation<f64>,
        omega: &[Vector3<f64>],
        acc: &[Vector3<f64>],
        alpha: &[Vector3<f64>],
        out: &mut [f64],
    ) {
        debug_assert_eq!((self.mass_gauss.len(), omega.len()), (G, G));
        let sh = self.mass_lanes.table::<G, G>(Table::N);
        let l: Lanes3<G> = interpolate(&ip.local[..G], sh);
        let w: Lanes3<G> = interpolate(omega, sh);
        let a: Lanes3<G> = interpolate(acc, sh);
        let al: Lanes3<G> = interpolate(alpha, sh);
        let frame = frames(&ip.frame_r, &l);
        let m = self.mass[(0, 0)];
        let mut fi = a;
        for f in fi.iter_mut() {
            for v in f.iter_mut() {
                *v *= m;
            }
        }
        let mut mi = add(
            &inertia(&frame, &self.iota_star, &al),
            &cross(&w, &inertia(&frame, &self.iota_star, &w)),
        );
        if !self.mass_centred() {
            let eta = times_vector(&frame, &self.eta_star);
            // −η̃ ω̇ = ω̇ × η; η̃ ẍ = η × ẍ
            fi = add(&add(&fi, &cross(&al, &eta)), &cross(&w, &cross(&w, &eta)));
            mi = add(&cross(&eta, &a), &mi);
        }
        for (i, nw) in self
            .mass_lanes
            .table::<G, G>(Table::Nw)
            .chunks_exact(G)
            .enumerate()
        {
            let nw = first::<G>(nw);
            add_nodal(out, 0, i, &fi, &nw);
            add_nodal(out, 3, i, &mi, &nw);
        }
    }
}
