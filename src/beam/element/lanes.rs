//! The inertial forces of the residual (`f64`) with the element's mass Gauss points in vector
//! lanes: the arithmetic of [`BeamElement::add_inertial_forces`] per point (interpolation,
//! frame Λ = Λ_r R(l), f_I and m_I of eq. 37–38), written as one array over the points per
//! quantity, so that each operation compiles to vector instructions over the points (a cubic
//! element: four points, one 256-bit AVX2 register). The generic code stays the reference and
//! the dual-number path of the tangents; a test compares the two.

use super::{BeamElement, Interpolation, MAX_NODES};
use nalgebra::{Matrix3, Vector3};

/// A vector per point of `G`: components, then points.
type Lanes3<const G: usize> = [[f64; G]; 3];

/// A matrix per point of `G`: `m[r][c][g]`.
type Lanes33<const G: usize> = [[[f64; G]; 3]; 3];

/// The shape functions of the mass Gauss points by node: `n[i][g]` = N_i(ξ_g) and
/// `nw[i][g]` = N_i(ξ_g) w_g (ds-weighted).
#[derive(Clone, Debug)]
pub(super) struct MassLanes {
    n: [[f64; MAX_NODES]; MAX_NODES],
    nw: [[f64; MAX_NODES]; MAX_NODES],
}

impl MassLanes {
    /// The lanes of the points with shape functions `n` (per point, by node) and weights `w`.
    pub(super) fn new<'a>(points: impl Iterator<Item = (&'a [f64; MAX_NODES], f64)>) -> Self {
        let mut lanes = MassLanes {
            n: [[0.0; MAX_NODES]; MAX_NODES],
            nw: [[0.0; MAX_NODES]; MAX_NODES],
        };
        for (g, (n, w)) in points.enumerate() {
            for (i, &ni) in n.iter().enumerate() {
                lanes.n[i][g] = ni;
                lanes.nw[i][g] = ni * w;
            }
        }
        lanes
    }
}

/// The first `G` lanes of a row.
#[inline(always)]
fn first<const G: usize>(row: &[f64; MAX_NODES]) -> [f64; G] {
    std::array::from_fn(|g| row[g])
}

/// `Σᵢ Nᵢ(ξ_g) vᵢ` at each point, over the nodes of `v`.
#[inline(always)]
fn interpolate<const G: usize>(v: &[Vector3<f64>], n: &[[f64; MAX_NODES]]) -> Lanes3<G> {
    let mut out = [[0.0; G]; 3];
    for (vi, ni) in v.iter().zip(n) {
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
    std::array::from_fn(|r| {
        std::array::from_fn(|g| m[r][0][g] * v[0][g] + m[r][1][g] * v[1][g] + m[r][2][g] * v[2][g])
    })
}

/// `mᵀ v` per point.
#[inline(always)]
fn tr_mul<const G: usize>(m: &Lanes33<G>, v: &Lanes3<G>) -> Lanes3<G> {
    std::array::from_fn(|c| {
        std::array::from_fn(|g| m[0][c][g] * v[0][g] + m[1][c][g] * v[1][g] + m[2][c][g] * v[2][g])
    })
}

/// `k v` per point for a constant matrix `k`.
#[inline(always)]
fn mul_const<const G: usize>(k: &Matrix3<f64>, v: &Lanes3<G>) -> Lanes3<G> {
    std::array::from_fn(|r| {
        let (k0, k1, k2) = (k[(r, 0)], k[(r, 1)], k[(r, 2)]);
        std::array::from_fn(|g| k0 * v[0][g] + k1 * v[1][g] + k2 * v[2][g])
    })
}

/// `a × b` per point.
#[inline(always)]
fn cross<const G: usize>(a: &Lanes3<G>, b: &Lanes3<G>) -> Lanes3<G> {
    [
        std::array::from_fn(|g| a[1][g] * b[2][g] - a[2][g] * b[1][g]),
        std::array::from_fn(|g| a[2][g] * b[0][g] - a[0][g] * b[2][g]),
        std::array::from_fn(|g| a[0][g] * b[1][g] - a[1][g] * b[0][g]),
    ]
}

/// `a + b` per point.
#[inline(always)]
fn add<const G: usize>(a: &Lanes3<G>, b: &Lanes3<G>) -> Lanes3<G> {
    std::array::from_fn(|d| std::array::from_fn(|g| a[d][g] + b[d][g]))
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
    std::array::from_fn(|i| {
        let (a0, a1, a2) = (frame_r[(i, 0)], frame_r[(i, 1)], frame_r[(i, 2)]);
        std::array::from_fn(|j| {
            std::array::from_fn(|g| a0 * r[0][j][g] + a1 * r[1][j][g] + a2 * r[2][j][g])
        })
    })
}

impl BeamElement {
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
        let sh = &self.mass_lanes.n[..G];
        let l: Lanes3<G> = interpolate(&ip.local[..G], sh);
        let w: Lanes3<G> = interpolate(omega, sh);
        let a: Lanes3<G> = interpolate(acc, sh);
        let al: Lanes3<G> = interpolate(alpha, sh);
        let frame = frames(&ip.frame_r, &l);
        // ι v = Λ ι* Λᵀ v
        let iota = |v: &Lanes3<G>| mul(&frame, &mul_const(&self.iota_star, &tr_mul(&frame, v)));
        let m = self.mass[(0, 0)];
        let mut fi: Lanes3<G> = std::array::from_fn(|d| std::array::from_fn(|g| a[d][g] * m));
        let mut mi = add(&iota(&al), &cross(&w, &iota(&w)));
        if !self.mass_centred() {
            let eta: Lanes3<G> = std::array::from_fn(|r| {
                std::array::from_fn(|g| {
                    frame[r][0][g] * self.eta_star[0]
                        + frame[r][1][g] * self.eta_star[1]
                        + frame[r][2][g] * self.eta_star[2]
                })
            });
            // −η̃ ω̇ = ω̇ × η; η̃ ẍ = η × ẍ
            fi = add(&add(&fi, &cross(&al, &eta)), &cross(&w, &cross(&w, &eta)));
            mi = add(&cross(&eta, &a), &mi);
        }
        for (i, nw) in self.mass_lanes.nw[..G].iter().enumerate() {
            let nw = first::<G>(nw);
            for d in 0..3 {
                let (mut f, mut t) = (0.0, 0.0);
                for g in 0..G {
                    f += fi[d][g] * nw[g];
                    t += mi[d][g] * nw[g];
                }
                out[6 * i + d] += f;
                out[6 * i + 3 + d] += t;
            }
        }
    }
}
