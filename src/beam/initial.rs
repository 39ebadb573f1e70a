//! The start of a dynamic analysis: the static equilibrium under the loads and gravity at
//! t = 0 (if asked for), the initial nodal velocities of `[initial]` (a uniform velocity
//! plus a rigid spin), and the check that every free dof carries mass (the equations of
//! motion M(y) ẏ = f need M nonsingular).

use super::assembly::{BeamModel, HELD};
use super::equilibrium::{load_path, StaticBeam};
use super::output::OutputTracker;
use crate::model::Initial;
use crate::statics::StaticsError;
use nalgebra::Vector3;

/// Nominal load steps of the static start (cut automatically when Newton struggles).
const STATIC_STEPS: usize = 10;

/// Solves the static equilibrium of `model` under its loads (at the model's time) and
/// gravity, from its current state, by load stepping; the model keeps the equilibrium.
pub fn static_equilibrium(model: &mut BeamModel, tolerance: f64) -> Result<(), StaticsError> {
    let mut problem = StaticBeam::new(model, OutputTracker::new(Vec::new(), Vec::new()), 0.0);
    load_path(&mut problem, STATIC_STEPS, tolerance).map(|_| ())
}

/// The nodal velocities (ẋ, ω) of `initial` at the model's current positions:
///   ẋ = v0 + Ω a × (x − p),   ω = Ω a
/// (v0 = `velocity`, and the spin's axis a, rate Ω and point p; ω = 0 without a spin).
pub fn initial_velocities(
    model: &BeamModel,
    initial: &Initial,
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let v0 = Vector3::from(initial.velocity);
    model
        .state()
        .x
        .iter()
        .map(|x| match &initial.spin {
            Some(s) => {
                let w = Vector3::from(s.axis) * s.rate;
                (v0 + w.cross(&(x - Vector3::from(s.point))), w)
            }
            None => (v0, Vector3::zeros()),
        })
        .collect()
}

/// The first free dof without mass, as (node, component 0..6 in the node's dof basis): a
/// zero diagonal of the mass matrix (beam elements and rigid bodies) at the current state.
pub fn massless_dof(model: &BeamModel) -> Option<(usize, usize)> {
    let nodes = model.state().x.len();
    let mut diagonal = vec![[0.0; 6]; nodes];
    let mut add = |node: usize, m: &nalgebra::Matrix6<f64>| {
        let b = model.basis[node];
        for a in 0..3 {
            diagonal[node][a] += m[(a, a)];
            let e = b.column(a);
            let r = m.fixed_view::<3, 3>(3, 3);
            diagonal[node][3 + a] += (e.transpose() * r * e)[0];
        }
    };
    for (e, el) in model.elements.iter().enumerate() {
        let es = model.element_state(e);
        let m = el.mass_matrix(es.nodal());
        for (k, &node) in model.geometry.elements[e].nodes.iter().enumerate() {
            add(
                node,
                &nalgebra::Matrix6::from_fn(|i, j| m[(6 * k + i, 6 * k + j)]),
            );
        }
    }
    for b in &model.bodies {
        add(b.node, &b.mass_block(&model.state().c[b.node]));
    }
    (0..nodes).find_map(|node| {
        (0..6)
            .find(|&a| model.free[node][a] != HELD && diagonal[node][a] <= 0.0)
            .map(|a| (node, a))
    })
}
