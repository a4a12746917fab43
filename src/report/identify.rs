//! The plain-text report of `vib identify`.

use serde_json::{Map, Value};

use crate::analysis::driver::describe_point;
use crate::analysis::format_number;
use crate::analysis::identify::{Identification, ModelComparison, Spread, Verdict};

/// A readable report of an identification: the peaks, δ, ζ, ω_d, ω_n (rad/s
/// and Hz), the period, and the spread of the per-cycle estimates.
pub fn render_text(id: &Identification) -> String {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut out = String::new();
    let mut line = |text: String| {
        out.push_str(&text);
        out.push('\n');
    };
    line(format!(
        "free decay of column '{}' about equilibrium {}: {} crests and troughs",
        id.column,
        number(id.equilibrium),
        id.n_peaks
    ));
    line(format!("  {:>4}  {:>14}  {:>14}", "#", "t [s]", "x"));
    for (index, [t, x]) in id.peaks.iter().enumerate() {
        line(format!(
            "  {index:>4}  {:>14}  {:>14}",
            number(*t),
            number(*x)
        ));
    }
    if id.time_unit != "s" {
        line(format!(
            "time read in {} (the time column's header), shown in s",
            id.time_unit
        ));
    }
    match (id.verdict, id.drop_per_cycle, id.friction_per_stiffness) {
        (Verdict::Coulomb, Some(drop), Some(per_stiffness)) => {
            line(
                "verdict: Coulomb friction: the crests and troughs fall by equal drops, on a straight line"
                    .to_string(),
            );
            line(format!("drop per cycle = {}", number(drop)));
            line(format!(
                "friction force per unit stiffness F/k = drop/4 = {}",
                number(per_stiffness)
            ));
            line(format!(
                "(δ = {} and ζ = {} describe viscous damping, and mean nothing here)",
                number(id.delta),
                number(id.zeta)
            ));
        }
        (verdict, ..) => {
            line(format!(
                "verdict: {}",
                match verdict {
                    Verdict::Viscous =>
                        "viscous damping: the crests and troughs fall by equal ratios (equal δ_i)",
                    Verdict::Growing =>
                        "growing: the crests and troughs rise (negative damping, ζ < 0)",
                    _ =>
                        "unclear: neither equal ratios (viscous) nor equal drops (Coulomb) fit clearly better",
                }
            ));
            line(format!("logarithmic decrement δ = {}", number(id.delta)));
            line(format!("damping ratio ζ = {}", number(id.zeta)));
        }
    }
    line(format!(
        "damped frequency ω_d = {} rad/s ({} Hz)",
        number(id.omega_d),
        number(id.omega_d / two_pi)
    ));
    line(format!(
        "natural frequency ω_n = {} rad/s ({} Hz)",
        number(id.omega_n),
        number(id.omega_n / two_pi)
    ));
    line(format!("period = {} s", number(id.period)));
    line(format!(
        "successive δ_i = 2 ln(|x_i|/|x_(i+1)|), per half cycle: {} (equal for viscous damping)",
        spread_text(&id.delta_spread)
    ));
    line(format!(
        "successive drops 2(|x_i| - |x_(i+1)|), per half cycle: {} (equal for Coulomb friction)",
        spread_text(&id.drop_spread)
    ));
    out
}

fn spread_text(spread: &Spread) -> String {
    let std_dev = spread
        .std_dev
        .map(number)
        .unwrap_or_else(|| "n/a".to_owned());
    format!(
        "min {}, max {}, std dev {}",
        number(spread.min),
        number(spread.max),
        std_dev
    )
}

/// Six significant digits, in scientific notation for very small or large
/// magnitudes.
fn number(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 {
        "0".to_owned()
    } else if !(1e-4..1e6).contains(&magnitude) {
        format!("{value:.5e}")
    } else {
        let digits_before = magnitude.log10().floor() as i32 + 1;
        let decimals = usize::try_from(6 - digits_before).unwrap_or(0);
        format!("{value:.decimals$}")
    }
}

/// `vib identify --json`: the identification's keys, then with `--model`
/// a `model` object (`file`, `equilibrium`, `omega_n`, `zeta` and the
/// relative differences).
pub fn identify_json(
    measured: &Identification,
    comparison: Option<(&str, &ModelComparison)>,
) -> Result<String, serde_json::Error> {
    let mut object = match serde_json::to_value(measured)? {
        Value::Object(object) => object,
        _ => Map::new(),
    };
    if let Some((file_name, comparison)) = comparison {
        object.insert("model".to_string(), comparison_json(file_name, comparison));
    }
    let mut text = serde_json::to_string_pretty(&Value::Object(object))?;
    text.push('\n');
    Ok(text)
}

fn json_number(value: f64) -> Value {
    serde_json::Number::from_f64(value).map_or(Value::Null, Value::Number)
}

fn comparison_json(file_name: &str, comparison: &ModelComparison) -> Value {
    let equilibrium: Map<String, Value> = comparison
        .coordinates
        .iter()
        .zip(&comparison.point)
        // + 0.0 turns −0 into 0, as analyze prints it.
        .map(|(name, value)| (name.clone(), json_number(value + 0.0)))
        .collect();
    let optional = |value: Option<f64>| value.map_or(Value::Null, json_number);
    let mut object = Map::new();
    object.insert("file".to_string(), Value::String(file_name.to_string()));
    object.insert("equilibrium".to_string(), Value::Object(equilibrium));
    object.insert("omega_n".to_string(), json_number(comparison.omega_n));
    object.insert("zeta".to_string(), optional(comparison.zeta));
    object.insert(
        "omega_n_difference".to_string(),
        optional(comparison.omega_n_difference),
    );
    object.insert(
        "zeta_difference".to_string(),
        optional(comparison.zeta_difference),
    );
    Value::Object(object)
}

fn percent(difference: Option<f64>) -> String {
    difference.map_or_else(
        || "-".to_string(),
        |d| format!("{}%", format_number(100.0 * d)),
    )
}

/// The text block under the identification: model, measured, difference.
pub fn comparison_text(
    file_name: &str,
    comparison: &ModelComparison,
    measured: &Identification,
) -> String {
    let rows = [
        (
            "ω_n [rad/s]",
            format_number(comparison.omega_n),
            format_number(measured.omega_n),
            percent(comparison.omega_n_difference),
        ),
        (
            "ζ",
            comparison
                .zeta
                .map_or_else(|| "-".to_string(), format_number),
            format_number(measured.zeta),
            percent(comparison.zeta_difference),
        ),
    ];
    let mut out = format!(
        "compared with {file_name} (equilibrium {}, mode 1):\n",
        describe_point(&comparison.coordinates, &comparison.point)
    );
    out.push_str(&format!(
        "  {:<12} {:>12} {:>12} {:>12}\n",
        "", "model", "measured", "difference"
    ));
    for (name, model, measured, difference) in rows {
        let pad = 12usize.saturating_sub(name.chars().count());
        out.push_str(&format!(
            "  {name}{} {model:>12} {measured:>12} {difference:>12}\n",
            " ".repeat(pad)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::identify::identify;

    /// A sampled viscous decay, x = e^(−ζωt) cos(ω_d t), as CSV text.
    fn decay_csv() -> String {
        let (zeta, omega_n) = (0.05_f64, 10.0_f64);
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let mut csv = String::from("t,x\n");
        for i in 0..4000 {
            let t = f64::from(i) * 1e-3;
            let x = (-zeta * omega_n * t).exp() * (omega_d * t).cos();
            csv.push_str(&format!("{t},{x}\n"));
        }
        csv
    }

    #[test]
    fn text_report_shows_every_quantity() {
        let id = identify(&decay_csv(), Some("x")).unwrap();
        let text = render_text(&id);
        for needle in [
            "δ =", "ζ =", "ω_d =", "ω_n =", "rad/s", "Hz", "period =", "std dev",
        ] {
            assert!(text.contains(needle), "missing {needle} in\n{text}");
        }
        assert!(text.contains(&number(id.zeta)));
        assert!(text.contains("verdict: viscous"), "{text}");
        assert_eq!(text.lines().count(), id.n_peaks + 10);
    }

    #[test]
    fn numbers_have_six_significant_digits() {
        assert_eq!(number(0.0), "0");
        assert_eq!(number(9.98749), "9.98749");
        assert_eq!(number(0.0500001), "0.0500001");
        assert_eq!(number(132.0341), "132.034");
        assert_eq!(number(-1.5e-7), "-1.50000e-7");
    }
}
