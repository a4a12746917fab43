//! `simulate --linear` of a model with constraints (spec §3.8): the reduced
//! linearisation about an equilibrium (q0, λ0) on the constraints,
//! M_r η'' + C_r η' + K_r η = 0 with M_r = ZᵀMZ, C_r = ZᵀCZ and
//! K_r = Zᵀ(K + Σ λ0_k ∇²Φ_k)Z (Z the orthonormal tangent basis), started
//! from η = Zᵀ(q_init − q0), η' = Zᵀ q_init', and reported in the model's
//! coordinates q = q0 + Z η, q' = Z η'. The multipliers are linearised
//! the same way: λ = λ0 + δλ with δλ the multipliers' rows of the
//! linearised augmented system, δλ = −(Φ_q Φ_qᵀ)⁻¹ Φ_q (M Z η'' + C Z η' +
//! (K + Σλ0∇²Φ) Z η); T and V are ½ η'ᵀ M_r η' and ½ ηᵀ K_r η.

use nalgebra::{DMatrix, DVector};

use super::simulation::{RowSink, SimulateError};
use crate::mechanics::Derived;
use crate::mechanics::system::LinearSystem;
use crate::model::Model;
use crate::numeric::{Options, Stats, integrate_mechanical};

/// The reduced linearisation about one equilibrium on the constraints.
struct Reduced {
    q0: DVector<f64>,
    lambda0: DVector<f64>,
    z: DMatrix<f64>,
    mass: DMatrix<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    m_r: DMatrix<f64>,
    c_r: DMatrix<f64>,
    k_r: DMatrix<f64>,
    /// −(Φ_q Φ_qᵀ)⁻¹ Φ_q: the multipliers from the coordinates' rows.
    multiplier_map: DMatrix<f64>,
}

/// The reduced linearisation about `point`, which must be an equilibrium
/// on the constraints with independent constraints.
fn reduce(model: &Model, derived: &mut Derived, point: &[f64]) -> Result<Reduced, SimulateError> {
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let not_an_equilibrium = || SimulateError::NotAnEquilibrium {
        names: names.clone(),
        point: point.to_vec(),
    };
    let analysis = super::constrained::analyze_constrained(model, derived, &[point.to_vec()])
        .map_err(|e| SimulateError::LinearOnConstraints(e.to_string()))?;
    let e = analysis.equilibria.last().ok_or_else(not_an_equilibrium)?;
    if e.not_an_equilibrium {
        return Err(not_an_equilibrium());
    }
    let data = e.constraint_data.as_ref().ok_or_else(not_an_equilibrium)?;
    let Some(z) = data.basis.clone() else {
        return Err(SimulateError::LinearOnConstraints(format!(
            "the constraints are dependent at {}: their tangent space is not defined there",
            super::driver::describe_point(&names, point)
        )));
    };
    let n = names.len();
    let matrix = |rows: &[Vec<f64>]| {
        DMatrix::from_fn(n, n, |i, j| {
            rows.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0)
        })
    };
    let (mass, damping, stiffness) = (
        matrix(&e.mass_matrix),
        matrix(&e.damping_matrix),
        matrix(&e.stiffness_matrix),
    );
    let g = &data.gradient;
    let gram = g * g.transpose();
    let multiplier_map = -gram
        .try_inverse()
        .ok_or_else(|| SimulateError::LinearOnConstraints("Φ_q Φ_qᵀ is singular".to_string()))?
        * g;
    let lambda0 = DVector::from_iterator(
        data.multipliers.len(),
        data.multipliers.iter().map(|(_, v)| *v),
    );
    Ok(Reduced {
        q0: DVector::from_column_slice(&e.values),
        lambda0,
        m_r: z.transpose() * &mass * &z,
        c_r: z.transpose() * &damping * &z,
        k_r: z.transpose() * &stiffness * &z,
        z,
        mass,
        damping,
        stiffness,
        multiplier_map,
    })
}

/// Integrates the reduced linearisation about `point` from `start`
/// (`[q, q']` of the model, on the constraints), writing the constrained
/// run's rows `t, q, q', λ, T, V, T + V` to `sink`.
pub fn simulate_linear(
    model: &Model,
    derived: &mut Derived,
    point: &[f64],
    start: &[f64],
    options: &Options,
    sink: &mut dyn RowSink,
) -> Result<Stats, SimulateError> {
    let r = reduce(model, derived, point)?;
    let n = r.q0.len();
    let dof = r.z.ncols();
    let rows_of = |a: &DMatrix<f64>| -> Vec<f64> {
        (0..dof)
            .flat_map(|i| (0..dof).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)])
            .collect()
    };
    let mut linear = LinearSystem::new(
        rows_of(&r.m_r),
        rows_of(&r.c_r),
        rows_of(&r.k_r),
        vec![0.0; dof],
    );
    let position = DVector::from_iterator(n, (0..n).map(|i| start.get(i).copied().unwrap_or(0.0)));
    let velocity =
        DVector::from_iterator(n, (0..n).map(|i| start.get(n + i).copied().unwrap_or(0.0)));
    let eta0 = r.z.transpose() * (position - &r.q0);
    let rate0 = r.z.transpose() * velocity;
    let mass_lu = r.m_r.clone().lu();
    let mut row = Vec::with_capacity(2 * n + r.lambda0.len() + 4);
    let mut record = |t: f64, y: &[f64]| {
        let eta = DVector::from_column_slice(&y[..dof]);
        let rate = DVector::from_column_slice(&y[dof..2 * dof]);
        let force = -(&r.c_r * &rate) - (&r.k_r * &eta);
        let accel = mass_lu
            .solve(&force)
            .unwrap_or_else(|| DVector::from_element(dof, f64::NAN));
        let (dq, dv, da) = (&r.z * &eta, &r.z * &rate, &r.z * &accel);
        let load = &r.mass * &da + &r.damping * &dv + &r.stiffness * &dq;
        let lambda = &r.lambda0 + &r.multiplier_map * load;
        let kinetic = 0.5 * rate.dot(&(&r.m_r * &rate));
        let potential = 0.5 * eta.dot(&(&r.k_r * &eta));
        row.clear();
        row.push(t);
        row.extend((&r.q0 + dq).iter());
        row.extend(dv.iter());
        row.extend(lambda.iter());
        row.extend([kinetic, potential, kinetic + potential]);
        sink.row(&row);
    };
    Ok(integrate_mechanical(
        &mut linear,
        0.0,
        eta0.as_slice(),
        rate0.as_slice(),
        options,
        &mut record,
    )?)
}

/// The point `simulate --linear` linearises a constrained model about when
/// none is given (the origin is seldom on the constraints): the stable
/// equilibrium nearest the initial state, as the analysis's free response
/// takes it; else why there is none.
pub fn default_point(model: &Model) -> Result<Vec<f64>, String> {
    let analysis = super::analyze(model, &[]).map_err(|e| e.to_string())?;
    match super::driver::nearest_stable(model, &analysis.equilibria) {
        Ok((_, e, _, _)) => Ok(e.values.clone()),
        Err(Some(why)) => Err(why),
        Err(None) => Err("the model has no init to find the nearest equilibrium from".to_string()),
    }
}
