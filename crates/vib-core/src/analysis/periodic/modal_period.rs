//! The period note of a free motion of several coordinates (spec §3.9):
//! `init` is split into the linear modes at the equilibrium by their
//! shares of the linearised energy, E_k = ½ m_k (η̇_k² + ω_k² η_k²) with
//! m_k = φ_kᵀMφ_k and η_k = φ_kᵀM(q − q0)/m_k (the same for the
//! velocities). Where one mode holds at least 95 % of it, the motion stays
//! near that mode's nonlinear normal mode (its backbone), followed to the
//! orbit of the same energy as `init` (the full equations' T + V above the
//! equilibrium): its period, when it differs from the linear one by more
//! than 1 %, is the note. Where the modes mix, the free motion is not
//! periodic in general; each mode holding at least 5 % is followed to its
//! share of the energy, and where one of their periods differs from the
//! linear by more than 1 %, the note says that the linear periods hold for
//! small amplitudes only, with the worst mode's period.

use nalgebra::{DMatrix, DVector};

use super::backbone::{Family, leading, orbit_at_energy};
use crate::analysis::Equilibrium;
use crate::analysis::free_response::FreeResponse;
use crate::analysis::note::Note;
use crate::mechanics::full_jacobian::FullEquations;
use crate::mechanics::{CompiledSystem, Derived};
use crate::model::Model;
use crate::symbolic::Backend;

/// A mode with at least this share of the initial energy leads the motion.
pub(crate) const DOMINANT_SHARE: f64 = 0.95;
/// A mode with less than this share is left out of a mixed motion's judgement.
const MINOR_SHARE: f64 = 0.05;
/// The period changes by more than this fraction: a note.
const PERIOD_CHANGE: f64 = 0.01;

/// One linear mode's part of the initial state.
struct ModalPart {
    omega_n: f64,
    shape: Vec<f64>,
    /// Its share of the linearised energy.
    share: f64,
    /// φᵀMφ.
    modal_mass: f64,
}

/// The note on the period of a free motion of several coordinates from
/// `init`, where the full equations' period differs from the linear one.
pub(crate) fn modal_period_note(
    model: &Model,
    derived: &Derived,
    equilibria: &[Equilibrium],
    free: &FreeResponse,
) -> Option<Note> {
    let n = model.coords.len();
    if n < 2 {
        return None;
    }
    let equilibrium = equilibria.get(free.equilibrium)?;
    let centre = equilibrium.values.clone();
    let mut system = CompiledSystem::with_backend(derived, model, Backend::Interpreter).ok()?;
    let start = system.initial_state();
    if start.len() != 2 * n || centre.len() != n {
        return None;
    }
    let rest: Vec<f64> = centre
        .iter()
        .copied()
        .chain(std::iter::repeat_n(0.0, n))
        .collect();
    let (_, v_rest) = system.energy(0.0, &rest);
    let mut energy_of = |state: &[f64]| {
        let (t, v) = system.energy(0.0, state);
        t + v - v_rest
    };
    let energy = energy_of(&start);
    if !(energy > 0.0 && energy.is_finite()) {
        return None;
    }
    let parts = modal_parts(equilibrium, &centre, &start)?;
    let (mut equations, _) = FullEquations::conservative(derived, Backend::Native).ok()?;
    if equations.time_dependent {
        return None;
    }
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let saddles: Vec<Vec<f64>> = equilibria
        .iter()
        .filter(|e| !e.requested && e.values != centre)
        .map(|e| e.values.clone())
        .collect();
    // The orbit of mode k at energy `level`: (lead, amplitude, period).
    let mut follow = |k: usize, level: f64| {
        let part: &ModalPart = parts.get(k)?;
        let lead = leading(&part.shape);
        // The linear mode's lead amplitude at that energy: ½ m_k ω² η² = E.
        let eta = (2.0 * level / (part.modal_mass * part.omega_n * part.omega_n)).sqrt();
        let scale = eta * part.shape.get(lead)?.abs();
        let family = Family {
            mode: k + 1,
            omega_n: part.omega_n,
            shape: &part.shape,
            centre: &centre,
            names: &names,
            saddles: &saddles,
        };
        let point = orbit_at_energy(&mut equations, &family, scale, &mut energy_of, level)?;
        Some((lead, point.amplitude, point.period))
    };
    let dominant = (0..parts.len()).max_by(|&a, &b| parts[a].share.total_cmp(&parts[b].share))?;
    let linear_period = |k: usize| 2.0 * std::f64::consts::PI / parts[k].omega_n;
    let changed = |period: f64, linear: f64| (period / linear - 1.0).abs() > PERIOD_CHANGE;
    if parts[dominant].share >= DOMINANT_SHARE {
        let (lead, amplitude, period) = follow(dominant, energy)?;
        let coordinate = model.coords.get(lead)?;
        let linear = linear_period(dominant);
        return changed(period, linear).then(|| Note::NonlinearModalPeriod {
            mode: dominant + 1,
            share: parts[dominant].share,
            coordinate: coordinate.name.clone(),
            amplitude: amplitude / coordinate.unit_scale,
            unit: coordinate.unit.clone(),
            period,
            linear_period: linear,
        });
    }
    let mut shares: Vec<(usize, f64)> = Vec::new();
    let mut worst: Option<(usize, f64, f64)> = None;
    for (k, part) in parts.iter().enumerate() {
        if part.share < MINOR_SHARE {
            continue;
        }
        shares.push((k + 1, part.share));
        let Some((_, _, period)) = follow(k, energy * part.share) else {
            continue;
        };
        let linear = linear_period(k);
        let change = (period / linear - 1.0).abs();
        if worst.is_none_or(|(_, p, l)| change > (p / l - 1.0).abs()) {
            worst = Some((k + 1, period, linear));
        }
    }
    let (mode, period, linear) = worst?;
    changed(period, linear).then_some(Note::NonlinearModesMixed {
        shares,
        mode,
        period,
        linear_period: linear,
    })
}

/// The linear modes' parts of the initial state, or None where the modes
/// are not a real M-orthogonal basis of oscillating modes (complex or
/// rigid-body modes, or shares that do not add up to the linearised energy).
fn modal_parts(equilibrium: &Equilibrium, centre: &[f64], start: &[f64]) -> Option<Vec<ModalPart>> {
    let n = centre.len();
    let matrix = |rows: &[Vec<f64>]| {
        (rows.len() == n && rows.iter().all(|r| r.len() == n))
            .then(|| DMatrix::from_fn(n, n, |i, j| rows[i][j]))
    };
    let mass = matrix(&equilibrium.mass_matrix)?;
    let stiffness = matrix(&equilibrium.stiffness_matrix)?;
    let d = DVector::from_iterator(n, (0..n).map(|j| start[j] - centre[j]));
    let v = DVector::from_iterator(n, (0..n).map(|j| start[n + j]));
    let total = 0.5 * (d.dot(&(&stiffness * &d)) + v.dot(&(&mass * &v)));
    if equilibrium.modes.len() != n || !(total > 0.0 && total.is_finite()) {
        return None;
    }
    let mut parts = Vec::with_capacity(n);
    for mode in &equilibrium.modes {
        let omega_n = mode.omega_n.filter(|w| *w > 0.0 && w.is_finite())?;
        if mode.phase.is_some() || mode.shape.len() != n {
            return None;
        }
        let shape: Vec<f64> = mode.shape.iter().map(|(_, value)| *value).collect();
        let phi = DVector::from_column_slice(&shape);
        let m_phi = &mass * &phi;
        let modal_mass = phi.dot(&m_phi);
        if modal_mass.is_nan() || modal_mass <= 0.0 {
            return None;
        }
        let eta = m_phi.dot(&d) / modal_mass;
        let rate = m_phi.dot(&v) / modal_mass;
        let part = 0.5 * modal_mass * (rate * rate + omega_n * omega_n * eta * eta);
        parts.push(ModalPart {
            omega_n,
            shape,
            share: part / total,
            modal_mass,
        });
    }
    let sum: f64 = parts.iter().map(|p| p.share).sum();
    ((sum - 1.0).abs() <= 1e-6).then_some(parts)
}
