//! Coulomb contacts dissipate: with friction and no forcing the energy
//! T + V of `simulate`'s rows never rises from one step to the next (beyond
//! the integration error, 1e-7 of the initial energy at rtol 1e-8), over
//! random masses, springs, friction forces and initial states of two masses
//! with a friction joint between them and friction on the ground.

use proptest::prelude::*;
use vib::analysis::simulation::{CollectedRows, Settings, simulate};
use vib::numeric::Method;

/// Two masses, a wall spring, a coupling spring, a joint and ground friction.
fn source(m: [f64; 2], springs: [f64; 2], joint: f64, ground: f64, x: [f64; 2]) -> String {
    format!(
        "param m1 = {} kg\nparam m2 = {} kg\nparam k1 = {} N/m\nparam k = {} N/m\n\
         param F = {} N\nparam G = {} N\ncoord x1 m\ncoord x2 m\n\
         kinetic 1/2*m1*x1'^2 + 1/2*m2*x2'^2\n\
         potential 1/2*k1*x1^2 + 1/2*k*(x2 - x1)^2\n\
         force x1 = -F*sign(x1' - x2')\n\
         force x2 = F*sign(x1' - x2') - G*sign(x2')\n\
         init x1 = {}, x2 = {}\n",
        m[0], m[1], springs[0], springs[1], joint, ground, x[0], x[1]
    )
}

proptest! {
    #![proptest_config(crate::config(24))]
    #[test]
    fn energy_never_rises_over_a_step(
        m in prop::array::uniform2(0.2f64..3.0),
        springs in prop::array::uniform2(10.0f64..200.0),
        joint in 0.1f64..5.0,
        ground in 0.0f64..3.0,
        x in prop::array::uniform2(-0.2f64..0.2),
    ) {
        let text = source(m, springs, joint, ground, x);
        let model = vib::model::check_source(&text, &[]);
        prop_assert!(model.is_ok(), "{text}");
        let Ok(model) = model else { return Ok(()) };
        let settings = Settings {
            method: Method::Rk45,
            dt: None,
            rtol: 1e-8,
            atol: 1e-10,
            t_end: Some(3.0),
            every: None,
            linear_about: None,
            backend: vib::symbolic::Backend::Native,
        };
        let mut rows = CollectedRows::default();
        let run = vib::stack::with_large_stack(|| simulate(&model, &settings, &mut rows));
        prop_assert!(run.is_ok(), "{:?}", run.err());
        let energy = |r: &Vec<f64>| r[r.len() - 1];
        let initial = energy(&rows.rows[0]).max(1e-12);
        for pair in rows.rows.windows(2) {
            prop_assert!(
                energy(&pair[1]) <= energy(&pair[0]) + 1e-7 * initial,
                "t = {}: {} -> {}",
                pair[1][0],
                energy(&pair[0]),
                energy(&pair[1])
            );
        }
    }
}
