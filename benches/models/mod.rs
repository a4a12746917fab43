//! Models generated for the benchmarks, shared by them (each bench uses a
//! part, hence the allowance below).
#![allow(dead_code)]

/// The N-link planar pendulum written with Cartesian lets:
/// X1 = l1*sin(q1), Y1 = -l1*cos(q1), X_i = X_{i-1} + l_i*sin(q_i),
/// Y_i = Y_{i-1} - l_i*cos(q_i); T = Σ 1/2*m_i*(X_i'^2 + Y_i'^2),
/// V = Σ m_i*g*Y_i. `range` is appended to each `coord` (`""` for the default).
pub fn pendulum(gravity: f64, masses: &[f64], lengths: &[f64], range: &str) -> String {
    let links = masses.len().min(lengths.len());
    let mut source = format!("model \"{links}-link pendulum\"\nparam g = {gravity} m/s^2\n");
    for i in 1..=links {
        source.push_str(&format!(
            "param m{i} = {} kg\nparam l{i} = {} m\n",
            masses[i - 1],
            lengths[i - 1]
        ));
    }
    for i in 1..=links {
        source.push_str(&format!("coord q{i} rad{range}\n"));
    }
    source.push_str("let X1 = l1*sin(q1)\nlet Y1 = -l1*cos(q1)\n");
    for i in 2..=links {
        let p = i - 1;
        source.push_str(&format!("let X{i} = X{p} + l{i}*sin(q{i})\n"));
        source.push_str(&format!("let Y{i} = Y{p} - l{i}*cos(q{i})\n"));
    }
    for i in 1..=links {
        source.push_str(&format!("kinetic 1/2*m{i}*(X{i}'^2 + Y{i}'^2)\n"));
        source.push_str(&format!("potential m{i}*g*Y{i}\n"));
    }
    source
}

/// The N-link pendulum with unit masses and lengths, coordinates in [-1, 1].
pub fn uniform_pendulum(links: usize) -> String {
    pendulum(9.81, &vec![1.0; links], &vec![1.0; links], " in [-1, 1]")
}
