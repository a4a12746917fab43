//! What a student meets, second round (issue 26): frequencies in Hz used as
//! rad/s, numbers that cancel, long runs, identify on clean decays, hints
//! that help, plot names, units in the output, and the notes owed.

use crate::common::{scratch_file, vib};

/// stdout, stderr and the exit status of `vib ARGS`.
fn run(args: &[&str]) -> (String, String, i32) {
    let output = vib()
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("vib {args:?} did not run: {error}"));
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
        output.status.code().unwrap_or(-1),
    )
}

/// Writes a model to a scratch file and returns its path as text.
fn model_file(tag: &str, source: &str) -> String {
    scratch_file(tag, "model.vib", source).display().to_string()
}

const DRIVEN_IN_HZ: &str = "param m = 1 kg\nparam k = 400 N/m\nparam F0 = 1 N\nparam f = 3.1831 Hz\n\
    coord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\nforce x = F0*cos(f*t)\n";

#[test]
fn a_parameter_in_hz_multiplying_t_inside_cos_is_warned_about_at_check_time() {
    let file = model_file("hz", DRIVEN_IN_HZ);
    let (text, stderr, status) = run(&["check", &file]);
    assert_eq!(status, 0, "{stderr}");
    assert!(text.starts_with("ok:"), "{text}");
    let warning = "`f` is in Hz (cycles per second) but multiplies t inside cos: \
                   write `2*pi*f*t`, or declare it in rad/s";
    assert!(stderr.contains("warning"), "{stderr}");
    assert!(stderr.contains(warning), "missing '{warning}' in\n{stderr}");
    // Written with the 2π, or in rad/s, there is nothing to warn about.
    for fixed in [
        DRIVEN_IN_HZ.replace("cos(f*t)", "cos(2*pi*f*t)"),
        DRIVEN_IN_HZ.replace("3.1831 Hz", "20 rad/s"),
    ] {
        let file = model_file("hz-fixed", &fixed);
        let (_, stderr, status) = run(&["check", &file]);
        assert_eq!(status, 0, "{stderr}");
        assert!(!stderr.contains("warning"), "{stderr}");
    }
}

#[test]
fn a_whole_number_initial_angle_between_3_and_a_turn_gets_the_degrees_warning() {
    let pendulum = |start: &str| {
        format!(
            "param m = 1 kg\nparam g = 9.81 m/s^2\nparam l = 1 m\ncoord θ rad\n\
             kinetic 1/2*m*l^2*θ'^2\npotential m*g*l*(1 - cos(θ))\ninit θ = {start}\n"
        )
    };
    let file = model_file("deg5", &pendulum("5"));
    let (_, stderr, status) = run(&["check", &file]);
    assert_eq!(status, 0, "{stderr}");
    assert!(stderr.contains("warning"), "{stderr}");
    assert!(stderr.contains("`5 deg`"), "{stderr}");
    // 2.5 rad and 3.5 rad are plausible radians; 2 is below 3.
    for start in ["2", "3.5", "0.5"] {
        let file = model_file("deg-ok", &pendulum(start));
        let (_, stderr, _) = run(&["check", &file]);
        assert!(!stderr.contains("warning"), "{start}: {stderr}");
    }
}
