//! The energies of the beam model, for the `[energy]` outputs: the kinetic energy
//! T = ½ Σ_e q_eᵀ M_e q_e + ½ Σ_b q_bᵀ M_b q_b (element consistent mass matrices of eq. 37
//! with the nodal velocities q = [ẋ; ω], which is ½ ∫ (m v·v + 2 v·(ω × η) + ω·ι ω) ds with
//! the interpolated velocities; rigid bodies' mass blocks), and the elastic energy
//! U = ½ Σ_e ∫ εᵀ C* ε ds + Σ_springs ½ eᵀ K e. Gravity's and the loads' potentials are not
//! included: they are work done on the beam from outside.

use super::assembly::BeamModel;
use super::element::MAX_NODES;
use nalgebra::Vector3;

impl BeamModel {
    /// The elastic energy U of the elements and springs at the current state (J).
    pub fn strain_energy(&self) -> f64 {
        let elements: f64 = self
            .elements
            .iter()
            .enumerate()
            .map(|(e, el)| {
                let es = self.element_state(e);
                el.strain_energy(es.nodal())
            })
            .sum();
        let springs: f64 = self
            .springs
            .iter()
            .map(|sp| {
                let (a, b) = self.spring_ends(sp, None);
                sp.energy(&a, &b)
            })
            .sum();
        elements + springs
    }

    /// The change of [`BeamModel::strain_energy`] along the nodal increment `dn`
    /// ([δx; δθ] per node, global, δθ spatial): Σ f_int · δ, the internal and spring forces
    /// being the energy's derivative along these increments.
    pub fn strain_energy_derivative(&self, dn: &[[f64; 6]]) -> f64 {
        let mut sum = 0.0;
        for (e, el) in self.elements.iter().enumerate() {
            let es = self.element_state(e);
            let f = el.internal_forces(es.nodal());
            for (k, &node) in self.geometry.elements[e].nodes.iter().enumerate() {
                sum += (0..6).map(|a| f[6 * k + a] * dn[node][a]).sum::<f64>();
            }
        }
        for sp in &self.springs {
            let (a, b) = self.spring_ends(sp, None);
            for (node, f) in BeamModel::spring_nodes(sp, &sp.forces(&a, &b)) {
                if let Some(n) = node {
                    sum += (0..6).map(|k| f[k] * dn[n][k]).sum::<f64>();
                }
            }
        }
        sum
    }

    /// The kinetic energy T of the elements and rigid bodies with the nodal velocities
    /// `velocity(node)` = (ẋ, ω) (global components) at the current state (J).
    pub fn kinetic_energy(&self, velocity: impl Fn(usize) -> (Vector3<f64>, Vector3<f64>)) -> f64 {
        let q = |node: usize| {
            let (v, w) = velocity(node);
            [v[0], v[1], v[2], w[0], w[1], w[2]]
        };
        let mut t = 0.0;
        for (e, el) in self.elements.iter().enumerate() {
            let nodes = &self.geometry.elements[e].nodes;
            let mut qe = [0.0; 6 * MAX_NODES];
            for (chunk, &n) in qe.chunks_exact_mut(6).zip(nodes) {
                chunk.copy_from_slice(&q(n));
            }
            t += 0.5 * el.mass_quadratic(self.element_state(e).nodal(), &qe[..6 * nodes.len()]);
        }
        for b in &self.bodies {
            let qb = nalgebra::Vector6::from(q(b.node));
            t += 0.5 * qb.dot(&(b.mass_block(&self.state().c[b.node]) * qb));
        }
        t
    }
}
