//! Natural frequencies of the beam linearized about its current state: the generalized
//! eigenproblem K φ = ω² M φ over the free dofs, with K the static tangent (∂f_int/∂x) and M
//! the consistent mass matrix (eq. 37), solved densely (Cholesky M = L Lᵀ, then the symmetric
//! eigenproblem of L⁻¹ K L⁻ᵀ), rigid bodies included. Meant for models of up to a few
//! thousand dofs.

use super::assembly::BeamModel;
use nalgebra::{DMatrix, Matrix6};
use std::fmt;

/// Why the frequencies could not be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum ModesError {
    /// The Cholesky factorization of the free-dof mass matrix `M` failed: a free dof
    /// without mass (or a negative mass).
    MassNotPositiveDefinite {
        /// Number of free dofs (size of `M`).
        dofs: usize,
    },
    /// The Cholesky factor of `M` could not be inverted.
    MassSingular {
        /// Number of free dofs (size of `M`).
        dofs: usize,
    },
    /// The damped modal analysis of [`crate::modes`] failed (model, state, linearization or
    /// eigen-solve; the reason).
    Analysis(String),
}

impl fmt::Display for ModesError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ModesError::MassNotPositiveDefinite { .. } => {
                "the mass matrix is not positive definite"
            }
            ModesError::MassSingular { .. } => "the mass matrix is singular",
            ModesError::Analysis(reason) => reason,
        })
    }
}

impl std::error::Error for ModesError {}

/// The dense free-dof matrix of node-block contributions.
fn dense(model: &BeamModel, blocks: impl Fn(usize) -> DMatrix<f64>) -> DMatrix<f64> {
    let mut triplets = Vec::new();
    for (e, eg) in model.geometry.elements.iter().enumerate() {
        let m = blocks(e);
        for (kr, &nr) in eg.nodes.iter().enumerate() {
            for (kc, &nc) in eg.nodes.iter().enumerate() {
                let b = Matrix6::from_fn(|i, j| m[(6 * kr + i, 6 * kc + j)]);
                model.push_block(nr, nc, &b, &mut triplets);
            }
        }
    }
    let mut out = DMatrix::zeros(model.n_free, model.n_free);
    for t in triplets {
        out[(t.row, t.col)] += t.val;
    }
    out
}

/// Natural frequencies (Hz), ascending, of the model linearized about its current state.
pub fn natural_frequencies(model: &BeamModel) -> Result<Vec<f64>, ModesError> {
    let k = dense(model, |e| {
        let es = model.element_state(e);
        model.elements[e].internal_forces_and_tangent(es.nodal()).1
    });
    let m = dense(model, |e| {
        let es = model.element_state(e);
        model.elements[e].mass_matrix(es.nodal())
    });
    let mut m = m;
    let mut triplets = Vec::new();
    for b in &model.bodies {
        model.push_block(
            b.node,
            b.node,
            &b.mass_block(&model.state().c[b.node]),
            &mut triplets,
        );
    }
    for t in triplets {
        m[(t.row, t.col)] += t.val;
    }
    let mut k = k;
    let mut springs = Vec::new();
    model.spring_stiffness(&mut springs);
    for t in springs {
        k[(t.row, t.col)] += t.val;
    }
    let k = 0.5 * (&k + k.transpose());
    let dofs = model.n_free;
    let l = m
        .clone()
        .cholesky()
        .ok_or(ModesError::MassNotPositiveDefinite { dofs })?
        .l();
    let li = l.try_inverse().ok_or(ModesError::MassSingular { dofs })?;
    let a = &li * k * li.transpose();
    let a = 0.5 * (&a + a.transpose());
    let mut w2: Vec<f64> = a.symmetric_eigenvalues().iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    Ok(w2
        .into_iter()
        .map(|v| v.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect())
}
