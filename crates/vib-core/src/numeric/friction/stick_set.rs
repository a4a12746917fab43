//! The consistent stick set of the contacts that are at zero relative
//! velocity at one instant: a box-constrained linear complementarity
//! problem. With ẇ = W σ + r over those contacts (σ_k the sign of contact
//! k, set-valued in [−1, 1] at w_k = 0), each contact either sticks (ẇ_k =
//! 0 with |σ_k| ≤ 1) or slips (σ_k = s = ±1 with s·ẇ_k ≥ 0, leaving zero in
//! the direction s). For Coulomb friction −W = C M⁻¹ Cᵀ diag(F) is a
//! P-matrix and the answer is unique.
//!
//! One or two contacts: all 3^z assignments are tried. More: an active-set
//! search from "all stuck" that switches the worst violator each round
//! (bounded, no assignment visited twice), with the enumeration as the
//! fallback for up to [`ENUMERATE_LIMIT`] contacts. Among consistent
//! assignments, the one with the most stuck contacts wins (ties at a
//! boundary stick); with none consistent, the least inconsistent one.

use crate::numeric::mechanical::{ContactMode, solve_dense};

/// Up to this many contacts the fallback tries every assignment (3^8 = 6561).
pub(crate) const ENUMERATE_LIMIT: usize = 8;
/// s·ẇ down to this fraction of the problem's scale counts as leaving zero
/// (the tangent case of a contact released exactly at its limit).
const DEPARTURE_TOLERANCE: f64 = 1e-9;

/// ẇ = W σ + r over z contacts at zero relative velocity.
pub(crate) struct StickProblem<'a> {
    /// W, row-major z×z.
    pub w: &'a [f64],
    /// r, z entries.
    pub r: &'a [f64],
    /// A contact that must slip (its stuck force reached its limit) with
    /// that direction, else `None`.
    pub forced: &'a [Option<f64>],
}

impl StickProblem<'_> {
    fn size(&self) -> usize {
        self.r.len()
    }

    /// The magnitude of ẇ in this problem, for tolerances.
    fn scale(&self) -> f64 {
        let z = self.size();
        (0..z)
            .map(|i| self.r[i].abs() + (0..z).map(|j| self.w[i * z + j].abs()).sum::<f64>())
            .fold(f64::MIN_POSITIVE, f64::max)
    }

    /// σ and ẇ of an assignment, `None` when its stuck set is singular.
    fn solve(&self, modes: &[ContactMode]) -> Option<(Vec<f64>, Vec<f64>)> {
        let z = self.size();
        let stuck: Vec<usize> = (0..z).filter(|&k| modes[k] == ContactMode::Stick).collect();
        let mut sigma: Vec<f64> = modes
            .iter()
            .map(|m| match m {
                ContactMode::Slip(s) => *s,
                ContactMode::Stick => 0.0,
            })
            .collect();
        let m = stuck.len();
        if m > 0 {
            let mut a = vec![0.0; m * m];
            let mut b = vec![0.0; m];
            for (i, &ki) in stuck.iter().enumerate() {
                for (j, &kj) in stuck.iter().enumerate() {
                    a[i * m + j] = self.w[ki * z + kj];
                }
                b[i] = -self.r[ki]
                    - (0..z)
                        .filter(|k| !stuck.contains(k))
                        .map(|k| self.w[ki * z + k] * sigma[k])
                        .sum::<f64>();
            }
            if !solve_dense(&mut a, &mut b, m) {
                return None;
            }
            for (i, &k) in stuck.iter().enumerate() {
                sigma[k] = b[i];
            }
        }
        let rates = (0..z)
            .map(|i| self.r[i] + (0..z).map(|j| self.w[i * z + j] * sigma[j]).sum::<f64>())
            .collect();
        Some((sigma, rates))
    }

    /// How far an assignment is from consistent (0 when it is), per contact.
    fn violations(&self, modes: &[ContactMode]) -> Option<Vec<f64>> {
        let scale = self.scale();
        let (sigma, rates) = self.solve(modes)?;
        Some(
            modes
                .iter()
                .enumerate()
                .map(|(k, mode)| match mode {
                    ContactMode::Stick => (sigma[k].abs() - 1.0).max(0.0),
                    ContactMode::Slip(s) => {
                        ((-s * rates[k] - DEPARTURE_TOLERANCE * scale) / scale).max(0.0)
                    }
                })
                .collect(),
        )
    }

    /// The modes a contact may take.
    fn choices(&self, k: usize) -> Vec<ContactMode> {
        match self.forced[k] {
            Some(s) => vec![ContactMode::Slip(s)],
            None => vec![
                ContactMode::Stick,
                ContactMode::Slip(1.0),
                ContactMode::Slip(-1.0),
            ],
        }
    }
}

/// The better of two assignments: consistent before inconsistent, then the
/// smaller violation, then more stuck contacts.
fn better(candidate: (f64, usize), best: Option<(f64, usize)>) -> bool {
    match best {
        None => true,
        Some((violation, stuck)) => {
            let consistent = |v: f64| v == 0.0;
            match (consistent(candidate.0), consistent(violation)) {
                (true, false) => true,
                (false, true) => false,
                (true, true) => candidate.1 > stuck,
                (false, false) => candidate.0 < violation,
            }
        }
    }
}

/// Every assignment, the best by [`better`] (first in order on ties).
pub(crate) fn enumerate(problem: &StickProblem) -> Vec<ContactMode> {
    let z = problem.size();
    let choices: Vec<Vec<ContactMode>> = (0..z).map(|k| problem.choices(k)).collect();
    let mut index = vec![0usize; z];
    let mut best: Option<(f64, usize)> = None;
    let mut best_modes = vec![ContactMode::Stick; z];
    loop {
        let modes: Vec<ContactMode> = (0..z).map(|k| choices[k][index[k]]).collect();
        if let Some(violations) = problem.violations(&modes) {
            let total: f64 = violations.iter().sum();
            let stuck = modes.iter().filter(|m| **m == ContactMode::Stick).count();
            if better((total, stuck), best) {
                best = Some((total, stuck));
                best_modes = modes;
            }
        }
        // Next assignment (odometer over the choices).
        let mut digit = 0;
        loop {
            if digit == z {
                return best_modes;
            }
            index[digit] += 1;
            if index[digit] < choices[digit].len() {
                break;
            }
            index[digit] = 0;
            digit += 1;
        }
    }
}

/// The bounded active-set search; falls back to [`enumerate`] up to
/// [`ENUMERATE_LIMIT`] contacts when it cycles or meets a singular set,
/// beyond that to the least inconsistent assignment it met.
pub(crate) fn active_set(problem: &StickProblem) -> Vec<ContactMode> {
    match search(problem) {
        Ok(modes) => modes,
        Err(_) if problem.size() <= ENUMERATE_LIMIT => enumerate(problem),
        Err(best) => best,
    }
}

/// The active-set search itself: the consistent modes, or the least
/// inconsistent ones met when it stops without.
fn search(problem: &StickProblem) -> Result<Vec<ContactMode>, Vec<ContactMode>> {
    let z = problem.size();
    let mut modes: Vec<ContactMode> = (0..z)
        .map(|k| match problem.forced[k] {
            Some(s) => ContactMode::Slip(s),
            None => ContactMode::Stick,
        })
        .collect();
    let mut visited: Vec<Vec<ContactMode>> = Vec::new();
    let mut best: Option<(f64, Vec<ContactMode>)> = None;
    for _ in 0..(4 * z + 8) {
        let Some((sigma, rates)) = problem.solve(&modes) else {
            break;
        };
        let Some(violations) = problem.violations(&modes) else {
            break;
        };
        let total: f64 = violations.iter().sum();
        if total == 0.0 {
            return Ok(modes);
        }
        if best.as_ref().is_none_or(|(v, _)| total < *v) {
            best = Some((total, modes.clone()));
        }
        visited.push(modes.clone());
        let Some(worst) = (0..z)
            .filter(|&k| violations[k] > 0.0)
            .max_by(|&a, &b| violations[a].total_cmp(&violations[b]))
        else {
            break;
        };
        modes[worst] = match modes[worst] {
            // The friction cannot hold it: it slips the way it is pushed.
            ContactMode::Stick => ContactMode::Slip(sigma[worst].signum()),
            // It would slip back through zero: it sticks (or, forced, turns).
            ContactMode::Slip(s) => match problem.forced[worst] {
                None => ContactMode::Stick,
                Some(_) => ContactMode::Slip(if rates[worst] * s < 0.0 { -s } else { s }),
            },
        };
        if visited.contains(&modes) {
            break;
        }
    }
    Err(best.map_or(modes, |(_, m)| m))
}

/// The consistent modes of the contacts of `problem` (see the module documentation).
pub(crate) fn decide(problem: &StickProblem) -> Vec<ContactMode> {
    if problem.size() <= 2 {
        enumerate(problem)
    } else {
        active_set(problem)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn consistent(problem: &StickProblem, modes: &[ContactMode]) -> bool {
        problem
            .violations(modes)
            .is_some_and(|v| v.iter().all(|x| *x == 0.0))
    }

    #[test]
    fn one_contact_sticks_inside_its_limit_and_slips_outside() {
        // ẇ = −2σ + r: holds for |r| ≤ 2.
        for (r, expected) in [
            (1.0, ContactMode::Stick),
            (-2.0, ContactMode::Stick),
            (3.0, ContactMode::Slip(1.0)),
            (-2.5, ContactMode::Slip(-1.0)),
        ] {
            let problem = StickProblem {
                w: &[-2.0],
                r: &[r],
                forced: &[None],
            };
            assert_eq!(decide(&problem), vec![expected], "r = {r}");
        }
        // Released at its limit: slips the way it was pushed, though ẇ = 0.
        let problem = StickProblem {
            w: &[-2.0],
            r: &[2.0],
            forced: &[Some(1.0)],
        };
        assert_eq!(decide(&problem), vec![ContactMode::Slip(1.0)]);
    }

    #[test]
    fn two_contacts_are_decided_together() {
        // Holding both needs σ0 = 4/3, beyond the limit; with contact 1
        // slipping (σ1 = 1, leaving at ẇ1 = 7/4) contact 0 holds at σ0 = 3/4.
        let w = [-2.0, 1.0, 1.0, -2.0];
        let r = [0.5, 3.0];
        let problem = StickProblem {
            w: &w,
            r: &r,
            forced: &[None, None],
        };
        let modes = decide(&problem);
        assert!(consistent(&problem, &modes), "{modes:?}");
        assert_eq!(modes, vec![ContactMode::Stick, ContactMode::Slip(1.0)]);
    }

    /// A Coulomb problem: W = −(A Aᵀ + εI) diag(F), r arbitrary.
    fn coulomb_problem() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
        (3usize..=6).prop_flat_map(|z| {
            (
                prop::collection::vec(-1.0f64..1.0, z * z),
                prop::collection::vec(0.1f64..2.0, z),
                prop::collection::vec(-4.0f64..4.0, z),
            )
                .prop_map(move |(a, limits, r)| {
                    let mut w = vec![0.0; z * z];
                    for i in 0..z {
                        for j in 0..z {
                            let mut s = if i == j { 0.05 } else { 0.0 };
                            for k in 0..z {
                                s += a[i * z + k] * a[j * z + k];
                            }
                            w[i * z + j] = -s * limits[j];
                        }
                    }
                    (w, r)
                })
        })
    }

    proptest! {
        #[test]
        fn active_set_search_finds_the_enumerated_answer((w, r) in coulomb_problem()) {
            let forced = vec![None; r.len()];
            let problem = StickProblem { w: &w, r: &r, forced: &forced };
            let slow = enumerate(&problem);
            prop_assert!(consistent(&problem, &slow), "enumeration: {:?}", slow);
            let fast = search(&problem);
            prop_assert!(fast.is_ok(), "the search stopped at {:?}", fast);
            let fast = fast.unwrap_or_default();
            prop_assert!(consistent(&problem, &fast), "active set: {:?}", fast);
            let (sigma_slow, _) = problem.solve(&slow).unwrap_or_default();
            let (sigma_fast, _) = problem.solve(&fast).unwrap_or_default();
            for (a, b) in sigma_slow.iter().zip(&sigma_fast) {
                prop_assert!((a - b).abs() < 1e-6, "{:?} vs {:?}", sigma_slow, sigma_fast);
            }
        }
    }
}
