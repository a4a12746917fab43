//! Floquet multipliers of a time-invariant model equal exp(λT) of its
//! state-matrix eigenvalues λ, for any period T. Random two-coordinate
//! models (masses, springs, one of them possibly negative, dampers) carry
//! a trivially periodic term `eps*cos(w*t)*x1*x2` with `eps = 0`: it keeps
//! the model periodic (T = 2π/w) without changing A(t). The λ come from
//! the same model without that term (`numeric::eigen` on A); the μ from the
//! monodromy (Gauss–Legendre, 1e-11) and its eigenvalues. Each exp(λT)
//! must have a μ within 1e-8·max(1, max|μ|).

use proptest::prelude::*;
use vib::analysis::analyze;

fn source(m: [f64; 2], k: [f64; 2], c: [f64; 2], w: f64, periodic: bool) -> String {
    let pump = if periodic {
        " + eps*cos(w*t)*x1*x2"
    } else {
        ""
    };
    format!(
        "param m1 = {} kg\nparam m2 = {} kg\nparam k1 = {} N/m\nparam k2 = {} N/m\n\
         param c1 = {} N*s/m\nparam c2 = {} N*s/m\nparam w = {w} rad/s\nparam eps = 0 N/m\n\
         coord x1 m\ncoord x2 m\n\
         kinetic 1/2*m1*x1'^2 + 1/2*m2*x2'^2\n\
         potential 1/2*k1*x1^2 + 1/2*k2*(x2 - x1)^2{pump}\n\
         dissipation 1/2*c1*x1'^2 + 1/2*c2*(x2' - x1')^2\n",
        m[0], m[1], k[0], k[1], c[0], c[1]
    )
}

proptest! {
    #![proptest_config(crate::config(16))]
    #[test]
    fn multipliers_are_exponentials_of_the_eigenvalues(
        m in prop::array::uniform2(0.5f64..3.0),
        k1 in -5.0f64..50.0,
        k2 in 1.0f64..50.0,
        c in prop::array::uniform2(0.0f64..0.5),
        w in 2.0f64..10.0,
    ) {
        let k = [k1, k2];
        let analyse = |periodic: bool| {
            let model = vib::model::check_source(&source(m, k, c, w, periodic), &[])
                .expect("the model checks");
            analyze(&model, &[]).expect("analyses")
        };
        let periodic = analyse(true);
        let constant = analyse(false);
        let e = &periodic.equilibria[0];
        let floquet = e.floquet.as_ref().expect("a periodic model");
        let period = std::f64::consts::TAU / w;
        prop_assert!((floquet.period - period).abs() <= 1e-15 * period);
        let mu: Vec<(f64, f64)> = floquet.multipliers.iter().map(|z| (z.re, z.im)).collect();
        let largest = mu.iter().fold(1.0f64, |s, z| s.max(z.0.hypot(z.1)));
        let mut unused = mu.clone();
        for lambda in &constant.equilibria[0].eigenvalues {
            let size = (lambda.re * period).exp();
            let expected = (size * (lambda.im * period).cos(), size * (lambda.im * period).sin());
            let (index, distance) = unused
                .iter()
                .map(|z| (z.0 - expected.0).hypot(z.1 - expected.1))
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("as many multipliers as eigenvalues");
            prop_assert!(
                distance <= 1e-8 * largest,
                "λ = {lambda:?}: exp(λT) = {expected:?}, nearest μ off by {distance}; μ = {mu:?}"
            );
            unused.remove(index);
        }
        prop_assert!(unused.is_empty());
    }
}
