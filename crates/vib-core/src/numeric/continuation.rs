//! Pseudo-arclength continuation of a curve G(x) = 0, G: R^{N+1} → R^N:
//! a predictor along the tangent, a Newton corrector on
//! [G(x); d·(x − x_pred)] = 0 (the hyperplane through the prediction,
//! normal to the step), step control from the corrector's work and the
//! turn of the tangent, and the location of points on the curve where a
//! scalar test function of a point changes sign (folds: a component of the
//! tangent through zero), each by regula falsi along the chord between two
//! accepted points with a full correction at every trial.
//!
//! All norms are taken in scaled coordinates x_i / scale_i, so that a
//! frequency in rad/s and a displacement in m weigh alike.

use nalgebra::{DMatrix, DVector};

/// The curve: G and its Jacobian (N × (N+1)) at a point, with data the
/// caller wants kept with every accepted point (a monodromy matrix, say).
pub trait Curve {
    /// What an evaluation fails with.
    type Error;
    /// Data computed with G at a point.
    type Data: Clone;
    /// The number of unknowns N + 1.
    fn unknowns(&self) -> usize;
    /// G(x), ∂G/∂x and the data at x.
    fn evaluate(&mut self, x: &DVector<f64>) -> Result<Evaluation<Self::Data>, Self::Error>;
    /// Whether the last evaluation is accurate enough to keep, asked once
    /// the corrector has converged on it (a curve that skips an accuracy
    /// check on Newton's iterates makes it here); false: the corrector
    /// evaluates again at the same point (the curve having refined itself).
    fn confirm(&mut self) -> Result<bool, Self::Error> {
        Ok(true)
    }
}

/// G, its Jacobian and the caller's data at one point.
#[derive(Debug, Clone)]
pub struct Evaluation<D> {
    /// G(x), N entries.
    pub residual: DVector<f64>,
    /// ∂G/∂x, N × (N + 1).
    pub jacobian: DMatrix<f64>,
    /// The caller's data.
    pub data: D,
}

/// A converged point of the curve.
#[derive(Debug, Clone)]
pub struct Point<D> {
    /// The unknowns.
    pub x: DVector<f64>,
    /// The unit tangent (scaled norm 1), oriented along the continuation.
    pub tangent: DVector<f64>,
    /// The data of the evaluation at x.
    pub data: D,
    /// Newton iterations the correction took.
    pub iterations: usize,
}

/// How to follow the curve.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationOptions {
    /// The scale of each unknown (norms use x_i / scale_i).
    pub scale: Vec<f64>,
    /// The first step (scaled arclength).
    pub initial_step: f64,
    /// The smallest step before giving up.
    pub min_step: f64,
    /// The largest step.
    pub max_step: f64,
    /// Newton iterations of one correction.
    pub max_newton: usize,
    /// A correction has converged when its last update is at most this (scaled).
    pub tolerance: f64,
    /// ... and the residual's largest entry is at most this.
    pub residual_tolerance: f64,
    /// The largest angle (rad) between the tangents of two accepted points.
    pub max_turn: f64,
}

impl ContinuationOptions {
    /// Defaults for `unknowns` unknowns of unit scale.
    pub fn new(unknowns: usize) -> ContinuationOptions {
        ContinuationOptions {
            scale: vec![1.0; unknowns],
            initial_step: 1e-2,
            min_step: 1e-9,
            max_step: 0.1,
            max_newton: 12,
            tolerance: 1e-11,
            residual_tolerance: 1e-10,
            max_turn: 0.15,
        }
    }
}

/// Why a continuation stopped with an error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContinuationError<E> {
    /// The curve could not be evaluated.
    #[error("{0}")]
    Curve(E),
    /// Newton's iteration did not converge even with the smallest step.
    #[error("the corrector did not converge (step {step:e})")]
    NoConvergence {
        /// The last step tried.
        step: f64,
    },
    /// The Jacobian with the tangent row is singular: no unique tangent.
    #[error("the curve has no unique tangent here (a branch point)")]
    Singular,
    /// The sizes of the curve and the options or the start do not fit.
    #[error("the start or the options do not fit the curve's {unknowns} unknowns")]
    Size {
        /// The curve's unknowns.
        unknowns: usize,
    },
}

/// Scaled dot product.
fn dot(scale: &[f64], a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    a.iter()
        .zip(b.iter())
        .zip(scale)
        .map(|((x, y), s)| x * y / (s * s))
        .sum()
}

fn norm(scale: &[f64], a: &DVector<f64>) -> f64 {
    dot(scale, a, a).sqrt()
}

/// The square system [J; wᵀ] with w the scaled direction d / scale².
fn bordered(jacobian: &DMatrix<f64>, scale: &[f64], direction: &DVector<f64>) -> DMatrix<f64> {
    let (rows, cols) = jacobian.shape();
    let mut matrix = DMatrix::zeros(rows + 1, cols);
    matrix.view_mut((0, 0), (rows, cols)).copy_from(jacobian);
    for c in 0..cols {
        matrix[(rows, c)] = direction[c] / (scale[c] * scale[c]);
    }
    matrix
}

/// The unit tangent at a point: the null vector of J, oriented like `previous`.
pub fn tangent(
    jacobian: &DMatrix<f64>,
    scale: &[f64],
    previous: &DVector<f64>,
) -> Option<DVector<f64>> {
    let rows = jacobian.nrows();
    let matrix = bordered(jacobian, scale, previous);
    let mut right = DVector::zeros(rows + 1);
    right[rows] = 1.0;
    let t = matrix
        .lu()
        .solve(&right)
        .filter(|t| t.iter().all(|v| v.is_finite()))?;
    let size = norm(scale, &t);
    (size > 0.0 && size.is_finite()).then(|| t / size)
}

/// A converged correction: the point, the evaluation of its last iterate
/// and the iterations taken.
pub type Corrected<D> = (DVector<f64>, Evaluation<D>, usize);

/// Newton on [G(x); d·(x − anchor) / scale²] = 0 from `start`. Returns the
/// converged point, the evaluation of its last iterate (at most
/// `tolerance` away) and the iterations, or None where Newton does not
/// converge within the bound.
pub fn correct<C: Curve>(
    curve: &mut C,
    options: &ContinuationOptions,
    start: &DVector<f64>,
    anchor: &DVector<f64>,
    direction: &DVector<f64>,
) -> Result<Option<Corrected<C::Data>>, ContinuationError<C::Error>> {
    let scale = &options.scale;
    let mut x = start.clone();
    let mut previous_update = f64::INFINITY;
    for iteration in 0..options.max_newton {
        let evaluation = curve.evaluate(&x).map_err(ContinuationError::Curve)?;
        let residual_size = evaluation.residual.amax();
        if !residual_size.is_finite() {
            return Ok(None);
        }
        let rows = evaluation.residual.len();
        let matrix = bordered(&evaluation.jacobian, scale, direction);
        let mut right = DVector::zeros(rows + 1);
        right.rows_mut(0, rows).copy_from(&(-&evaluation.residual));
        right[rows] = -dot(scale, direction, &(&x - anchor));
        let Some(update) = matrix.lu().solve(&right) else {
            return Ok(None);
        };
        if update.iter().any(|v| !v.is_finite()) {
            return Ok(None);
        }
        let size = norm(scale, &update);
        // Converged: the update is below the tolerance. The evaluation (and
        // its data) is the one at x before this last, negligible update;
        // Newton's quadratic convergence makes x + update the better point.
        if size <= options.tolerance && residual_size <= options.residual_tolerance {
            if !curve.confirm().map_err(ContinuationError::Curve)? {
                continue;
            }
            x += &update;
            return Ok(Some((x, evaluation, iteration + 1)));
        }
        // Diverging: a smaller step is needed.
        if iteration >= 2 && size > previous_update && size > 1e3 * options.tolerance {
            return Ok(None);
        }
        x += &update;
        previous_update = size;
    }
    Ok(None)
}

/// Follows a curve point by point.
pub struct Continuation<'c, C: Curve> {
    curve: &'c mut C,
    options: ContinuationOptions,
    step: f64,
    last: Point<C::Data>,
}

impl<'c, C: Curve> Continuation<'c, C> {
    /// Starts at `x0` (corrected on the hyperplane through x0 normal to
    /// `direction`), heading along `direction`.
    pub fn start(
        curve: &'c mut C,
        options: ContinuationOptions,
        x0: &DVector<f64>,
        direction: &DVector<f64>,
    ) -> Result<Continuation<'c, C>, ContinuationError<C::Error>> {
        let n = curve.unknowns();
        if x0.len() != n
            || direction.len() != n
            || options.scale.len() != n
            || options.scale.iter().any(|s| !(*s > 0.0 && s.is_finite()))
        {
            return Err(ContinuationError::Size { unknowns: n });
        }
        let (x, evaluation, iterations) = correct(curve, &options, x0, x0, direction)?
            .ok_or(ContinuationError::NoConvergence { step: 0.0 })?;
        let tangent = tangent(&evaluation.jacobian, &options.scale, direction)
            .ok_or(ContinuationError::Singular)?;
        Ok(Continuation {
            curve,
            step: options.initial_step,
            options,
            last: Point {
                x,
                tangent,
                data: evaluation.data,
                iterations,
            },
        })
    }

    /// The last accepted point.
    pub fn last(&self) -> &Point<C::Data> {
        &self.last
    }

    /// The curve being followed.
    pub fn curve(&mut self) -> &mut C {
        self.curve
    }

    /// The options in use.
    pub fn options(&self) -> &ContinuationOptions {
        &self.options
    }

    /// Caps the next step (scaled arclength), e.g. to land near a target.
    pub fn limit_step(&mut self, step: f64) {
        if step > 0.0 {
            self.step = self.step.min(step);
        }
    }

    /// The next point, at most `max_step` of scaled arclength on. The step
    /// shrinks where Newton struggles or the tangent turns too fast and
    /// grows where it converges quickly.
    pub fn advance(&mut self) -> Result<Point<C::Data>, ContinuationError<C::Error>> {
        loop {
            let step = self.step.min(self.options.max_step);
            if step < self.options.min_step {
                return Err(ContinuationError::NoConvergence { step });
            }
            let prediction = &self.last.x + &self.last.tangent * step;
            let corrected = correct(
                self.curve,
                &self.options,
                &prediction,
                &prediction,
                &self.last.tangent,
            )?;
            let Some((x, evaluation, iterations)) = corrected else {
                self.step = step * 0.5;
                continue;
            };
            let Some(tangent) = tangent(
                &evaluation.jacobian,
                &self.options.scale,
                &self.last.tangent,
            ) else {
                self.step = step * 0.5;
                continue;
            };
            let cos = dot(&self.options.scale, &tangent, &self.last.tangent).clamp(-1.0, 1.0);
            if cos.acos() > self.options.max_turn && step > 4.0 * self.options.min_step {
                self.step = step * 0.5;
                continue;
            }
            self.step = if iterations <= 3 {
                step * 1.5
            } else if iterations > 6 {
                step * 0.7
            } else {
                step
            };
            let point = Point {
                x,
                tangent,
                data: evaluation.data,
                iterations,
            };
            self.last = point.clone();
            return Ok(point);
        }
    }

    /// Corrects the point at fraction σ of the chord from `a` to `b`.
    pub fn between(
        &mut self,
        a: &Point<C::Data>,
        b: &Point<C::Data>,
        sigma: f64,
    ) -> Result<Point<C::Data>, ContinuationError<C::Error>> {
        between(self.curve, &self.options, a, b, sigma)
    }
}

/// Corrects the point at fraction σ of the chord from `a` to `b`, on the
/// hyperplane through it normal to the chord.
pub fn between<C: Curve>(
    curve: &mut C,
    options: &ContinuationOptions,
    a: &Point<C::Data>,
    b: &Point<C::Data>,
    sigma: f64,
) -> Result<Point<C::Data>, ContinuationError<C::Error>> {
    let chord = &b.x - &a.x;
    let anchor = &a.x + &chord * sigma;
    let (x, evaluation, iterations) = correct(curve, options, &anchor, &anchor, &chord)?.ok_or(
        ContinuationError::NoConvergence {
            step: norm(&options.scale, &chord),
        },
    )?;
    let tangent = tangent(&evaluation.jacobian, &options.scale, &a.tangent)
        .ok_or(ContinuationError::Singular)?;
    Ok(Point {
        x,
        tangent,
        data: evaluation.data,
        iterations,
    })
}

/// The point between `a` and `b` where `test` (of opposite signs at the
/// two) is zero, by the Illinois regula falsi on the chord fraction, each
/// trial corrected onto the curve; stops when the fraction is known to
/// 1e-13 or the test is 0.
pub fn locate<C: Curve>(
    curve: &mut C,
    options: &ContinuationOptions,
    a: &Point<C::Data>,
    b: &Point<C::Data>,
    mut test: impl FnMut(&Point<C::Data>) -> f64,
) -> Result<Point<C::Data>, ContinuationError<C::Error>> {
    let (f_a, f_b) = (test(a), test(b));
    let mut best = if f_a.abs() < f_b.abs() {
        a.clone()
    } else {
        b.clone()
    };
    if f_a == 0.0 || f_b == 0.0 || f_a.signum() == f_b.signum() {
        return Ok(best);
    }
    let mut best_size = f_a.abs().min(f_b.abs());
    // The trial points are corrected onto the curve; the best one is kept.
    super::roots::illinois(
        |sigma| {
            let point = between(curve, options, a, b, sigma)?;
            let f = test(&point);
            if f.is_finite() && f.abs() < best_size {
                best_size = f.abs();
                best = point;
            }
            Ok(if f.is_finite() { f } else { 0.0 })
        },
        0.0,
        f_a,
        1.0,
        f_b,
        1e-13,
    )?;
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit circle x² + y² = 1 (the second unknown is the "parameter").
    struct Circle;

    impl Curve for Circle {
        type Error = ();
        type Data = ();
        fn unknowns(&self) -> usize {
            2
        }
        fn evaluate(&mut self, x: &DVector<f64>) -> Result<Evaluation<()>, ()> {
            Ok(Evaluation {
                residual: DVector::from_vec(vec![x[0] * x[0] + x[1] * x[1] - 1.0]),
                jacobian: DMatrix::from_row_slice(1, 2, &[2.0 * x[0], 2.0 * x[1]]),
                data: (),
            })
        }
    }

    /// The S-curve u³ − u − λ = 0 in (u, λ): folds at u = ±1/√3, λ = ∓2/(3√3).
    struct SCurve;

    impl Curve for SCurve {
        type Error = ();
        type Data = ();
        fn unknowns(&self) -> usize {
            2
        }
        fn evaluate(&mut self, x: &DVector<f64>) -> Result<Evaluation<()>, ()> {
            let (u, l) = (x[0], x[1]);
            Ok(Evaluation {
                residual: DVector::from_vec(vec![u * u * u - u - l]),
                jacobian: DMatrix::from_row_slice(1, 2, &[3.0 * u * u - 1.0, -1.0]),
                data: (),
            })
        }
    }

    #[test]
    fn the_circle_is_followed_round_and_stays_on_it() {
        let mut curve = Circle;
        let x0 = DVector::from_vec(vec![1.0, 0.0]);
        let d = DVector::from_vec(vec![0.0, 1.0]);
        let mut c = Continuation::start(&mut curve, ContinuationOptions::new(2), &x0, &d).unwrap();
        let mut angle = 0.0f64;
        let mut previous = x0.clone();
        for _ in 0..1000 {
            let p = c.advance().unwrap();
            assert!((p.x.norm() - 1.0).abs() < 1e-12, "{}", p.x);
            let turn = (previous[0] * p.x[1] - previous[1] * p.x[0]).atan2(previous.dot(&p.x));
            assert!(turn > 0.0, "keeps its direction");
            angle += turn;
            previous = p.x.clone();
            if angle > 2.0 * std::f64::consts::PI {
                break;
            }
        }
        assert!(angle > 2.0 * std::f64::consts::PI);
    }

    #[test]
    fn the_s_curve_folds_are_located_to_1e_12() {
        let mut curve = SCurve;
        let options = ContinuationOptions::new(2);
        let x0 = DVector::from_vec(vec![-2.0, -6.0]);
        let d = DVector::from_vec(vec![0.0, 1.0]);
        let mut c = Continuation::start(&mut curve, options.clone(), &x0, &d).unwrap();
        let mut previous = c.last().clone();
        let mut folds = Vec::new();
        for _ in 0..10_000 {
            let p = c.advance().unwrap();
            if p.tangent[1].signum() != previous.tangent[1].signum() {
                let fold = locate(c.curve(), &options, &previous, &p, |q| q.tangent[1]).unwrap();
                folds.push(fold.x.clone());
            }
            if p.x[0] > 2.0 {
                break;
            }
            previous = p;
        }
        let r = 1.0 / 3f64.sqrt();
        assert_eq!(folds.len(), 2);
        assert!((folds[0][0] + r).abs() < 1e-7 && (folds[0][1] - 2.0 * r / 3.0).abs() < 1e-12);
        assert!((folds[1][0] - r).abs() < 1e-7 && (folds[1][1] + 2.0 * r / 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_point_with_a_target_value_is_found_between_two() {
        let mut curve = SCurve;
        let options = ContinuationOptions::new(2);
        let x0 = DVector::from_vec(vec![2.0, 6.0]);
        let d = DVector::from_vec(vec![0.0, 1.0]);
        let mut c = Continuation::start(&mut curve, options.clone(), &x0, &d).unwrap();
        let a = c.last().clone();
        let b = c.advance().unwrap();
        let target = 0.5 * (a.x[0] + b.x[0]);
        let p = locate(c.curve(), &options, &a, &b, |q| q.x[0] - target).unwrap();
        assert!((p.x[0] - target).abs() < 1e-13);
        assert!((p.x[0].powi(3) - p.x[0] - p.x[1]).abs() < 1e-12);
    }

    #[test]
    fn bad_sizes_and_a_failing_curve_are_errors() {
        let mut curve = Circle;
        let x0 = DVector::from_vec(vec![1.0]);
        let d = DVector::from_vec(vec![0.0, 1.0]);
        assert!(matches!(
            Continuation::start(&mut curve, ContinuationOptions::new(2), &x0, &d),
            Err(ContinuationError::Size { unknowns: 2 })
        ));
        // Starting far off a curve that has no point there: no convergence, no hang.
        struct Nowhere;
        impl Curve for Nowhere {
            type Error = ();
            type Data = ();
            fn unknowns(&self) -> usize {
                2
            }
            fn evaluate(&mut self, x: &DVector<f64>) -> Result<Evaluation<()>, ()> {
                Ok(Evaluation {
                    residual: DVector::from_vec(vec![x[0] * x[0] + 1.0]),
                    jacobian: DMatrix::from_row_slice(1, 2, &[2.0 * x[0], 0.0]),
                    data: (),
                })
            }
        }
        let x0 = DVector::from_vec(vec![0.3, 0.0]);
        assert!(Continuation::start(&mut Nowhere, ContinuationOptions::new(2), &x0, &d).is_err());
    }
}
