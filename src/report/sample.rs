//! The reports of `vib sample` (§3.10): the text (per mode the statistics
//! of ω_n, f_n and ζ and the rank-correlation sensitivities; the labels'
//! probabilities with their 95 % Wilson intervals), the JSON
//! `{"n", "seed", "modes", "labels"}` (a shard's adds `"shard"`, the run's
//! description and every sample in index order), the reading of a shard's
//! JSON back for `--merge`, and the histograms.

use serde_json::{Map, Value, json};

use crate::analysis::format_number;
use crate::analysis::sample::{
    Distribution, DistributionKind, ModeValues, SampleResult, SampleRun, Shard, Statistics,
    Summary, summarise,
};
use crate::analysis::study::PointLabel;
use crate::analysis::{Stability, driver::describe_point};
use crate::report::study_plot::{Histogram, histogram_plot};

fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn optional(x: Option<f64>) -> Value {
    x.map_or(Value::Null, number)
}

fn statistics_json(s: &Option<Statistics>) -> Value {
    match s {
        Some(s) => json!({
            "mean": number(s.mean), "sd": number(s.sd),
            "q05": number(s.q05), "q50": number(s.q50), "q95": number(s.q95),
        }),
        None => Value::Null,
    }
}

/// The JSON of a run (a shard's with its samples), with a final newline.
pub fn sample_json_text(run: &SampleRun) -> Result<String, serde_json::Error> {
    let summary = summarise(run);
    let mut object = Map::new();
    object.insert("n".into(), json!(run.n));
    object.insert("seed".into(), json!(run.seed));
    let modes: Vec<Value> = summary
        .modes
        .iter()
        .map(|m| {
            let sensitivity: Map<String, Value> = m
                .sensitivity
                .iter()
                .map(|(name, rho)| (name.clone(), optional(*rho)))
                .collect();
            json!({
                "omega_n": statistics_json(&m.omega_n),
                "f_n": statistics_json(&m.f_n),
                "zeta": statistics_json(&m.zeta),
                "sensitivity": sensitivity,
            })
        })
        .collect();
    object.insert("modes".into(), Value::Array(modes));
    let labels: Map<String, Value> = summary
        .labels
        .iter()
        .map(|l| {
            (
                l.label.label().to_string(),
                json!({"p": number(l.p), "ci": [number(l.ci[0]), number(l.ci[1])]}),
            )
        })
        .collect();
    object.insert("labels".into(), Value::Object(labels));
    if let Some(shard) = run.shard {
        object.insert(
            "shard".into(),
            json!({"index": shard.index, "count": shard.count}),
        );
        object.insert("model".into(), json!(run.title));
        object.insert("coordinates".into(), json!(run.coordinates));
        object.insert(
            "equilibrium".into(),
            run.equilibrium.as_ref().map_or(Value::Null, |q| {
                json!(q.iter().map(|&v| number(v)).collect::<Vec<_>>())
            }),
        );
        let distributions: Vec<Value> = run
            .distributions
            .iter()
            .zip(&run.units)
            .map(|(d, unit)| json!({"name": d.name, "dist": d.kind.to_string(), "unit": unit}))
            .collect();
        object.insert("distributions".into(), Value::Array(distributions));
        let samples: Vec<Value> = run
            .samples
            .iter()
            .map(|s| {
                json!({
                    "index": s.index,
                    "parameters": s.parameters.iter().map(|&v| number(v)).collect::<Vec<_>>(),
                    "label": s.label.label(),
                    "modes": s.modes.iter().map(|m| json!({
                        "omega_n": optional(m.omega_n),
                        "f_n": optional(m.f_n),
                        "zeta": optional(m.zeta),
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        object.insert("samples".into(), Value::Array(samples));
    }
    Ok(format!(
        "{}\n",
        serde_json::to_string_pretty(&Value::Object(object))?
    ))
}

/// A label by its snake_case name.
fn label_named(name: &str) -> Option<PointLabel> {
    [
        Stability::AsymptoticallyStable,
        Stability::Stable,
        Stability::Undetermined,
        Stability::UnstableFlutter,
        Stability::UnstableDivergent,
    ]
    .into_iter()
    .map(PointLabel::Stability)
    .chain(std::iter::once(PointLabel::NoEquilibrium))
    .find(|l| l.label() == name)
}

/// Reads a shard's JSON back (`vib sample --shard I/K --json`); the
/// message says what is missing.
pub fn read_shard(text: &str) -> Result<SampleRun, String> {
    let value: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let field = |name: &str| value.get(name).ok_or_else(|| format!("no \"{name}\""));
    let uint = |v: &Value, what: &str| {
        v.as_u64()
            .ok_or_else(|| format!("\"{what}\" is not a count"))
    };
    let n = uint(field("n")?, "n")?;
    let seed = uint(field("seed")?, "seed")?;
    let shard = field("shard").map_err(|_| {
        "not a shard (it has no \"shard\": run with --shard I/K --json)".to_string()
    })?;
    let shard = Shard {
        index: uint(shard.get("index").unwrap_or(&Value::Null), "shard.index")?,
        count: uint(shard.get("count").unwrap_or(&Value::Null), "shard.count")?,
    };
    let title = field("model")?.as_str().map(str::to_string);
    let coordinates: Vec<String> = field("coordinates")?
        .as_array()
        .ok_or("\"coordinates\" is not a list")?
        .iter()
        .map(|c| {
            c.as_str()
                .map(str::to_string)
                .ok_or("a coordinate is not a name")
        })
        .collect::<Result<_, _>>()?;
    let floats =
        |v: &Value| -> Option<Vec<f64>> { v.as_array()?.iter().map(Value::as_f64).collect() };
    let equilibrium = field("equilibrium")?;
    let equilibrium = if equilibrium.is_null() {
        None
    } else {
        Some(floats(equilibrium).ok_or("\"equilibrium\" is not a list of numbers")?)
    };
    let mut distributions = Vec::new();
    let mut units = Vec::new();
    for d in field("distributions")?
        .as_array()
        .ok_or("\"distributions\" is not a list")?
    {
        let name = d
            .get("name")
            .and_then(Value::as_str)
            .ok_or("a distribution has no name")?;
        let dist = d
            .get("dist")
            .and_then(Value::as_str)
            .ok_or("a distribution has no \"dist\"")?;
        distributions.push(Distribution {
            name: name.to_string(),
            kind: DistributionKind::parse(dist)?,
        });
        units.push(
            d.get("unit")
                .and_then(Value::as_str)
                .unwrap_or("")
                .to_string(),
        );
    }
    let mut samples = Vec::new();
    for s in field("samples")?
        .as_array()
        .ok_or("\"samples\" is not a list")?
    {
        let index = uint(s.get("index").unwrap_or(&Value::Null), "index")?;
        let parameters = floats(s.get("parameters").unwrap_or(&Value::Null))
            .ok_or_else(|| format!("sample {index}: \"parameters\" is not a list of numbers"))?;
        let label = s
            .get("label")
            .and_then(Value::as_str)
            .and_then(label_named)
            .ok_or_else(|| format!("sample {index}: no known \"label\""))?;
        let mut modes = Vec::new();
        for m in s
            .get("modes")
            .and_then(Value::as_array)
            .ok_or_else(|| format!("sample {index}: no \"modes\""))?
        {
            modes.push(ModeValues {
                omega_n: m.get("omega_n").and_then(Value::as_f64),
                f_n: m.get("f_n").and_then(Value::as_f64),
                zeta: m.get("zeta").and_then(Value::as_f64),
            });
        }
        samples.push(SampleResult {
            index,
            parameters,
            label,
            modes,
        });
    }
    Ok(SampleRun {
        title,
        n,
        seed,
        distributions,
        units,
        shard: Some(shard),
        samples,
        equilibrium,
        coordinates,
    })
}

fn stat_row(name: &str, s: &Option<Statistics>) -> String {
    match s {
        Some(s) => format!(
            "  {name:<11}{:>12}{:>12}{:>12}{:>12}{:>12}\n",
            format_number(s.mean),
            format_number(s.sd),
            format_number(s.q05),
            format_number(s.q50),
            format_number(s.q95)
        ),
        None => format!("  {name:<11}{:>12}\n", "-"),
    }
}

/// The text report.
pub fn sample_text(run: &SampleRun) -> String {
    let summary: Summary = summarise(run);
    let mut out = String::new();
    if let Some(title) = &run.title {
        out.push_str(&format!("{title}\n"));
    }
    let dists: Vec<String> = run
        .distributions
        .iter()
        .zip(&run.units)
        .map(|(d, unit)| {
            if unit.is_empty() {
                format!("{} ~ {}", d.name, d.kind)
            } else {
                format!("{} ~ {} {unit}", d.name, d.kind)
            }
        })
        .collect();
    let part = match run.shard {
        Some(s) => format!(", shard {}/{}", s.index, s.count),
        None => String::new(),
    };
    out.push_str(&format!(
        "{} of {} samples (seed {}{part}): {}\n",
        summary.count,
        run.n,
        run.seed,
        dists.join(", ")
    ));
    if let Some(q) = &run.equilibrium {
        out.push_str(&format!(
            "branch followed from {} (at the nominal parameters)\n",
            describe_point(&run.coordinates, q)
        ));
    }
    for (k, mode) in summary.modes.iter().enumerate() {
        out.push_str(&format!(
            "\n{:<13}{:>12}{:>12}{:>12}{:>12}{:>12}\n",
            format!("mode {}", k + 1),
            "mean",
            "sd",
            "q05",
            "q50",
            "q95"
        ));
        out.push_str(&stat_row("ωn [rad/s]", &mode.omega_n));
        out.push_str(&stat_row("fn [Hz]", &mode.f_n));
        out.push_str(&stat_row("ζ", &mode.zeta));
        if let Some(s) = &mode.omega_n
            && s.count < summary.count
        {
            out.push_str(&format!(
                "  (ωn in {} of {} samples)\n",
                s.count, summary.count
            ));
        }
        let mut ranked: Vec<&(String, Option<f64>)> = mode.sensitivity.iter().collect();
        ranked.sort_by(|a, b| {
            let m = |x: &Option<f64>| x.map_or(-1.0, f64::abs);
            m(&b.1).total_cmp(&m(&a.1))
        });
        let parts: Vec<String> = ranked
            .iter()
            .map(|(name, rho)| match rho {
                Some(r) => format!("{name} {}", format_number(*r)),
                None => format!("{name} -"),
            })
            .collect();
        if !parts.is_empty() {
            out.push_str(&format!(
                "  rank correlation with ωn (Spearman): {}\n",
                parts.join(", ")
            ));
        }
    }
    out.push_str("\nstability (probability, 95 % Wilson score interval):\n");
    let width = summary
        .labels
        .iter()
        .map(|l| l.label.label().len())
        .max()
        .unwrap_or(0);
    for l in &summary.labels {
        out.push_str(&format!(
            "  {:<width$}  p = {:<8} [{}, {}]  ({} samples)\n",
            l.label.label(),
            format_number(l.p),
            format_number(l.ci[0]),
            format_number(l.ci[1]),
            l.count
        ));
    }
    out
}

/// Histograms of each mode's ω_n and ζ, as an SVG document.
pub fn sample_plot(run: &SampleRun) -> String {
    let summary = summarise(run);
    let mut panels = Vec::new();
    let quantiles = |s: &Option<Statistics>| s.map_or([f64::NAN; 3], |s| [s.q05, s.q50, s.q95]);
    for (k, mode) in summary.modes.iter().enumerate() {
        let pick = |f: fn(&ModeValues) -> Option<f64>| -> Vec<f64> {
            run.samples
                .iter()
                .filter_map(|s| s.modes.get(k).and_then(f))
                .collect()
        };
        panels.push(Histogram {
            label: format!("ωn of mode {} [rad/s]", k + 1),
            values: pick(|m| m.omega_n),
            quantiles: quantiles(&mode.omega_n),
        });
        panels.push(Histogram {
            label: format!("ζ of mode {}", k + 1),
            values: pick(|m| m.zeta),
            quantiles: quantiles(&mode.zeta),
        });
    }
    let title = format!(
        "{}{} samples",
        run.title
            .as_ref()
            .map_or(String::new(), |t| format!("{t}: ")),
        summary.count
    );
    histogram_plot(&title, &panels, 2)
}
