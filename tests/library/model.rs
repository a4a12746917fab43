//! The checked model: SI values, constant lets, let rates, ranges, initial
//! state, overrides, exact numbers, and the shape of long expressions.
//! Values are compared with closed forms at a relative tolerance of 1e-12.

use crate::common::example_source;

use std::f64::consts::PI;

use vib::model::{
    BinOp, CheckError, Expr, ExprKind, Model, Override, check_source, check_source_detailed,
    eval_constant, parse_override,
};

fn check(source: &str) -> Model {
    match check_source(source, &[]) {
        Ok(model) => model,
        Err(errors) => panic!("{errors:#?}"),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
}

fn param(model: &Model, name: &str) -> f64 {
    model
        .params
        .iter()
        .find(|p| p.name == name)
        .map(|p| p.value)
        .unwrap_or(f64::NAN)
}

fn let_value(model: &Model, name: &str) -> f64 {
    model
        .lets
        .iter()
        .find(|l| l.name == name)
        .and_then(|l| l.value)
        .unwrap_or(f64::NAN)
}

#[test]
fn damped_bolt_is_in_si() {
    let model = check(&example_source("damped_bolt.vib"));
    assert_eq!(
        model.title.as_deref(),
        Some("Hardware-store spring and bolt")
    );
    assert!(close(param(&model, "m"), 0.0492));
    assert!(close(param(&model, "k"), 857.8));
    assert!(close(param(&model, "c"), 0.11));
    assert_eq!(
        model
            .params
            .iter()
            .map(|p| p.unit.as_str())
            .collect::<Vec<_>>(),
        ["g", "N/m", "N*s/m"]
    );
    assert!(close(
        let_value(&model, "c_cr"),
        2.0 * (857.8f64 * 0.0492).sqrt()
    ));
    let x = &model.coords[0];
    assert_eq!(
        (x.unit.as_str(), x.si_unit.as_str(), x.angle),
        ("m", "m", false)
    );
    assert_eq!(x.range, (-0.1, 0.1));
    let init = model.init.clone().unwrap_or_default();
    assert_eq!(init.len(), 1);
    assert!(close(init[0].position, 0.01));
    assert_eq!(init[0].velocity, 0.0);
    assert_eq!(model.kinetic.len(), 1);
    assert_eq!(model.potential.len(), 1);
    assert_eq!(model.dissipation.len(), 1);
}

#[test]
fn derived_constants_follow_their_closed_forms() {
    let leg = check(&example_source("leg.vib"));
    let k = 1.0 * (2.0 * PI * 20.0f64).powi(2);
    assert!(close(let_value(&leg, "k"), k));
    assert!(close(let_value(&leg, "c"), 2.0 * 0.224 * (k * 1.0).sqrt()));
    assert!(close(leg.init.clone().unwrap_or_default()[0].velocity, 0.6));

    let shaft = check(&example_source("shaft.vib"));
    let j_p = PI * 0.005f64.powi(4) / 32.0;
    assert!(close(let_value(&shaft, "J_p"), j_p));
    let omega = (80e9 * j_p / 2.0 / 0.5f64).sqrt();
    assert!(close(
        (let_value(&shaft, "k") / param(&shaft, "J")).sqrt(),
        omega
    ));
    assert!((omega - 2.2).abs() < 0.02, "ω_n = {omega}");

    let pod = check(&example_source("wing_pod.vib"));
    let omega = (let_value(&pod, "k") / param(&pod, "m")).sqrt();
    assert!((omega - 11.6).abs() < 0.05, "ω_n = {omega}");
}

#[test]
fn angles_default_to_a_half_turn_and_degrees_convert() {
    let pendulum = check(&example_source("pendulum.vib"));
    let theta = &pendulum.coords[0];
    assert!(theta.angle);
    assert_eq!(theta.si_unit, "rad");
    assert_eq!(theta.range, (-PI, PI));
    let init = pendulum.init.clone().unwrap_or_default();
    assert!(close(init[0].position, 10.0 * PI / 180.0));

    let model = check(
        "param m = 1 kg\nparam l = 1 m\ncoord θ deg in [-90, 90]\nkinetic 1/2*m*l^2*θ'^2\ninit θ = 30, θ' = 90\n",
    );
    assert_eq!(model.coords[0].si_unit, "rad");
    assert!(close(model.coords[0].range.1, PI / 2.0));
    let init = model.init.clone().unwrap_or_default();
    assert!(close(init[0].position, PI / 6.0));
    assert!(close(init[0].velocity, PI / 2.0));
}

#[test]
fn ranges_and_initial_values_use_the_coordinate_unit() {
    let model = check(
        "param m = 1 kg\nparam l = 20 cm\ncoord x mm in [-100, l]\ncoord y m\nkinetic 1/2*m*x'^2 + 1/2*m*y'^2\ninit x = 5, x' = 2 m/s, y = l/2\n",
    );
    assert_eq!(model.coords[0].unit, "mm");
    assert_eq!(model.coords[0].si_unit, "m");
    assert!(close(model.coords[0].range.0, -0.1));
    assert!(close(model.coords[0].range.1, 0.2));
    assert_eq!(model.coords[1].range, (-10.0, 10.0));
    let init = model.init.clone().unwrap_or_default();
    assert!(close(init[0].position, 0.005));
    assert!(close(init[0].velocity, 2.0));
    assert!(close(init[1].position, 0.1));
}

#[test]
fn a_model_without_init_has_none() {
    let model = check(&example_source("wing_pod.vib"));
    assert_eq!(model.init, None);
}

#[test]
fn coordinate_lets_are_not_constant_and_have_rates() {
    let model = check(&example_source("double_pendulum.vib"));
    assert!(model.lets.iter().all(|l| !l.constant && l.value.is_none()));
    let mut rates = Vec::new();
    collect_rates(&model.kinetic[0].expr, &mut rates);
    rates.sort_unstable();
    assert_eq!(rates, [0, 1, 2, 3]);
}

fn collect_rates(expr: &Expr, out: &mut Vec<usize>) {
    match &expr.kind {
        ExprKind::LetRate(i) => out.push(*i),
        ExprKind::Neg(a) | ExprKind::Call(_, a) => collect_rates(a, out),
        ExprKind::Binary(_, a, b) => {
            collect_rates(a, out);
            collect_rates(b, out);
        }
        _ => {}
    }
}

#[test]
fn numbers_are_exact_rationals() {
    let model = check("coord x\nkinetic 1/2*x'^2\nlet a = 49.2e-3\nlet b = 0.125\n");
    let numbers: Vec<Option<(i64, i64)>> = model
        .lets
        .iter()
        .map(|l| match &l.expr.kind {
            ExprKind::Number(n) => n.exact.map(|r| (r.num(), r.den())),
            _ => None,
        })
        .collect();
    assert_eq!(numbers, [Some((123, 2500)), Some((1, 8))]);
    assert!(close(let_value(&model, "a"), 0.0492));
}

#[test]
fn a_model_without_units_is_dimensionless_and_passes() {
    let model = check(&example_source("ode_1_9.vib"));
    assert!(model.coords[0].dimension.is_dimensionless());
    assert_eq!(model.coords[0].si_unit, "");
    let init = model.init.clone().unwrap_or_default();
    assert_eq!((init[0].position, init[0].velocity), (0.0, 0.25));
}

fn depth(expr: &Expr) -> usize {
    match &expr.kind {
        ExprKind::Neg(a) | ExprKind::Call(_, a) => 1 + depth(a),
        ExprKind::Binary(_, a, b) => 1 + depth(a).max(depth(b)),
        _ => 1,
    }
}

#[test]
fn long_chains_are_balanced_and_keep_their_value() {
    // 1 - 2 + 3 - 4 ... and 2 / 3 * 5 / 7 ... in one let each.
    let n = 1000;
    let mut sum = String::from("1");
    let mut expected_sum = 1.0;
    for i in 2..=n {
        let op = if i % 3 == 0 { '+' } else { '-' };
        sum.push_str(&format!(" {op} {i}"));
        expected_sum += if op == '+' { i as f64 } else { -(i as f64) };
    }
    let mut product = String::from("p");
    let mut expected_product = 1.5f64;
    for i in 1..=200 {
        let op = if i % 2 == 0 { '*' } else { '/' };
        product.push_str(&format!("{op}p"));
        expected_product = if op == '*' {
            expected_product * 1.5
        } else {
            expected_product / 1.5
        };
    }
    let source =
        format!("param p = 1.5\ncoord x\nkinetic 1/2*x'^2\nlet s = {sum}\nlet q = {product}\n");
    let model = check(&source);
    let s = &model.lets[0];
    assert!(depth(&s.expr) <= 14, "depth {}", depth(&s.expr));
    assert!(close(s.value.unwrap_or(f64::NAN), expected_sum));
    assert!(matches!(
        s.expr.kind,
        ExprKind::Binary(BinOp::Add | BinOp::Sub, _, _)
    ));
    let q = &model.lets[1];
    assert!(depth(&q.expr) <= 12, "depth {}", depth(&q.expr));
    assert!((q.value.unwrap_or(f64::NAN) - expected_product).abs() < 1e-12);
    // The exact value of a purely numeric chain is kept through balancing.
    let exact = vib::model::eval_constant(&model, &s.expr).unwrap_or(f64::NAN);
    assert!(close(exact, expected_sum));
}

#[test]
fn eval_constant_rejects_coordinate_dependence() {
    let model = check(&example_source("double_pendulum.vib"));
    assert_eq!(eval_constant(&model, &model.lets[0].expr), None);
    assert_eq!(eval_constant(&model, &model.kinetic[0].expr), None);
}

fn set(text: &str) -> Override {
    parse_override(text).unwrap_or_else(|e| panic!("{text}: {e}"))
}

#[test]
fn overrides_use_the_declared_unit_and_refresh_lets() {
    let source = example_source("damped_bolt.vib");
    let model =
        check_source(&source, &[set("m=50"), set("k=1 kN/m")]).unwrap_or_else(|e| panic!("{e:?}"));
    assert!(close(param(&model, "m"), 0.05));
    assert!(close(param(&model, "k"), 1000.0));
    assert!(close(
        let_value(&model, "c_cr"),
        2.0 * (1000.0f64 * 0.05).sqrt()
    ));
    let shaft = check_source(&example_source("shaft.vib"), &[set("d=5 mm")])
        .unwrap_or_else(|e| panic!("{e:?}"));
    assert!(close(param(&shaft, "d"), 0.005));
    assert!(close(
        let_value(&shaft, "J_p"),
        PI * 0.005f64.powi(4) / 32.0
    ));
}

#[test]
fn bad_overrides_are_usage_errors() {
    let source = example_source("damped_bolt.vib");
    let usage = |o: Override| match check_source_detailed(&source, &[o]) {
        Err(CheckError::Usage(error)) => error.to_string(),
        other => panic!("expected a usage error, got {other:?}"),
    };
    assert!(usage(set("kk=1")).contains("did you mean 'k'?"));
    assert!(usage(set("m=1 s")).contains("'m' is kg"));
    assert!(usage(set("x=1")).contains("coordinate"));
    let flat = check_source(&source, &[set("q=1")]);
    assert!(flat.is_err_and(|d| d.len() == 1 && d[0].is_usage()));
}
