//! The Campbell diagram: the lowest modes' damped frequencies against the spin speed Ω, each
//! speed a separate linearization ([`ModalAnalysis::modes`]); rigid-body modes are left out.
//! Curves join the k-th lowest mode of each speed (no mode tracking across crossings); the
//! synchronous (1×) line f = Ω/2π shows the critical speeds where it meets a forward whirl.

use super::analysis::ModalAnalysis;
use super::classify::{Kind, ModeName};
use super::ModesError;

/// One mode at one speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CampbellPoint {
    /// Spin speed Ω (rad/s).
    pub speed: f64,
    /// Rank among the speed's non-rigid modes (0: the lowest).
    pub rank: usize,
    /// Damped frequency (Hz).
    pub frequency: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Its name.
    pub name: ModeName,
}

/// The `count` lowest non-rigid modes at each of `speeds` (rad/s).
pub fn campbell(
    analysis: &ModalAnalysis,
    speeds: &[f64],
    count: usize,
) -> Result<Vec<CampbellPoint>, ModesError> {
    let mut out = Vec::new();
    for &speed in speeds {
        if !speed.is_finite() {
            return Err(ModesError::Analysis(format!(
                "speed {speed}: not a finite number"
            )));
        }
        let modes = analysis.modes(Some(speed))?;
        out.extend(
            modes
                .modes
                .iter()
                .filter(|m| m.name.kind != Kind::Rigid)
                .take(count)
                .enumerate()
                .map(|(rank, m)| CampbellPoint {
                    speed,
                    rank,
                    frequency: m.mode.frequency(),
                    damping_ratio: m.mode.damping_ratio(),
                    name: m.name,
                }),
        );
    }
    Ok(out)
}
