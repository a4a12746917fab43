//! The notes of an analysis ([`Note`], re-exported as
//! `analysis::driver::Note`): what the linearisation, the equilibrium search
//! and the steady state leave out or cannot decide, each with the data its
//! words need. `describe` words them with a caller's setting names;
//! `report` prints them.

use serde::Serialize;

use super::forced::SteadyNote;
use crate::format::format_number;
use crate::setting::{Naming, Setting};

/// A note of an analysis: what was left out or could not be decided, with
/// its data; a point given to linearise about that is no equilibrium names
/// the setting as a [`Setting::At`] value.
#[derive(Debug, Clone, PartialEq)]
pub enum Note {
    /// Terms that depend on t were left out of the equilibria and the
    /// linearisation; `statements` names the statements they are in
    /// (`potential`, `force x`), in the order kinetic, potential,
    /// dissipation, forces.
    TimeTermsLeftOut {
        /// The statements, as written (`force x`).
        statements: Vec<String>,
    },
    /// Time-dependent terms multiply the coordinates (parametric
    /// excitation), which the linearisation leaves out.
    ParametricLeftOut,
    /// The equilibrium search reached its budget.
    SearchBudget,
    /// The equilibria are not isolated (a coordinate has no restoring
    /// force): one point is reported; `stability_undetermined` when the
    /// analysis gives that point no stability (the exporter does not say).
    NotIsolated {
        /// Whether the note adds that the point's stability is undetermined.
        stability_undetermined: bool,
    },
    /// The mass matrix is singular at an equilibrium (or a requested point),
    /// so its stability is undetermined.
    SingularMass {
        /// True for a point given with `at`, false for a found equilibrium.
        requested: bool,
        /// The 1-based number of the equilibrium or point in the analysis.
        number: usize,
        /// The point, as `describe_point` writes it (`x = 0`).
        point: String,
        /// The coordinates along which it is singular.
        coordinates: Vec<String>,
    },
    /// An equilibrium (or requested point) is stable by gyroscopic
    /// stabilisation although its stiffness matrix is not positive definite.
    GyroscopicStabilisation {
        /// True for a point given with `at`.
        requested: bool,
        /// The 1-based number of the equilibrium or point.
        number: usize,
    },
    /// An equilibrium (or requested point) is stable although its stiffness
    /// matrix is not positive definite, and the gyroscopic part alone would
    /// not hold it: the damping or feedback does.
    VelocityStabilisation {
        /// True for a point given with `at`.
        requested: bool,
        /// The 1-based number of the equilibrium or point.
        number: usize,
    },
    /// The stability conditions were simplified for the declared signs of
    /// the parameters (spec §4: `m*g*l > 0` is `true`, `sqrt(a^2)` is `a`).
    DeclaredSigns,
    /// The linearisation leaves out the Coulomb friction (of a model with
    /// one coordinate whose friction band cannot be given).
    FrictionLeftOut,
    /// The linearisation leaves out the Coulomb friction of a model with
    /// several coordinates; the simulation includes it.
    FrictionLeftOutSimulated,
    /// The linearisation leaves out the Coulomb friction of a model with
    /// constraints, whose simulation refuses it too.
    FrictionLeftOutConstrained,
    /// The linearisation leaves out the Coulomb friction of the one
    /// coordinate; with the friction force F at rest and the stiffness K,
    /// the amplitude falls by 4F/K per cycle and the motion ends within F/K
    /// of the first equilibrium.
    FrictionBand {
        /// The friction force F at rest (N, or the coordinate's force unit).
        force: f64,
        /// The stiffness K at the equilibrium.
        stiffness: f64,
        /// The coordinate's name.
        coordinate: String,
        /// The coordinate's value at the equilibrium (SI).
        rest: f64,
        /// The coordinate's SI unit (empty for a dimensionless one).
        unit: String,
    },
    /// What the steady state of a driven model leaves out or cannot give.
    SteadyState(SteadyNote),
    /// A requested point (described, `θ = 1`) that is not an equilibrium.
    NotAnEquilibrium {
        /// The point, as `describe_point` writes it.
        point: String,
    },
    /// Equilibria on the constraints without a symbolic stability
    /// condition, and why.
    ConstrainedNoCondition {
        /// The equilibria's numbers in the report (from 1).
        numbers: Vec<usize>,
        /// Why (see `constrained_condition::NoCondition`).
        reason: String,
    },
    /// The constraints' gradients are dependent at an equilibrium or point
    /// (rank of Φ_q below m): its stability is undetermined.
    ConstraintsDependent {
        /// A `--at` point rather than an equilibrium.
        requested: bool,
        /// Its number in the report (from 1).
        number: usize,
        /// The point, `x = 0, y = -1`.
        point: String,
    },
    /// A periodic model's point at rest that balances the time-free part of
    /// the residuals but not the time-dependent one at every t (a forcing
    /// drives it): its multipliers are those of the periodic linearisation
    /// about it.
    NotBalancedAtEveryT {
        /// The 1-based number of the equilibrium.
        number: usize,
        /// The point, as `describe_point` writes it.
        point: String,
    },
    /// The Floquet analysis of a point gave no multipliers (§3.7).
    FloquetFailed {
        /// The 1-based number of the equilibrium or point.
        number: usize,
        /// Why, in words.
        reason: String,
    },
    /// The motion from `init` has an amplitude at which the full
    /// equations' period (the backbone's, spec §3.9) differs from the
    /// linear period by more than 1 %.
    NonlinearPeriod {
        /// The coordinate.
        coordinate: String,
        /// Its amplitude max |q − q0|, in its declared unit.
        amplitude: f64,
        /// The declared unit (empty for none).
        unit: String,
        /// The true period (s).
        period: f64,
        /// The linear period 2π/ω_n (s).
        linear_period: f64,
    },
    /// The motion from `init` of a model of several coordinates lies in
    /// one linear mode (at least 95 % of the linearised energy), and that
    /// mode's nonlinear normal mode at the same energy has a period more
    /// than 1 % from the linear one.
    NonlinearModalPeriod {
        /// The mode (1-based).
        mode: usize,
        /// Its share of the linearised initial energy.
        share: f64,
        /// The coordinate that leads the mode.
        coordinate: String,
        /// Its amplitude on the nonlinear normal mode, in its declared unit.
        amplitude: f64,
        /// The declared unit (empty for none).
        unit: String,
        /// The nonlinear normal mode's period (s).
        period: f64,
        /// The linear period 2π/ω_n (s).
        linear_period: f64,
    },
    /// The motion from `init` mixes linear modes, and at their shares of
    /// the energy one mode's nonlinear normal mode has a period more than
    /// 1 % from the linear one: the linear periods hold for small
    /// amplitudes only.
    NonlinearModesMixed {
        /// The modes (1-based) with at least 5 % of the linearised energy, and their shares.
        shares: Vec<(usize, f64)>,
        /// The mode whose period changes most.
        mode: usize,
        /// Its nonlinear normal mode's period at its share of the energy (s).
        period: f64,
        /// Its linear period (s).
        linear_period: f64,
    },
    /// The periodic steady state of the full equations at a driving
    /// frequency differs from the linear one by more than 5 % in amplitude.
    NonlinearSteadyState {
        /// Ω (rad/s).
        omega: f64,
        /// The sweep direction that reached it.
        sweep: Sweep,
        /// Per coordinate: the nonlinear (one) and linear amplitude.
        amplitudes: Vec<SteadyAmplitudes>,
    },
    /// Ω lies inside a hysteresis band of the full equations: sweeping up
    /// and sweeping down reach two different stable periodic states there.
    NonlinearSteadyStateBistable {
        /// Ω (rad/s).
        omega: f64,
        /// Per coordinate: the amplitude reached sweeping up, then down,
        /// and the linear one.
        amplitudes: Vec<SteadyAmplitudes>,
    },
    /// The only periodic orbit of the full equations found at Ω is unstable
    /// (a period doubling or Neimark–Sacker point lies before it).
    NonlinearSteadyStateUnstable {
        /// Ω (rad/s).
        omega: f64,
        /// Per coordinate: the unstable orbit's amplitude and the linear one.
        amplitudes: Vec<SteadyAmplitudes>,
    },
    /// The check of the driven steady state against the full equations
    /// gave up: neither the continuation up from low frequency nor the one
    /// down from high frequency reached Ω within its budget of points
    /// without a fold.
    NonlinearSteadyStateUnchecked {
        /// Ω (rad/s).
        omega: f64,
        /// The budget of continuation points.
        points: usize,
    },
}

/// Which way a sweep of the forcing frequency went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sweep {
    /// Up from below the lowest resonance.
    Up,
    /// Down from above the highest resonance.
    Down,
}

/// One coordinate's steady-state amplitudes, in its declared unit.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyAmplitudes {
    /// The coordinate.
    pub name: String,
    /// The full equations' amplitudes (one state, or the states reached
    /// sweeping up and down).
    pub nonlinear: Vec<f64>,
    /// The linear amplitude.
    pub linear: f64,
    /// The declared unit (empty for none).
    pub unit: String,
}

impl Note {
    /// The note, with the setting it names spelled by `name` (`Display` uses
    /// the library's names, `cli` its flags).
    pub fn describe(&self, name: Naming) -> String {
        let label = |requested: bool| if requested { "point" } else { "equilibrium" };
        match self {
            Note::TimeTermsLeftOut { statements } => format!(
                "the terms of {} that depend on t are left out of the equilibria and the linearisation",
                statements
                    .iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Note::ParametricLeftOut => "some time-dependent terms multiply the coordinates \
                 (parametric excitation): that is no harmonic forcing, and the linearisation \
                 leaves it out"
                .to_string(),
            Note::SearchBudget => "the equilibrium search reached its budget: there may be \
                 equilibria it did not find"
                .to_string(),
            Note::NotIsolated {
                stability_undetermined,
            } => format!(
                "the equilibria are not isolated (a coordinate has no restoring force): one \
                 point is reported{}",
                if *stability_undetermined {
                    ", its stability undetermined"
                } else {
                    ""
                }
            ),
            Note::SingularMass {
                requested,
                number,
                point,
                coordinates,
            } => format!(
                "the mass matrix is singular at {} {number} ({point}): the coordinates are \
                 singular there along {}, so its stability is undetermined",
                label(*requested),
                coordinates.join(", ")
            ),
            Note::GyroscopicStabilisation { requested, number } => format!(
                "{} {number} is stable by gyroscopic stabilisation: its stiffness matrix is not \
                 positive definite, the gyroscopic terms keep the motion bounded",
                label(*requested)
            ),
            Note::VelocityStabilisation { requested, number } => format!(
                "{} {number} is stable although its stiffness matrix is not positive definite: \
                 the velocity-dependent forces (damping, feedback) stabilise it",
                label(*requested)
            ),
            Note::DeclaredSigns => "the conditions are simplified for the declared signs of the \
                parameters (a parameter declared positive is taken as positive)"
                .to_string(),
            Note::FrictionLeftOut => FRICTION_LEFT_OUT.to_string(),
            Note::FrictionLeftOutConstrained => format!(
                "{FRICTION_LEFT_OUT}; with constraints `simulate` cannot include it either (eliminate the constraint by hand to simulate the friction)"
            ),
            Note::FrictionLeftOutSimulated => {
                format!("{FRICTION_LEFT_OUT}; the simulation includes it")
            }
            Note::FrictionBand {
                force,
                stiffness,
                coordinate,
                rest,
                unit,
            } => {
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                format!(
                    "{FRICTION_LEFT_OUT}: with the friction force F = {}{} at rest the amplitude \
                     falls by 4F/K = {}{unit} per cycle, and the motion ends within |{coordinate} \
                     - {}| <= F/K = {}{unit}",
                    format_number(*force),
                    force_unit(unit.trim()),
                    format_number(4.0 * force / stiffness),
                    format_number(*rest),
                    format_number(force / stiffness),
                )
            }
            Note::SteadyState(note) => note.to_string(),
            Note::ConstrainedNoCondition { numbers, reason } => format!(
                "no symbolic stability condition at equilibri{} {}: {reason}",
                if numbers.len() == 1 { "um" } else { "a" },
                numbers
                    .iter()
                    .map(|n| n.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Note::ConstraintsDependent {
                requested,
                number,
                point,
            } => format!(
                "the constraints are dependent at {} {number} ({point}): the rank of their \
                 gradients is below their number, so the tangent space and the multipliers are \
                 not determined and its stability is undetermined",
                label(*requested)
            ),
            Note::NotBalancedAtEveryT { number, point } => format!(
                "the time-dependent terms do not vanish at equilibrium {number} ({point}) at \
                 every t: a forcing drives it, so it is no equilibrium of the periodic model; \
                 its multipliers are those of the periodic linearisation about it (they decide \
                 the stability of the periodic response where the equations are linear in the \
                 coordinates), and no steady state is computed"
            ),
            Note::FloquetFailed { number, reason } => format!(
                "no Floquet multipliers at equilibrium {number}, its stability undetermined: \
                 {reason}"
            ),
            Note::NonlinearPeriod {
                coordinate,
                amplitude,
                unit,
                period,
                linear_period,
            } => {
                let change = (period / linear_period - 1.0) * 100.0;
                format!(
                    "the motion from `init` reaches the amplitude {coordinate} = {}{}, where the \
                     full equations' period is {} s, {} % {} than the linear period {} s (the \
                     backbone there; `vib backbone`)",
                    format_number(*amplitude),
                    with_space(unit),
                    format_number(*period),
                    format_number(change.abs()),
                    if change > 0.0 { "longer" } else { "shorter" },
                    format_number(*linear_period)
                )
            }
            Note::NonlinearModalPeriod {
                mode,
                share,
                coordinate,
                amplitude,
                unit,
                period,
                linear_period,
            } => format!(
                "the motion from `init` lies in mode {mode} ({} % of its linearised energy) and \
                 reaches the amplitude {coordinate} = {}{}, where that mode's nonlinear normal \
                 mode has the period {} s, {} (the backbone at the same energy; `vib backbone \
                 --mode {mode}`)",
                format_number(100.0 * share),
                format_number(*amplitude),
                with_space(unit),
                format_number(*period),
                period_change(*period, *linear_period)
            ),
            Note::NonlinearModesMixed {
                shares,
                mode,
                period,
                linear_period,
            } => format!(
                "the motion from `init` mixes modes {} of its linearised energy: the free motion of the full equations \
                 is not periodic in general, and the linear periods hold for small amplitudes \
                 only; at its share of the energy mode {mode}'s nonlinear normal mode has the \
                 period {} s, {} (`vib backbone --mode {mode}`)",
                join_and(
                    &shares
                        .iter()
                        .map(|(k, share)| format!("{k} ({} %)", format_number(100.0 * share)))
                        .collect::<Vec<_>>()
                ),
                format_number(*period),
                period_change(*period, *linear_period)
            ),
            Note::NonlinearSteadyState {
                omega,
                sweep,
                amplitudes,
            } => format!(
                "the periodic steady state of the full equations at Ω = {} rad/s differs from \
                 the linear one by more than 5 %: {}, reached sweeping Ω {} \
                 (`vib frf --nonlinear` follows every branch)",
                format_number(*omega),
                list_amplitudes(amplitudes, None),
                match sweep {
                    Sweep::Up => "up from low frequency",
                    Sweep::Down => "down from high frequency",
                }
            ),
            Note::NonlinearSteadyStateBistable { omega, amplitudes } => format!(
                "Ω = {} rad/s lies inside a hysteresis band of the full equations: two stable \
                 periodic steady states, {} sweeping Ω up from low frequency and {} sweeping \
                 down from high frequency ({}); which one the motion settles on depends on \
                 its start (`vib frf --nonlinear` follows every branch)",
                format_number(*omega),
                list_amplitudes(amplitudes, Some(0)),
                list_amplitudes(amplitudes, Some(1)),
                amplitudes
                    .iter()
                    .map(|a| format!("linear {}{}", format_number(a.linear), with_space(&a.unit)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Note::NonlinearSteadyStateUnstable { omega, amplitudes } => format!(
                "the periodic orbit of the full equations at Ω = {} rad/s that a sweep reaches \
                 is unstable: {}; the steady motion there is not periodic with the forcing's \
                 period (`vib frf --nonlinear` locates the period doubling or Neimark–Sacker \
                 point)",
                format_number(*omega),
                list_amplitudes(amplitudes, None)
            ),
            Note::NonlinearSteadyStateUnchecked { omega, points } => format!(
                "the steady state at Ω = {} rad/s is not checked against the full equations: \
                 neither sweeping Ω up from low frequency nor down from high frequency reached \
                 it before a fold (at most {points} orbits each; `vib frf --nonlinear` follows \
                 every branch)",
                format_number(*omega)
            ),
            Note::NotAnEquilibrium { point } => format!(
                "the point {point} given with {} is not an equilibrium: the linearisation there \
                 ignores the static force",
                name(Setting::At)
            ),
        }
    }

    /// Whether the note's library wording contains `pattern`.
    pub fn contains(&self, pattern: &str) -> bool {
        self.to_string().contains(pattern)
    }
}

/// `x = 0.63523 m (linear 2 m), ...`; with `only`, that state's value
/// alone, without the linear one.
fn list_amplitudes(amplitudes: &[SteadyAmplitudes], only: Option<usize>) -> String {
    amplitudes
        .iter()
        .map(|a| {
            let u = with_space(&a.unit);
            let value = |k: usize| format_number(a.nonlinear.get(k).copied().unwrap_or(f64::NAN));
            match only {
                Some(k) => format!("{} = {}{u}", a.name, value(k)),
                None => format!(
                    "{} = {}{u} (linear {}{u})",
                    a.name,
                    value(0),
                    format_number(a.linear)
                ),
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// `a, b and c`.
fn join_and(items: &[String]) -> String {
    match items.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => items.join(""),
    }
}

/// `2.3 % longer than the linear period 2.0061 s`.
fn period_change(period: f64, linear_period: f64) -> String {
    let change = (period / linear_period - 1.0) * 100.0;
    format!(
        "{} % {} than the linear period {} s",
        format_number(change.abs()),
        if change > 0.0 { "longer" } else { "shorter" },
        format_number(linear_period)
    )
}

fn with_space(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

const FRICTION_LEFT_OUT: &str = "the linearisation leaves out the Coulomb friction (`sign` terms)";

impl std::fmt::Display for Note {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(Setting::name))
    }
}

/// Serialized in the library's wording (`report` renders the flags).
impl Serialize for Note {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.to_string())
    }
}

/// The unit of a generalized force on a coordinate in `coordinate_unit`
/// (SI): N on m, N*m on rad, with its leading space; none without units.
fn force_unit(coordinate_unit: &str) -> String {
    match coordinate_unit {
        "" => String::new(),
        "m" => " N".to_string(),
        "rad" => " N*m".to_string(),
        other => format!(" J/{other}"),
    }
}
