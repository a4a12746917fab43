//! The frequency sweep of `vib frf`: a unit force on one coordinate or the
//! model's own forcing with its frequency parameter swept, one complex
//! solve per frequency, with the peaks and antiresonances of each output.

use super::*;
use crate::analysis::constrained_follow::FollowedConstraints;
use crate::analysis::point::AnalyzeError;
use crate::analysis::{Named, Stability};
use crate::mechanics::forcing::harmonic_forcing;
use crate::mechanics::{Derived, MechanicsError};
use crate::model::Model;
use crate::setting::{Naming, Setting};
use crate::symbolic::Tape;
use num_complex::Complex64;
use serde::Serialize;

/// What drives a frequency sweep.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// A unit harmonic generalized force on this coordinate (the receptance).
    Input(usize),
    /// The model's own harmonic forcing, with this parameter (by index)
    /// swept; its frequency is the forcing's Ω, its amplitude follows it.
    Parameter(usize),
}

/// `vib frf` (spec §3.6, §4.1 `frf --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrequencySweep {
    /// The equilibrium linearised about, by coordinate.
    pub equilibrium: Named<f64>,
    /// The coordinate of `--input`.
    pub input: Option<String>,
    /// The parameter of `--param`.
    pub parameter: Option<String>,
    /// One row per frequency (the output coordinates are its columns).
    pub rows: ResponseTable,
    /// Resonance peaks, by output then frequency.
    pub peaks: Vec<Peak>,
    /// Antiresonances, by output then frequency.
    pub antiresonances: Vec<Antiresonance>,
    /// Index of the equilibrium among the model's.
    #[serde(skip)]
    pub equilibrium_index: usize,
    /// What the sweep leaves out or assumes.
    #[serde(skip)]
    pub notes: Vec<String>,
}

impl FrequencySweep {
    /// The output coordinates, in order.
    pub fn outputs(&self) -> &[String] {
        self.rows.outputs()
    }
}

/// Why a frequency sweep could not be made. The usage errors name the
/// settings they are about as [`Setting`]s (`param`, `input`, `omega`);
/// [`SweepFailure::describe`] spells them as the caller names them. The
/// failures of an earlier stage carry its error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepFailure {
    /// [`Drive::Parameter`] names no parameter of the derived model (usage).
    #[error("'{name}' is not a parameter")]
    NotAParameter {
        /// The index given.
        index: usize,
        /// The model's parameter of that index (empty when it has none).
        name: String,
    },
    /// The time terms multiply a coordinate: no harmonic forcing to sweep (usage).
    #[error("{}", self.describe(Setting::name))]
    Parametric,
    /// The model has no harmonic forcing to sweep with a parameter (usage).
    #[error("{}", self.describe(Setting::name))]
    NoHarmonicForcing,
    /// The swept parameter is not a frequency of the forcing (usage).
    #[error("{}", self.describe(Setting::name))]
    NotAFrequency {
        /// The parameter's name.
        name: String,
        /// The forcing's frequencies, as printed.
        frequencies: Vec<String>,
        /// A parameter among them, for a did-you-mean.
        suggestion: Option<String>,
    },
    /// No equilibrium is stable (exit status 1).
    #[error("no equilibrium is stable: there is no steady-state response to sweep")]
    NoStableEquilibrium,
    /// The model's equations could not be derived (a caller's
    /// [`crate::mechanics::derive`] before the sweep; `cli` reports it so).
    #[error("{0}")]
    Derive(#[source] MechanicsError),
    /// The analysis of the model failed.
    #[error("{0}")]
    Analyze(#[from] AnalyzeError),
    /// The linearisation at the stable equilibrium has a non-finite entry.
    #[error("the linearisation is not finite")]
    NonFiniteLinearisation,
    /// The forcing depends on a symbol that has no value.
    #[error("the forcing depends on '{symbol}'")]
    UnboundForcing {
        /// The symbol's name.
        symbol: String,
    },
    /// The equilibrium on the constraints, followed in the swept parameter,
    /// was lost (Newton's method did not converge, or the constraints are
    /// dependent there).
    #[error(
        "the equilibrium on the constraints was not found again at {name} = {value}: the response there and beyond is not computed; sweep a shorter range"
    )]
    ConstrainedEquilibriumLost {
        /// The parameter's name.
        name: String,
        /// Its value (SI).
        value: f64,
    },
}

impl SweepFailure {
    /// Whether the failure is a usage error (exit status 2).
    pub fn is_usage(&self) -> bool {
        matches!(
            self,
            SweepFailure::NotAParameter { .. }
                | SweepFailure::Parametric
                | SweepFailure::NoHarmonicForcing
                | SweepFailure::NotAFrequency { .. }
        )
    }

    /// The message, with each setting it names spelled by `name` (`Display`
    /// uses the library's names, `cli` its flags).
    pub fn describe(&self, name: Naming) -> String {
        let use_input = format!(
            "use {} NAME {} START:STOP:STEP",
            name(Setting::Input),
            name(Setting::Omega)
        );
        match self {
            SweepFailure::Parametric => format!(
                "the model's time terms multiply a coordinate (parametric excitation): it has \
                 no harmonic forcing to sweep; {use_input}"
            ),
            SweepFailure::NoHarmonicForcing => format!(
                "the model has no harmonic forcing (a*cos(Ω*t) + b*sin(Ω*t)) to sweep with {}; \
                 {use_input}",
                name(Setting::Param)
            ),
            SweepFailure::NotAFrequency {
                name: parameter,
                frequencies,
                suggestion,
            } => format!(
                "{}: '{parameter}' is not a frequency of the forcing (its frequencies are {}){}",
                name(Setting::Param),
                frequencies.join(", "),
                suggestion
                    .as_ref()
                    .map(|f| format!("; did you mean '{f}'?"))
                    .unwrap_or_default()
            ),
            other => other.to_string(),
        }
    }
}

/// Evaluates the harmonic loads of a driving parameter at each of its values.
struct ParameterDrive {
    forcing: Tape,
    matrices: Option<Tape>,
    scratch: Vec<f64>,
    matrix_scratch: Vec<f64>,
    values: Vec<f64>,
    matrix_values: Vec<f64>,
    point: Vec<f64>,
    /// With constraints, where the linearisation follows the parameter:
    /// the equilibrium on them solved again at each value.
    followed: Option<FollowedConstraints>,
    /// The first value where the followed equilibrium was not found.
    lost: Option<f64>,
}

impl ParameterDrive {
    /// Ω and F at parameter value `p` (and M, C, K into `system` where they
    /// depend on it).
    fn load(&mut self, p: f64, system: &mut DynamicStiffness, force: &mut [Complex64]) -> f64 {
        // The coordinates' loads; a constrained system's further unknowns
        // (the multipliers' amplitudes) keep their zero right-hand sides.
        let n = self.point.len();
        self.forcing.eval(&[p], &mut self.scratch, &mut self.values);
        for (i, f) in force.iter_mut().enumerate().take(n) {
            *f = complex_amplitude(self.values[1 + i], self.values[1 + n + i]);
        }
        if let Some(matrices) = &self.matrices {
            let mut inputs = self.point.clone();
            inputs.push(p);
            matrices.eval(&inputs, &mut self.matrix_scratch, &mut self.matrix_values);
            let nn = n * n;
            let (mass, rest) = self.matrix_values.split_at(nn);
            let (damping, stiffness) = rest.split_at(nn);
            system.set_matrices(mass, damping, stiffness);
        }
        if let Some(followed) = &mut self.followed {
            match followed.augmented_at(p) {
                Some((_, mass, damping, stiffness)) => {
                    system.set_matrices(&mass, &damping, &stiffness)
                }
                None => {
                    self.lost.get_or_insert(p);
                }
            }
        }
        self.values[0]
    }
}

/// The frequency response of the linearisation at the first stable
/// equilibrium at each of `values` (Ω in rad/s for an input, the
/// parameter's SI value for a parameter), for `output` or every coordinate.
pub fn frequency_sweep(
    model: &Model,
    derived: &mut Derived,
    drive: &Drive,
    values: &[f64],
    output: Option<usize>,
) -> Result<FrequencySweep, SweepFailure> {
    let constrained = !model.constraints.is_empty();
    let analysis = crate::analysis::analyze_derived(model, derived, &[])?;
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let n = names.len();
    let index = analysis
        .equilibria
        .iter()
        .position(|e| {
            matches!(
                e.stability,
                Stability::Stable | Stability::AsymptoticallyStable
            )
        })
        .ok_or(SweepFailure::NoStableEquilibrium)?;
    let e = &analysis.equilibria[index];
    // With constraints: the augmented system on the constraints (§3.8),
    // whose first n unknowns are the coordinates' amplitudes.
    let mut system = if constrained {
        let (size, mass, damping, stiffness) = crate::analysis::constrained::augmented_matrices(e)
            .ok_or(SweepFailure::NonFiniteLinearisation)?;
        DynamicStiffness::new(size, mass, damping, stiffness)
    } else {
        DynamicStiffness::from_rows(&e.mass_matrix, &e.damping_matrix, &e.stiffness_matrix)
    }
    .ok_or(SweepFailure::NonFiniteLinearisation)?;
    let unknowns = system.n();
    let undamped = e.damping_matrix.iter().flatten().all(|&c| c == 0.0);
    let mut notes = Vec::new();
    let multipliers: Option<Vec<f64>> = e
        .constraint_data
        .as_ref()
        .map(|c| c.multipliers.iter().map(|(_, l)| *l).collect());
    let mut parameter_drive = match drive {
        Drive::Input(_) => None,
        Drive::Parameter(p) => Some(parameter_drive(
            model,
            derived,
            *p,
            (&e.values, multipliers.as_deref()),
            &mut notes,
        )?),
    };
    let outputs: Vec<usize> = match output {
        Some(j) => vec![j],
        None => (0..n).collect(),
    };
    let mut force = vec![Complex64::new(0.0, 0.0); unknowns];
    if let Drive::Input(j) = drive
        && let Some(f) = force.get_mut(*j)
    {
        *f = Complex64::new(1.0, 0.0);
    }
    let mut x = vec![Complex64::new(0.0, 0.0); unknowns];
    // arg F_r of the last force seen: a force that does not change with
    // the frequency (a unit input, or an amplitude that does not follow
    // the parameter) is measured once.
    let mut reference: Option<(Vec<Complex64>, f64)> = None;
    // The exact response at one value: Some((X, arg F_r)) unless singular.
    let mut respond = |value: f64, x: &mut [Complex64]| -> Option<f64> {
        let omega = match parameter_drive.as_mut() {
            Some(d) => d.load(value, &mut system, &mut force),
            None => value,
        };
        if !system.solve(omega, &force, x) {
            return None;
        }
        Some(match &mut reference {
            Some((last, phase)) if same_bits(last, &force) => *phase,
            slot => {
                let phase = reference_phase(&force);
                *slot = Some((force.clone(), phase));
                phase
            }
        })
    };
    let output_names = outputs.iter().map(|&j| names[j].clone()).collect();
    let mut rows = ResponseTable::new(output_names, values.len());
    for &value in values {
        let reference = respond(value, &mut x);
        rows.push(
            value,
            outputs.iter().map(|&j| match (reference, x.get(j)) {
                (Some(r), Some(&xj)) => {
                    let amplitude = xj.norm();
                    (amplitude, phase_lag_of(r, xj, amplitude))
                }
                _ => (f64::INFINITY, f64::NAN),
            }),
        );
    }
    let mut peaks = Vec::new();
    let mut antiresonances = Vec::new();
    for (k, &j) in outputs.iter().enumerate() {
        let mut exact = |value: f64| respond(value, &mut x).map(|_| x[j].norm());
        let (mut p, a) = peaks_of(&names[j], values, rows.amplitude(k), &mut exact);
        if undamped {
            // Without damping a resonance is unbounded and has no width.
            for peak in &mut p {
                peak.amplitude = f64::INFINITY;
                peak.bandwidth = Some(0.0);
                peak.zeta = Some(0.0);
                peak.half_power = Some((peak.omega, peak.omega));
            }
        }
        peaks.extend(p);
        antiresonances.extend(a);
    }
    if let Some(value) = parameter_drive.as_ref().and_then(|d| d.lost) {
        return Err(SweepFailure::ConstrainedEquilibriumLost {
            name: match drive {
                Drive::Parameter(p) => model.params.get(*p).map(|p| p.name.clone()),
                Drive::Input(_) => None,
            }
            .unwrap_or_default(),
            value,
        });
    }
    Ok(FrequencySweep {
        equilibrium: names
            .iter()
            .zip(&e.values)
            .map(|(name, v)| (name.clone(), *v + 0.0))
            .collect(),
        input: match drive {
            Drive::Input(j) => names.get(*j).cloned(),
            Drive::Parameter(_) => None,
        },
        parameter: match drive {
            Drive::Parameter(p) => model.params.get(*p).map(|p| p.name.clone()),
            Drive::Input(_) => None,
        },
        rows,
        peaks,
        antiresonances,
        equilibrium_index: index,
        notes,
    })
}

/// True when `a` and `b` hold the same numbers bit for bit (so that arg F
/// is the same: −0 and 0 differ there).
fn same_bits(a: &[Complex64], b: &[Complex64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits())
}

/// The forcing of the model as a function of parameter `p`: the harmonic
/// component whose Ω depends on it, compiled once (no re-derivation per
/// value); M, C, K compiled too where they depend on it.
fn parameter_drive(
    model: &Model,
    derived: &mut Derived,
    p: usize,
    (point, multipliers): (&[f64], Option<&[f64]>),
    notes: &mut Vec<String>,
) -> Result<ParameterDrive, SweepFailure> {
    let name = model
        .params
        .get(p)
        .map(|p| p.name.clone())
        .unwrap_or_default();
    let symbol = *derived
        .params
        .get(p)
        .ok_or_else(|| SweepFailure::NotAParameter {
            index: p,
            name: name.clone(),
        })?;
    let equations: Vec<_> = derived.derivations.iter().map(|d| d.equation).collect();
    let forcing = harmonic_forcing(&mut derived.store, &equations, point);
    if forcing.parametric {
        return Err(SweepFailure::Parametric);
    }
    if forcing.components.is_empty() {
        return Err(SweepFailure::NoHarmonicForcing);
    }
    let store = &derived.store;
    let (driven, others): (Vec<_>, Vec<_>) = forcing
        .components
        .iter()
        .partition(|c| store.depends_on(c.omega, symbol));
    let Some(component) = driven.first() else {
        let frequencies: Vec<String> = forcing
            .components
            .iter()
            .map(|c| store.text(c.omega))
            .collect();
        let suggestion = frequencies.iter().find_map(|f| {
            model
                .params
                .iter()
                .find(|p| p.name == *f)
                .map(|p| p.name.clone())
        });
        return Err(SweepFailure::NotAFrequency {
            name,
            frequencies,
            suggestion,
        });
    };
    if driven.len() > 1 || !others.is_empty() {
        notes.push(format!(
            "only the forcing at Ω = {} is swept; the forcing at {} is left out",
            store.text(component.omega),
            driven
                .iter()
                .skip(1)
                .chain(&others)
                .map(|c| format!("Ω = {}", store.text(c.omega)))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if forcing.unrecognised {
        notes.push("terms in t that are no a*cos(Ω*t) + b*sin(Ω*t) are left out".to_string());
    }
    let mut outputs = vec![component.omega];
    outputs.extend(&component.cos);
    outputs.extend(&component.sin);
    let unbound = |e: crate::symbolic::UnboundSymbol| SweepFailure::UnboundForcing { symbol: e.0 };
    let forcing_tape = Tape::compile(store, &outputs, &[symbol]).map_err(unbound)?;
    let lin = derived.linearize();
    let store = &derived.store;
    let mut matrices: Vec<_> = lin.mass.clone();
    matrices.extend(&lin.damping);
    matrices.extend(&lin.stiffness);
    let moves = lin.residual.iter().any(|&g| store.depends_on(g, symbol));
    let constraints_move = derived
        .constraints
        .phi
        .iter()
        .chain(&derived.constraints.gradient)
        .chain(&derived.constraints.hessians)
        .any(|&g| store.depends_on(g, symbol));
    let changes = matrices.iter().any(|&m| store.depends_on(m, symbol));
    if let Some(lambda) = multipliers
        && (moves || changes || constraints_move)
    {
        // On the constraints even a fixed point has multipliers that follow
        // the parameter: solve the equilibrium again at each value.
        if moves || constraints_move {
            notes.push(format!(
                "the equilibrium on the constraints depends on '{name}': it is solved again at each value, followed from its rest at the model's value"
            ));
        }
        let followed = FollowedConstraints::new(derived, symbol, point, lambda).map_err(unbound)?;
        let n = point.len();
        return Ok(ParameterDrive {
            scratch: forcing_tape.scratch(),
            values: vec![0.0; 1 + 2 * n],
            forcing: forcing_tape,
            matrix_scratch: Vec::new(),
            matrix_values: Vec::new(),
            matrices: None,
            point: point.to_vec(),
            followed: Some(followed),
            lost: None,
        });
    }
    let matrix_tape = if changes {
        let mut inputs: Vec<_> = derived.coordinates.iter().map(|c| c[0]).collect();
        inputs.push(symbol);
        Some(Tape::compile(store, &matrices, &inputs).map_err(unbound)?)
    } else {
        None
    };
    if moves {
        notes.push(format!(
            "the equilibrium depends on '{name}': the linearisation is taken at the equilibrium for its value in the model"
        ));
    }
    let n = point.len();
    Ok(ParameterDrive {
        scratch: forcing_tape.scratch(),
        values: vec![0.0; 1 + 2 * n],
        forcing: forcing_tape,
        matrix_scratch: matrix_tape.as_ref().map(Tape::scratch).unwrap_or_default(),
        matrix_values: vec![0.0; 3 * n * n],
        matrices: matrix_tape,
        point: point.to_vec(),
        followed: None,
        lost: None,
    })
}
