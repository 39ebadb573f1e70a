//! Recovery of the 3D warping and strain at a point of the section from the 1D strains
//! (Wang 2015 eq. 16 with the warping of the VAM solution, Yu 2002).
//!
//! For a Timoshenko strain state ε* = [γ11, 2γ12, 2γ13, κ1, κ2, κ3], the section forces are
//! F = C*ε*; the strain derivatives follow from equilibrium, ε̄′ = Q [N2, N3], and the classical
//! strains from the stress resultants, ε̄ = A⁻¹(F̄ − (B − Bᵀ)ε̄′). Then
//!   w = S (V0 ε̄ + V1 ε̄′),
//!   ε3D = (Γh S V0 + Γε) ε̄ + (Γh S V1 + Γl S V0) ε̄′.
//! Everything is linear in ε*, so a point's recovery is a pair of matrices computed once.

use super::operators::{gamma_eps, gamma_h, h_times, l_times};
use super::shape::ElementKind;
use super::vam::{element_dofs, SectionAnalysis, SectionError, CLASSICAL_IN_6};
use nalgebra::{Matrix6, SMatrix, Vector3, Vector6};

/// A point of the section prepared for recovery: linear maps from ε* to the 3D quantities.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryPoint {
    /// The element the point lies in.
    pub element: usize,
    /// ε3D = strain ε*, internal order [ε11, 2ε12, 2ε13, ε22, 2ε23, ε33].
    pub strain: Matrix6<f64>,
    /// w = warping ε* (w1, w2, w3).
    pub warping: SMatrix<f64, 3, 6>,
    /// The material stiffness at the point in the section frame (σ = D ε3D).
    pub material: Matrix6<f64>,
}

impl RecoveryPoint {
    /// 3D strain (internal order) for the 1D strains ε*.
    pub fn strain_of(&self, eps: &Vector6<f64>) -> Vector6<f64> {
        self.strain * eps
    }

    /// 3D stress [σ11, σ12, σ13, σ22, σ23, σ33] for the 1D strains ε*.
    pub fn stress_of(&self, eps: &Vector6<f64>) -> Vector6<f64> {
        self.material * self.strain * eps
    }

    /// Warping displacement (w1, w2, w3) for the 1D strains ε*.
    pub fn warping_of(&self, eps: &Vector6<f64>) -> Vector3<f64> {
        self.warping * eps
    }
}

/// Converts an internal-order strain [ε11, 2ε12, 2ε13, ε22, 2ε23, ε33] to the output order
/// [eps11, eps22, eps33, gamma23, gamma13, gamma12] (engineering shears; docs/accuracy.md).
pub fn to_output_order(e: &Vector6<f64>) -> [f64; 6] {
    [e[0], e[3], e[5], e[4], e[2], e[1]]
}

/// Von Mises equivalent stress of [σ11, σ12, σ13, σ22, σ23, σ33].
pub fn von_mises(s: &Vector6<f64>) -> f64 {
    let (s11, s12, s13, s22, s23, s33) = (s[0], s[1], s[2], s[3], s[4], s[5]);
    (0.5 * ((s11 - s22).powi(2) + (s22 - s33).powi(2) + (s33 - s11).powi(2))
        + 3.0 * (s12 * s12 + s13 * s13 + s23 * s23))
        .sqrt()
}

/// Tolerance on the reference coordinates for a point to count as inside an element.
const INSIDE: f64 = 1e-9;

impl SectionAnalysis {
    /// Prepares the recovery at (x2, x3). Fails if the point is outside the section.
    pub fn recovery_point(&self, x: [f64; 2]) -> Result<RecoveryPoint, SectionError> {
        let (element, xi, eta) = self
            .locate(x)
            .ok_or(SectionError::PointOutside { point: x })?;
        Ok(self.recovery_at(element, xi, eta))
    }

    /// Prepares the recovery at the reference coordinates (ξ, η) of `element` (an index
    /// into the analysed mesh's elements, which must exist).
    pub fn recovery_at(&self, element: usize, xi: f64, eta: f64) -> RecoveryPoint {
        let el = &self.mesh.elements[element];
        let nn = el.kind.node_count();
        let xy = self.mesh.element_coords(el);
        let p = el.kind.map(&xy, xi, eta);
        let mut dofs = Vec::new();
        element_dofs(&el.nodes, &mut dofs);
        let gather = |v: &nalgebra::DMatrix<f64>| -> Vec<[f64; 4]> {
            dofs.iter()
                .map(|&g| [v[(g, 0)], v[(g, 1)], v[(g, 2)], v[(g, 3)]])
                .collect()
        };
        let (v0, v1) = (gather(&self.v0), gather(&self.v1));
        let cols = gamma_h(&p, nn);
        let r0 = h_times(&cols[..3 * nn], &v0) + gamma_eps(p.x);
        let r1 = h_times(&cols[..3 * nn], &v1) + l_times(&p, &v0);
        let (t0, t1) = self.classical_maps();
        let strain: Matrix6<f64> = r0 * t0 + r1 * t1;
        let mut warping = SMatrix::<f64, 3, 6>::zeros();
        for i in 0..3 {
            for j in 0..6 {
                let mut s = 0.0;
                for a in 0..nn {
                    for k in 0..4 {
                        s += p.n[a]
                            * (v0[3 * a + i][k] * t0[(k, j)] + v1[3 * a + i][k] * t1[(k, j)]);
                    }
                }
                warping[(i, j)] = s;
            }
        }
        RecoveryPoint {
            element,
            strain,
            warping,
            material: self.d[element],
        }
    }

    /// The linear maps ε* ↦ ε̄ (T0) and ε* ↦ ε̄′ (T1), both 4×6.
    fn classical_maps(&self) -> (SMatrix<f64, 4, 6>, SMatrix<f64, 4, 6>) {
        let c = &self.properties.stiffness;
        // f = [N2, N3] = rows 1, 2 of C*; F̄ = rows 0, 3, 4, 5
        let f = SMatrix::<f64, 2, 6>::from_fn(|i, j| c[(1 + i, j)]);
        let fbar = SMatrix::<f64, 4, 6>::from_fn(|i, j| c[(CLASSICAL_IN_6[i], j)]);
        let t1 = self.q * f;
        let t0 = self.a_inv * (fbar - self.b_skew * t1);
        (t0, t1)
    }

    /// Finds the element containing `x` and the reference coordinates there.
    fn locate(&self, x: [f64; 2]) -> Option<(usize, f64, f64)> {
        for (id, el) in self.mesh.elements.iter().enumerate() {
            let xy = self.mesh.element_coords(el);
            let (lo, hi) = bounding_box(&xy);
            let pad = 1e-9 * ((hi[0] - lo[0]) + (hi[1] - lo[1]));
            if x[0] < lo[0] - pad || x[0] > hi[0] + pad || x[1] < lo[1] - pad || x[1] > hi[1] + pad
            {
                continue;
            }
            if let Some((xi, eta)) = inverse_map(el.kind, &xy, x) {
                if inside(el.kind, xi, eta) {
                    return Some((id, xi, eta));
                }
            }
        }
        None
    }
}

fn bounding_box(xy: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    xy.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// Newton iteration for the reference coordinates of a physical point.
fn inverse_map(kind: ElementKind, xy: &[[f64; 2]], x: [f64; 2]) -> Option<(f64, f64)> {
    let (mut xi, mut eta) = match kind {
        ElementKind::Q4 | ElementKind::Q8 => (0.0, 0.0),
        ElementKind::T3 | ElementKind::T6 => (1.0 / 3.0, 1.0 / 3.0),
    };
    let scale = {
        let (lo, hi) = bounding_box(xy);
        (hi[0] - lo[0]).max(hi[1] - lo[1])
    };
    for _ in 0..30 {
        let (n, d) = kind.eval(xi, eta);
        let (mut px, mut py) = (0.0, 0.0);
        let (mut j11, mut j12, mut j21, mut j22) = (0.0, 0.0, 0.0, 0.0);
        for (k, p) in xy.iter().enumerate() {
            px += n[k] * p[0];
            py += n[k] * p[1];
            j11 += d[k][0] * p[0];
            j12 += d[k][1] * p[0];
            j21 += d[k][0] * p[1];
            j22 += d[k][1] * p[1];
        }
        let (rx, ry) = (x[0] - px, x[1] - py);
        if rx.hypot(ry) <= 1e-13 * scale {
            return Some((xi, eta));
        }
        let det = j11 * j22 - j12 * j21;
        if det.abs() < f64::MIN_POSITIVE {
            return None;
        }
        xi += (j22 * rx - j12 * ry) / det;
        eta += (-j21 * rx + j11 * ry) / det;
        if !(xi.is_finite() && eta.is_finite()) || xi.abs() > 10.0 || eta.abs() > 10.0 {
            return None;
        }
    }
    Some((xi, eta))
}

fn inside(kind: ElementKind, xi: f64, eta: f64) -> bool {
    match kind {
        ElementKind::Q4 | ElementKind::Q8 => xi.abs() <= 1.0 + INSIDE && eta.abs() <= 1.0 + INSIDE,
        ElementKind::T3 | ElementKind::T6 => {
            xi >= -INSIDE && eta >= -INSIDE && xi + eta <= 1.0 + INSIDE
        }
    }
}
