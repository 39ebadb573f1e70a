//! Checks of the parts for multibody models, each on its own: frames, spring matrices, time
//! laws, revolute drives and initial conditions. Their stations are resolved in
//! [`attach`](super::attach).

use super::error::{Checked, Fault};
use super::matrix::semidefinite;
use super::parts::{Initial, RevoluteDrive, Spin};
use super::schema::{FrameEntry, InitialEntry, RevoluteEntry, SpringMatrix, TimeEntry};
use crate::time_law::{Shape, TimeLaw};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// A unit vector from `v`, or a fault at `key` for the zero vector.
pub(crate) fn unit(key: &str, v: [f64; 3]) -> Checked<Vector3<f64>> {
    let v = Vector3::from(v);
    if v.norm() == 0.0 {
        return Err(Fault::new(key, "must not be the zero vector"));
    }
    Ok(v.normalize())
}

/// The frame of `frame = { x1, x2 }` (x2 made normal to x1), or the identity.
pub(crate) fn frame(key: &str, f: Option<&FrameEntry>) -> Checked<Matrix3<f64>> {
    let Some(f) = f else {
        return Ok(Matrix3::identity());
    };
    let x1 = unit(&format!("{key}.x1"), f.x1)?;
    let x2 = Vector3::from(f.x2);
    let normal = x2 - x1 * x1.dot(&x2);
    if normal.norm() <= 1e-6 * x2.norm() || x2.norm() == 0.0 {
        return Err(Fault::new(
            format!("{key}.x2"),
            "must not be zero or parallel to x1",
        ));
    }
    let x2 = normal.normalize();
    Ok(Matrix3::from_columns(&[x1, x2, x1.cross(&x2)]))
}

/// A spring's stiffness or damping: six diagonal values ≥ 0, or a symmetric positive
/// semi-definite 6×6 (numbers are finite: the file's NaN and infinities are refused first).
pub(crate) fn spring_matrix(key: &str, m: &SpringMatrix, what: &str) -> Checked<Matrix6<f64>> {
    match m {
        SpringMatrix::Diagonal(d) => {
            if let Some(j) = d.iter().position(|v| *v < 0.0) {
                return Err(Fault::new(
                    key,
                    format!("entry {} must be ≥ 0, got {}", j + 1, d[j]),
                ));
            }
            Ok(Matrix6::from_diagonal(&nalgebra::Vector6::from(*d)))
        }
        SpringMatrix::Full(rows) => semidefinite(key, rows, what, "its energy"),
    }
}

/// A time law: at most one of `sine`, `table` (none: 1 inside the window), `from < until`,
/// a table with one value per time and strictly increasing times, a frequency ≥ 0.
pub(crate) fn time_law(key: &str, t: &TimeEntry) -> Checked<TimeLaw> {
    let shape = match (&t.sine, &t.table) {
        (Some(_), Some(_)) => {
            return Err(Fault::new(
                format!("{key}.table"),
                "give `sine` or `table`, not both",
            ))
        }
        (None, None) => Shape::Constant,
        (Some(s), None) => {
            if s.frequency < 0.0 {
                return Err(Fault::new(
                    format!("{key}.sine.frequency"),
                    format!("must be ≥ 0 (Hz), got {}", s.frequency),
                ));
            }
            Shape::Sine {
                amplitude: s.amplitude,
                frequency: s.frequency,
                phase: s.phase_deg.to_radians(),
                offset: s.offset,
            }
        }
        (None, Some(table)) => {
            super::validate::table(
                (&format!("{key}.table.t"), "time", &table.t),
                (&format!("{key}.table.value"), "value", table.value.len()),
            )?;
            Shape::Table {
                t: table.t.clone(),
                v: table.value.clone(),
            }
        }
    };
    let from = t.from.unwrap_or(f64::NEG_INFINITY);
    let until = t.until.unwrap_or(f64::INFINITY);
    if until <= from {
        return Err(Fault::new(
            format!("{key}.until"),
            format!("must be after `from` ({from}), got {until}"),
        ));
    }
    Ok(TimeLaw::new(shape, from, until))
}

/// The optional time law at `key`.
pub(crate) fn optional_time_law(key: &str, t: Option<&TimeEntry>) -> Checked<Option<TimeLaw>> {
    t.map(|t| time_law(key, t)).transpose()
}

/// A revolute joint's axis, drive and time law (its station is resolved by the caller).
pub(crate) fn revolute_drive(
    key: &str,
    r: &RevoluteEntry,
) -> Checked<([f64; 3], RevoluteDrive, Option<TimeLaw>)> {
    let axis = unit(&format!("{key}.axis"), r.axis)?;
    let drive = match (r.speed, r.torque) {
        (Some(_), Some(_)) => {
            return Err(Fault::new(
                format!("{key}.torque"),
                "a revolute is driven by `speed` or by `torque`, not both",
            ))
        }
        (Some(w), None) => RevoluteDrive::Speed(w),
        (None, Some(m)) => RevoluteDrive::Torque(m),
        (None, None) => {
            if r.time.is_some() {
                return Err(Fault::new(
                    format!("{key}.time"),
                    "a time law scales `speed` or `torque`: a free revolute has neither",
                ));
            }
            RevoluteDrive::Free
        }
    };
    let time = optional_time_law(&format!("{key}.time"), r.time.as_ref())?;
    Ok((axis.into(), drive, time))
}

/// `[initial]`: a spin needs a nonzero axis.
pub(crate) fn initial(i: Option<&InitialEntry>) -> Checked<Initial> {
    let Some(i) = i else {
        return Ok(Initial::default());
    };
    let spin = match &i.spin {
        Some(s) => Some(Spin {
            axis: unit("initial.spin.axis", s.axis)?.into(),
            rate: s.rate,
            point: s.point,
        }),
        None => None,
    };
    Ok(Initial {
        static_equilibrium: i.static_equilibrium,
        velocity: i.velocity,
        spin,
    })
}
