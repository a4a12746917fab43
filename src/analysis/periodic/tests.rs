//! Closed forms for the periodic motions.

use super::*;

fn model(source: &str) -> (crate::model::Model, crate::mechanics::Derived) {
    let model = crate::model::check_source(source, &[]).expect("valid model");
    let derived = crate::mechanics::derive(&model).expect("derivable");
    (model, derived)
}

const PENDULUM: &str = "param m = 1 kg\nparam g = 9.81 m/s^2\nparam l = 1 m\ncoord θ rad\n\
    kinetic 1/2*m*l^2*θ'^2\npotential m*g*l*(1 - cos(θ))\n";

#[test]
fn pendulum_period_at_90_degrees_is_the_elliptic_integrals() {
    let (model, mut derived) = model(PENDULUM);
    let b = backbone(&model, &mut derived, 1, Some(std::f64::consts::FRAC_PI_2)).unwrap();
    assert_eq!(b.end, BackboneEnd::To);
    let last = b.points.last().unwrap();
    assert!((last.amplitude - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // 4 sqrt(l/g) K(sin 45°), K(m = 1/2) = 1.854074677301372.
    let exact = 4.0 * (1.0f64 / 9.81).sqrt() * 1.854_074_677_301_372;
    let error = (last.period - exact).abs() / exact;
    eprintln!("pendulum 90°: T = {} vs {exact}: {error:e}, {} points", last.period, b.points.len());
    assert!(error < 1e-8, "T = {} vs {exact}: {error:e}", last.period);
    // 1.18034 times the linear period.
    assert!((1.0 / last.ratio - 1.18034).abs() < 5e-6);
}
