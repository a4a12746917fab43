//! Tests of free-decay identification against synthetic decays.

use super::samples::time_unit_of;
use super::*;
use std::f64::consts::PI;
use std::fmt::Write;

/// A deterministic linear congruential generator (Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    /// Uniform in [-1, 1).
    fn next_symmetric(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

struct Decay {
    zeta: f64,
    omega_n: f64,
    amplitude: f64,
    phase: f64,
    offset: f64,
    samples: usize,
    duration: f64,
}

const BOLT: Decay = Decay {
    zeta: 0.05,
    omega_n: 10.0,
    amplitude: 0.02,
    phase: 0.3,
    offset: 1.5,
    samples: 2000,
    duration: 10.0,
};

impl Decay {
    fn omega_d(&self) -> f64 {
        self.omega_n * (1.0 - self.zeta * self.zeta).sqrt()
    }

    /// CSV text of the decay with `noise` × amplitude of uniform noise.
    fn csv(&self, noise: f64, seed: u64) -> String {
        let mut rng = Lcg(seed);
        let mut text = String::from("t,v,x\n");
        for i in 0..self.samples {
            let t = self.duration * i as f64 / (self.samples - 1) as f64;
            let clean = self.amplitude
                * (-self.zeta * self.omega_n * t).exp()
                * (self.omega_d() * t + self.phase).sin();
            let x = self.offset + clean + noise * self.amplitude * rng.next_symmetric();
            writeln!(text, "{t},0,{x}").unwrap();
        }
        text
    }
}

fn relative_error(estimate: f64, exact: f64) -> f64 {
    ((estimate - exact) / exact).abs()
}

#[test]
fn clean_decay_recovers_zeta_and_omega_d() {
    let id = identify(&BOLT.csv(0.0, 0), Some("x")).unwrap();
    assert!(
        relative_error(id.zeta, BOLT.zeta) < 1e-3,
        "zeta {} vs {}",
        id.zeta,
        BOLT.zeta
    );
    assert!(
        relative_error(id.omega_d, BOLT.omega_d()) < 1e-4,
        "omega_d {} vs {}",
        id.omega_d,
        BOLT.omega_d()
    );
    assert!(relative_error(id.omega_n, BOLT.omega_n) < 1e-3);
    assert!(relative_error(id.period, 2.0 * PI / BOLT.omega_d()) < 1e-4);
    // The decrement is δ = 2πζ/√(1 − ζ²) in closed form.
    let delta = 2.0 * PI * BOLT.zeta / (1.0 - BOLT.zeta * BOLT.zeta).sqrt();
    assert!(relative_error(id.delta, delta) < 1e-3);
    assert!(relative_error(id.equilibrium, BOLT.offset) < 1e-6);
    assert_eq!(id.n_peaks, id.peaks.len());
    assert!(id.n_peaks >= 5, "only {} peaks", id.n_peaks);
}

#[test]
fn clean_peaks_lie_on_the_envelope_half_a_period_apart() {
    let id = identify(&BOLT.csv(0.0, 0), Some("x")).unwrap();
    let period = PI / BOLT.omega_d();
    // A crest or trough of A e^(−σt) sin(ω_d t + φ) is where
    // tan(ω_d t + φ) = ω_d/σ, every half period.
    let sigma = BOLT.zeta * BOLT.omega_n;
    let first_crest = ((BOLT.omega_d() / sigma).atan() - BOLT.phase) / BOLT.omega_d();
    let mut previous_cycle = None;
    for (index, [t, x]) in id.peaks.iter().enumerate() {
        let cycle = ((t - first_crest) / period).round();
        if let Some(previous) = previous_cycle {
            assert_eq!(cycle, previous + 1.0, "peak {index} skips a cycle");
        }
        previous_cycle = Some(cycle);
        let exact_t = first_crest + cycle * period;
        assert!((t - exact_t).abs() < 1e-4 * period, "peak {index} at {t}");
        let exact_x = BOLT.amplitude
            * (-sigma * exact_t).exp()
            * (BOLT.omega_d() * exact_t + BOLT.phase).sin();
        assert!(relative_error(*x, exact_x) < 1e-3, "peak {index}: {x}");
    }
    let spread = id.delta_spread.std_dev.unwrap();
    assert!(spread < 1e-3 * id.delta, "viscous decay spread {spread}");
}

#[test]
fn noisy_decay_stays_within_tolerance() {
    for seed in 1..=20 {
        let id = identify(&BOLT.csv(0.01, seed), Some("x")).unwrap();
        assert!(
            relative_error(id.zeta, BOLT.zeta) < 0.05,
            "seed {seed}: zeta {}",
            id.zeta
        );
        assert!(
            relative_error(id.omega_d, BOLT.omega_d()) < 0.005,
            "seed {seed}: omega_d {}",
            id.omega_d
        );
    }
}

#[test]
fn default_column_is_the_second() {
    let text = BOLT.csv(0.0, 0).replace("t,v,x", "t,x,v");
    assert!(identify(&text, Some("v")).is_ok());
    let id_default = identify(&text, None);
    // The second column is now the constant "0": no peaks at all.
    assert!(id_default.is_err());
    let text = BOLT.csv(0.0, 0).replace(",0,", ",").replace("t,v,x", "t,v");
    let id = identify(&text, None).unwrap();
    assert_eq!(id.column, "v");
    assert!(relative_error(id.zeta, BOLT.zeta) < 1e-3);
}

#[test]
fn coulomb_friction_shows_equal_drops() {
    // Linear envelope: x = (A − r t) sin(ω t), peaks fall by a constant.
    let omega: f64 = 8.0;
    let mut text = String::from("t,x\n");
    for i in 0..3000 {
        let t = i as f64 * 0.002;
        let envelope = (1.0 - 0.15 * t).max(0.0);
        writeln!(text, "{t},{}", envelope * (omega * t).sin()).unwrap();
    }
    let id = identify(&text, None).unwrap();
    let drops = &id.drop_spread;
    let decrements = &id.delta_spread;
    assert!(drops.std_dev.unwrap() < 0.05 * drops.min.abs());
    // Successive decrements grow as the amplitude falls.
    assert!(decrements.max > 1.5 * decrements.min);
    assert_eq!(id.verdict, Verdict::Coulomb);
    // The envelope falls 0.15 per second, one period is 2π/8 s.
    let drop = 0.15 * 2.0 * PI / omega;
    let measured = id.drop_per_cycle.unwrap_or(f64::NAN);
    // The crests of (A − r t) sin ωt lie a little off the envelope: 0.2 %.
    assert!(
        relative_error(measured, drop) < 2e-3,
        "{measured} vs {drop}"
    );
    let per_stiffness = id.friction_per_stiffness.unwrap_or(f64::NAN);
    assert!(relative_error(per_stiffness, measured / 4.0) < 1e-12);
}

#[test]
fn time_headers_name_their_unit() {
    let scale = time_unit_of;
    assert_eq!(scale("t"), Ok(("s".to_string(), 1.0)));
    assert_eq!(scale("t_ms"), Ok(("ms".to_string(), 1e-3)));
    assert_eq!(scale("time [ms]"), Ok(("ms".to_string(), 1e-3)));
    assert_eq!(scale("t (s)"), Ok(("s".to_string(), 1.0)));
    assert_eq!(scale("t/us"), Ok(("us".to_string(), 1e-6)));
    assert_eq!(scale("time in ms"), Ok(("ms".to_string(), 1e-3)));
    assert_eq!(scale("t_sample"), Ok(("s".to_string(), 1.0)));
    assert!(scale("t [kg]").is_err());
}

fn error_of(text: &str, column: Option<&str>) -> IdentifyError {
    match identify(text, column) {
        Ok(id) => panic!("expected an error, got {id:?}"),
        Err(error) => error,
    }
}

#[test]
fn empty_file_is_refused() {
    for text in ["", "  \n\n", "\u{feff}"] {
        let error = error_of(text, None);
        assert_eq!(error.line, None);
        assert!(error.kind.to_string().contains("empty"), "{error}");
    }
}

#[test]
fn header_only_is_refused() {
    let error = error_of("t,x\n", None);
    assert!(error.kind.to_string().contains("no data rows"), "{error}");
}

#[test]
fn one_column_is_refused_at_the_header() {
    let error = error_of("t\n0\n1\n", None);
    assert_eq!(error.line, Some(1));
    assert!(error.kind.to_string().contains("1 column"), "{error}");
}

#[test]
fn text_in_a_number_is_located() {
    let error = error_of("t,x\n0,1\n0.1,2\n0.2,abc\n", None);
    assert_eq!(error.line, Some(4));
    assert_eq!(error.column.as_deref(), Some("x"));
    assert_eq!(
        error.to_string(),
        "line 4, column 'x': 'abc' is not a number"
    );
    let error = error_of("t,x\n0,1\nzero,2\n", None);
    assert_eq!((error.line, error.column.as_deref()), (Some(3), Some("t")));
}

#[test]
fn non_finite_and_missing_values_are_located() {
    let error = error_of("t,x\n0,1\n0.1,NaN\n", None);
    assert_eq!(error.line, Some(3));
    assert!(
        error.kind.to_string().contains("not a finite number"),
        "{error}"
    );
    let error = error_of("t,x\n0,1\n0.1,inf\n", None);
    assert!(
        error.kind.to_string().contains("not a finite number"),
        "{error}"
    );
    let error = error_of("t,x\n0,1\n0.1,\n", None);
    assert_eq!(error.line, Some(3));
    assert!(error.kind.to_string().contains("missing"), "{error}");
    let error = error_of("t,x\n0,1\n0.1\n", None);
    assert_eq!(error.line, Some(3));
    assert!(error.kind.to_string().contains("1 field"), "{error}");
}

#[test]
fn decreasing_time_names_the_line() {
    let error = error_of("t,x\n0,1\n0.2,2\n0.1,3\n", None);
    assert_eq!(error.line, Some(4));
    assert_eq!(error.column.as_deref(), Some("t"));
    assert!(error.kind.to_string().contains("line 3"), "{error}");
    let error = error_of("t,x\n0,1\n0,2\n", None);
    assert_eq!(error.line, Some(3));
}

#[test]
fn a_single_peak_is_refused() {
    let mut text = String::from("t,x\n");
    for i in 0..100 {
        let t = i as f64 * 0.01;
        writeln!(text, "{t},{}", (PI * t).sin()).unwrap();
    }
    let error = error_of(&text, None);
    assert!(error.kind.to_string().contains("found 1 crest"), "{error}");
}

#[test]
fn a_flat_signal_has_no_peaks() {
    let error = error_of("t,x\n0,1\n1,1\n2,1\n3,1\n", None);
    assert!(error.kind.to_string().contains("found 0 crest"), "{error}");
}

#[test]
fn unknown_column_lists_the_columns_and_suggests() {
    let error = error_of("t,theta,x\n0,1,2\n", Some("tehta"));
    assert_eq!(error.column.as_deref(), Some("tehta"));
    assert!(error.kind.to_string().contains("'theta', 'x'"), "{error}");
    assert!(
        error.kind.to_string().contains("did you mean 'theta'?"),
        "{error}"
    );
    let error = error_of("t,theta,x\n0,1,2\n", Some("velocity"));
    assert!(!error.kind.to_string().contains("did you mean"), "{error}");
    let error = error_of("t,x\n0,1\n", Some("t"));
    assert!(error.kind.to_string().contains("time column"), "{error}");
}

#[test]
fn json_keys_follow_the_spec_order() {
    let id = identify(&BOLT.csv(0.0, 0), Some("x")).unwrap();
    let json = serde_json::to_string(&id).unwrap();
    let keys = [
        "\"peaks\":[[",
        "\"delta\":",
        "\"zeta\":",
        "\"omega_d\":",
        "\"omega_n\":",
        "\"period\":",
    ];
    let positions: Vec<usize> = keys.iter().map(|k| json.find(k).unwrap()).collect();
    assert_eq!(positions[0], 1, "{json}");
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{json}");
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    // serde_json's default parser may be off by an ulp.
    let zeta = value["zeta"].as_f64().unwrap();
    assert!(relative_error(zeta, id.zeta) < 1e-15);
    let first_peak = value["peaks"][0][1].as_f64().unwrap();
    assert!(relative_error(first_peak, id.peaks[0][1]) < 1e-15);
    assert_eq!(value["n_peaks"].as_u64(), Some(id.n_peaks as u64));
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config::with_cases(64))]
    #[test]
    fn clean_decays_are_recovered(
        zeta in 0.005f64..0.2,
        omega_n in 1.0f64..100.0,
        phase in 0.0f64..(2.0 * PI),
        offset in -10.0f64..10.0,
        amplitude in 1e-3f64..1e3,
    ) {
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        // Long enough to reach 10% of the first crest, 200 samples a period.
        let delta = 2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt();
        let periods = (10.0f64.ln() / delta).ceil() + 3.0;
        let decay = Decay {
            zeta,
            omega_n,
            amplitude,
            phase,
            offset,
            samples: (periods * 200.0) as usize,
            duration: periods * 2.0 * PI / omega_d,
        };
        let id = identify(&decay.csv(0.0, 0), Some("x")).unwrap();
        proptest::prop_assert!(relative_error(id.zeta, zeta) < 1e-3, "zeta {} vs {zeta}", id.zeta);
        proptest::prop_assert!(relative_error(id.omega_d, omega_d) < 1e-4, "omega_d {} vs {omega_d}", id.omega_d);
    }
}

proptest::proptest! {
    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}", column in proptest::option::of("\\PC{0,8}")) {
        let _ = identify(&text, column.as_deref());
    }

    #[test]
    fn numeric_tables_never_panic(rows in proptest::collection::vec((-1e308f64..1e308, -1e308f64..1e308), 0..60)) {
        let mut text = String::from("t,x\n");
        for (t, x) in rows {
            text.push_str(&format!("{t},{x}\n"));
        }
        let _ = identify(&text, None);
    }
}

#[test]
fn the_problems_carry_their_data() {
    use super::IdentifyProblem;
    assert_eq!(
        error_of("t,x\n0,1\n0.1,NaN\n", None).kind,
        IdentifyProblem::NotFinite {
            field: "NaN".to_string()
        }
    );
    assert_eq!(
        error_of("t,x\n0,1\n0.1,\n", None).kind,
        IdentifyProblem::MissingValue
    );
    assert_eq!(error_of("", None).kind, IdentifyProblem::Empty);
    assert_eq!(error_of("t,x\n", None).kind, IdentifyProblem::NoDataRows);
    assert_eq!(
        error_of("t,x,y\n0,1,2\n", Some("t")).kind,
        IdentifyProblem::TimeColumnChosen
    );
    assert_eq!(
        error_of("t,x,x\n0,1,2\n", Some("x")).kind,
        IdentifyProblem::DuplicateColumn
    );
    let long = "a".repeat(60);
    let error = error_of(&format!("t,x\n0,1\n0.1,{long}\n"), None);
    let IdentifyProblem::NotANumber { field } = &error.kind else {
        panic!("{error:?}")
    };
    assert_eq!(field.chars().count(), 41);
    assert!(field.ends_with('…'));
}
