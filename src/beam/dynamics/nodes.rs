//! The node pass of the residual: every node's state and rates decoded from (y, ẏ) and its
//! kinematic rows `u̇ − v`, `H(Δc) Δċ − ω` (module documentation of [`super`]), node by node,
//! the two halves of a long beam's nodes on the calling thread and its helper.

use super::{vector3, Decoded};
use crate::beam::assembly::{BeamModel, HELD};
use crate::rotation::{compose, h_matrix};
use crate::worker::Helper;
use nalgebra::Vector3;

/// What the node pass reads.
pub(super) struct Inputs<'a> {
    pub model: &'a BeamModel,
    /// The node rotations of the chart.
    pub chart: &'a [Vector3<f64>],
    /// The reference positions.
    pub x0: &'a [Vector3<f64>],
    pub gravity: Vector3<f64>,
    /// The number of free dofs (`y = [q; w]`, `n` each).
    pub n: usize,
    pub y: &'a [f64],
    pub ydot: &'a [f64],
}

/// What the node pass writes, for a run of nodes: the model's positions and rotations, the
/// [`Decoded`] quantities and kinematic rows.
pub(super) struct Outputs<'a> {
    x: &'a mut [Vector3<f64>],
    c: &'a mut [Vector3<f64>],
    dc: &'a mut [Vector3<f64>],
    dc_dot: &'a mut [Vector3<f64>],
    v: &'a mut [Vector3<f64>],
    omega: &'a mut [Vector3<f64>],
    acc: &'a mut [Vector3<f64>],
    alpha: &'a mut [Vector3<f64>],
    kin: &'a mut [[f64; 6]],
}

impl<'a> Outputs<'a> {
    /// Every node: positions `x`, rotations `c` and the quantities of `d`.
    pub(super) fn of(
        x: &'a mut [Vector3<f64>],
        c: &'a mut [Vector3<f64>],
        d: &'a mut Decoded,
    ) -> Self {
        Self {
            x,
            c,
            dc: &mut d.dc,
            dc_dot: &mut d.dc_dot,
            v: &mut d.v,
            omega: &mut d.omega,
            acc: &mut d.acc,
            alpha: &mut d.alpha,
            kin: &mut d.kin,
        }
    }

    /// The nodes before `k` and from `k`.
    fn split_at(self, k: usize) -> (Self, Self) {
        let (x0, x1) = self.x.split_at_mut(k);
        let (c0, c1) = self.c.split_at_mut(k);
        let (dc0, dc1) = self.dc.split_at_mut(k);
        let (dd0, dd1) = self.dc_dot.split_at_mut(k);
        let (v0, v1) = self.v.split_at_mut(k);
        let (w0, w1) = self.omega.split_at_mut(k);
        let (a0, a1) = self.acc.split_at_mut(k);
        let (al0, al1) = self.alpha.split_at_mut(k);
        let (k0, k1) = self.kin.split_at_mut(k);
        let part = |x, c, dc, dc_dot, v, omega, acc, alpha, kin| Outputs {
            x,
            c,
            dc,
            dc_dot,
            v,
            omega,
            acc,
            alpha,
            kin,
        };
        (
            part(x0, c0, dc0, dd0, v0, w0, a0, al0, k0),
            part(x1, c1, dc1, dd1, v1, w1, a1, al1, k1),
        )
    }
}

/// The node pass over every node of `out`, its two halves on this thread and `helper` if
/// given (each node's quantities depend on its own unknowns only: the same bits).
pub(super) fn run(inputs: &Inputs<'_>, out: Outputs<'_>, helper: Option<&mut Helper>) {
    match helper {
        Some(h) => {
            let half = out.x.len() / 2;
            let (first, second) = out.split_at(half);
            h.join(|| pass(inputs, 0, first), || pass(inputs, half, second));
        }
        None => pass(inputs, 0, out),
    }
}

/// The nodes `first ..` of `out`.
#[inline(always)]
fn pass(inputs: &Inputs<'_>, first: usize, out: Outputs<'_>) {
    let Inputs {
        model,
        chart,
        x0,
        gravity,
        n,
        y,
        ydot,
    } = *inputs;
    let free = &model.free;
    let get = |v: &[f64], node: usize, off: usize, base: usize| -> Vector3<f64> {
        let mut out = Vector3::zeros();
        for a in 0..3 {
            let f = free[node][off + a];
            if f != HELD {
                out[a] = v[base + f];
            }
        }
        out
    };
    for k in 0..out.x.len() {
        let node = first + k;
        // most nodes: six free dofs numbered in a row, in the identity basis (b v = v)
        let (u, du, w, dw) = if let Some(f) = model.row[node] {
            let six = |v: &[f64], base: usize| -> [Vector3<f64>; 2] {
                let s = &v[base + f..base + f + 6];
                [vector3(&s[..3]), vector3(&s[3..])]
            };
            (six(y, 0), six(ydot, 0), six(y, n), six(ydot, n))
        } else {
            let b = model.basis[node];
            let six = |v: &[f64], base: usize| [get(v, node, 0, base), b * get(v, node, 3, base)];
            (six(y, 0), six(ydot, 0), six(y, n), six(ydot, n))
        };
        out.x[k] = x0[node] + u[0];
        out.c[k] = compose(&u[1], &chart[node]);
        out.dc[k] = u[1];
        out.dc_dot[k] = du[1];
        out.v[k] = w[0];
        out.omega[k] = w[1];
        out.acc[k] = dw[0] - gravity;
        out.alpha[k] = dw[1];
        out.kin[k] = kinematic_rows(model, ydot, node, [&u[1], &du[1], &w[0], &w[1]]);
    }
}

/// The kinematic rows of `node` in its dof basis, `[u̇ − v, bᵀ(H(Δc) Δċ − ω)]`, from its
/// `[Δc, Δċ, v, ω]` (global components) and `ẏ` (its translation rates).
#[inline(always)]
pub(super) fn kinematic_rows(
    model: &BeamModel,
    ydot: &[f64],
    node: usize,
    [dc, dc_dot, v, omega]: [&Vector3<f64>; 4],
) -> [f64; 6] {
    let mut kin = [0.0; 6];
    if let Some(f) = model.row[node] {
        // u̇ − v and H(Δc) Δċ − ω in a row, the basis the identity
        let kin_r = h_matrix(dc) * dc_dot - omega;
        for a in 0..3 {
            kin[a] = ydot[f + a] - v[a];
            kin[3 + a] = kin_r[a];
        }
        return kin;
    }
    let b = model.basis[node];
    let udot = {
        let mut u = Vector3::zeros();
        for a in 0..3 {
            let f = model.free[node][a];
            if f != HELD {
                u[a] = ydot[f];
            }
        }
        u
    };
    let kin_t = udot - v;
    let kin_r = b.transpose() * (h_matrix(dc) * dc_dot - omega);
    for a in 0..3 {
        kin[a] = kin_t[a];
        kin[3 + a] = kin_r[a];
    }
    kin
}
