//! The Lagrange equations of small hand-built systems in the symbolic store,
//! compared as printed text with the textbook forms.

use vib::mechanics::lagrange::*;
use vib::symbolic::*;

fn eq_text(s: &mut Store, t: Id, v: Id, d: Id) -> Vec<String> {
    let n = s.coordinates().len();
    let zero = s.zero();
    let e = Energies {
        kinetic: t,
        potential: v,
        dissipation: d,
        forces: vec![zero; n],
    };
    lagrange_equations(s, &e)
        .iter()
        .map(|d| {
            let c = s.collect_motion(d.equation);
            s.text(c)
        })
        .collect()
}

#[test]
fn pendulum() {
    let mut s = Store::new();
    let m = s.constant("m", 1.0);
    let g = s.constant("g", 9.81);
    let l = s.constant("l", 2.0);
    let [th, _, _] = s.coordinate("θ");
    let t = s.parse("1/2*m*l^2*θ'^2").unwrap();
    let v = s.parse("m*g*l*(1 - cos(θ))").unwrap();
    let z = s.zero();
    let _ = (m, g, l, th);
    assert_eq!(eq_text(&mut s, t, v, z), vec!["m*l^2*θ'' + m*g*l*sin(θ)"]);
}

#[test]
fn massive_spring_and_disk() {
    let mut s = Store::new();
    s.constant("m", 1.0);
    s.constant("m_s", 1.0);
    s.constant("k", 1.0);
    s.constant("c", 1.0);
    s.coordinate("x");
    let t = s.parse("1/2*m*x'^2 + 1/2*(m_s/3)*x'^2").unwrap();
    let v = s.parse("1/2*k*x^2").unwrap();
    let d = s.parse("1/2*c*x'^2").unwrap();
    assert_eq!(
        eq_text(&mut s, t, v, d),
        vec!["(m + m_s/3)*x'' + c*x' + k*x"]
    );

    let mut s = Store::new();
    s.constant("J", 1.0);
    s.constant("m", 1.0);
    s.constant("k", 1.0);
    s.constant("r", 1.0);
    s.coordinate("θ");
    let t = s.parse("1/2*J*θ'^2 + 1/2*m*(r*θ')^2").unwrap();
    let v = s.parse("1/2*k*(r*θ)^2").unwrap();
    let z = s.zero();
    assert_eq!(eq_text(&mut s, t, v, z), vec!["(J + m*r^2)*θ'' + k*r^2*θ"]);
}

#[test]
fn double_pendulum_cartesian() {
    let mut s = Store::new();
    s.constant("m1", 1.0);
    s.constant("m2", 1.0);
    s.constant("l1", 1.0);
    s.constant("l2", 1.0);
    s.constant("g", 1.0);
    let [q1, v1, _] = s.coordinate("θ1");
    let [q2, v2, _] = s.coordinate("θ2");
    let _ = (q1, q2, v1, v2);
    let x1 = s.parse("l1*sin(θ1)").unwrap();
    let y1 = s.parse("-l1*cos(θ1)").unwrap();
    let x2 = s.parse("l1*sin(θ1) + l2*sin(θ2)").unwrap();
    let y2 = s.parse("-l1*cos(θ1) - l2*cos(θ2)").unwrap();
    let dx1 = s.time_derivative(x1);
    let dy1 = s.time_derivative(y1);
    let dx2 = s.time_derivative(x2);
    let dy2 = s.time_derivative(y2);
    let m1 = s.parse("m1").unwrap();
    let m2 = s.parse("m2").unwrap();
    let half = s.rational(1, 2);
    let a = s.powi(dx1, 2);
    let b = s.powi(dy1, 2);
    let c = s.powi(dx2, 2);
    let d = s.powi(dy2, 2);
    let s1 = s.add2(a, b);
    let s2 = s.add2(c, d);
    let t1 = s.mul(&[half, m1, s1]);
    let t2 = s.mul(&[half, m2, s2]);
    let t = s.add2(t1, t2);
    let t = s.simplify(t);
    println!("T = {}", s.text(t));
    let g = s.parse("g").unwrap();
    let v = s
        .parse("m1*g*(-l1*cos(θ1)) + m2*g*(-l1*cos(θ1) - l2*cos(θ2))")
        .unwrap();
    let _ = g;
    let z = s.zero();
    let eqs = eq_text(&mut s, t, v, z);
    for e in &eqs {
        println!("{e}");
        assert!(!e.contains("^2)") && !e.contains("sin(θ1)^2"), "{e}");
        assert!(e.contains("θ1 - θ2"), "{e}");
    }
}

#[test]
fn forcing_terms_print_after_the_coordinates() {
    let source = "param m = 1 kg\nparam k = 1 N/m\nparam F = 1 N\nparam w = 2 1/s\ncoord x m\n\
                  kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\nforce x = F*sin(w*t)\n";
    let model = vib::model::check_source(source, &[]).expect("valid");
    let derived = vib::mechanics::derive(&model).expect("derivable");
    assert_eq!(derived.equation_texts(), ["m*x'' + k*x - F*sin(w*t) = 0"]);
}
