//! The plots of `simulate --plot`, `simulate --phase-plot` and `frf --plot`
//! read back from the SVG: one panel per unit, legends outside the data,
//! curves at sub-pixel precision, the energy panel, the phase portrait's
//! data, the `--linear` title, a continuous Bode phase.

use crate::common::{example, scratch_file, vib};

/// A cart on a spring (m) carrying a pendulum (rad).
const CART: &str = "model \"Cart with a pendulum\"
param M = 2 kg
param m = 0.5 kg
param l = 0.4 m
param k = 50 N/m
param g = 9.81 m/s^2
coord x m
coord θ rad
kinetic 1/2*(M+m)*x'^2 + m*l*x'*θ'*cos(θ) + 1/2*m*l^2*θ'^2
potential 1/2*k*x^2 - m*g*l*cos(θ)
init x = 0.05 m, θ = 0.3 rad
";

/// One plotting area: its pixel rectangle and data ranges.
#[derive(Debug, Clone, Copy)]
struct Area {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
    x_range: (f64, f64),
    y_range: (f64, f64),
    log_y: bool,
}

impl Area {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x - 0.5
            && x <= self.x + self.w + 0.5
            && y >= self.y - 0.5
            && y <= self.y + self.h + 0.5
    }

    /// The data point at a pixel.
    fn unmap(&self, (px, py): (f64, f64)) -> (f64, f64) {
        let fx = (px - self.x) / self.w;
        let fy = (self.y + self.h - py) / self.h;
        let x = self.x_range.0 + fx * (self.x_range.1 - self.x_range.0);
        let y = if self.log_y {
            let (a, b) = (self.y_range.0.ln(), self.y_range.1.ln());
            (a + fy * (b - a)).exp()
        } else {
            self.y_range.0 + fy * (self.y_range.1 - self.y_range.0)
        };
        (x, y)
    }
}

fn attribute<'a>(element: &'a str, name: &str) -> Option<&'a str> {
    element
        .split(&format!(" {name}=\""))
        .nth(1)?
        .split('"')
        .next()
}

fn number(element: &str, name: &str) -> f64 {
    attribute(element, name)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number {name} in {element}"))
}

fn pair(element: &str, name: &str) -> (f64, f64) {
    let text = attribute(element, name).unwrap_or_else(|| panic!("no {name} in {element}"));
    let mut parts = text.split(' ').map(|p| p.parse::<f64>().expect("a number"));
    (parts.next().expect("two"), parts.next().expect("two"))
}

/// The elements starting with `<tag` (up to the end of their start tag).
fn elements<'a>(svg: &'a str, start: &str) -> Vec<&'a str> {
    svg.split(start)
        .skip(1)
        .map(|rest| rest.split('>').next().unwrap_or(""))
        .collect()
}

fn areas(svg: &str) -> Vec<Area> {
    elements(svg, "<rect class=\"plot-area\"")
        .into_iter()
        .map(|e| Area {
            x: number(e, "x"),
            y: number(e, "y"),
            w: number(e, "width"),
            h: number(e, "height"),
            x_range: pair(e, "data-x-range"),
            y_range: pair(e, "data-y-range"),
            log_y: attribute(e, "data-y-scale") == Some("log"),
        })
        .collect()
}

/// Each curve: its `<title>` and its pixel points.
fn curves(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    svg.split("<path class=\"curve\"")
        .skip(1)
        .map(|rest| {
            let d = attribute(rest, "d").unwrap_or("");
            let points = d
                .split(['M', ' '])
                .filter(|p| !p.is_empty())
                .map(|p| {
                    let (x, y) = p.split_once(',').expect("x,y");
                    (x.parse().expect("x"), y.parse().expect("y"))
                })
                .collect();
            let title = rest
                .split("<title>")
                .nth(1)
                .and_then(|t| t.split("</title>").next())
                .unwrap_or("")
                .to_owned();
            (title, points)
        })
        .collect()
}

fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|element| element.split_once('>'))
        .filter_map(|(_, rest)| rest.split("</text>").next())
        .map(|content| content.trim().to_owned())
        .collect()
}

/// Runs `vib simulate FILE ARGS --plot DIR/NAME` (the flag given) and
/// returns the SVG and the CSV.
fn simulate_plot(tag: &str, file: &std::path::Path, args: &[&str], flag: &str) -> (String, String) {
    let dir = std::env::temp_dir().join(format!("vib-plots-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("plot.svg");
    let output = vib()
        .arg("simulate")
        .arg(file)
        .args(args)
        .arg(flag)
        .arg(&path)
        .output()
        .expect("vib runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let svg = std::fs::read_to_string(&path).expect("the plot is written");
    (svg, String::from_utf8_lossy(&output.stdout).into_owned())
}

#[test]
fn coordinates_in_m_and_rad_get_a_panel_each_and_the_energies_a_third() {
    let model = scratch_file("units", "cart.vib", CART);
    let (svg, _) = simulate_plot("units", &model, &["--t-end", "5"], "--plot");
    let areas = areas(&svg);
    assert_eq!(areas.len(), 3, "x, θ and the energies");
    let texts = texts(&svg);
    for label in ["x [m]", "θ [rad]", "energy [J]", "t [s]"] {
        assert!(texts.iter().any(|t| t == label), "no {label} in {texts:?}");
    }
    // Stacked, one above the other, sharing the time axis.
    assert!(areas.windows(2).all(|w| w[0].y + w[0].h < w[1].y));
    assert!(areas.iter().all(|a| a.x == areas[0].x && a.w == areas[0].w));
    assert!(areas.iter().all(|a| a.x_range == areas[0].x_range));
    // Each curve lies in its own panel.
    let curves = curves(&svg);
    let names: Vec<&str> = curves.iter().map(|c| c.0.as_str()).collect();
    // V = −m·g·l·cos θ is mostly its constant −m·g·l: drawn less its minimum.
    assert_eq!(names, ["x", "θ", "T", "V − min V", "T + V − min V"]);
    for (i, (name, points)) in curves.iter().enumerate() {
        let area = areas[i.min(2)];
        assert!(
            points.iter().all(|&p| area.contains(p)),
            "{name} leaves its panel"
        );
    }
}

#[test]
fn the_energy_panel_shows_t_v_and_their_sum() {
    let (svg, csv) = simulate_plot(
        "energy",
        &example("pendulum.vib"),
        &["--t-end", "2", "--every", "0.01"],
        "--plot",
    );
    let areas = areas(&svg);
    assert_eq!(areas.len(), 2);
    let legend = svg.split("<g class=\"legend\">").nth(1).expect("a legend");
    let legend_texts = texts(legend.split("</g>").next().unwrap_or(""));
    assert_eq!(legend_texts, ["T", "V", "T + V"]);
    // T + V is drawn at the CSV's energy.
    let energy: Vec<f64> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.rsplit(',').next()?.parse().ok())
        .collect();
    let total = curves(&svg)
        .into_iter()
        .find(|c| c.0 == "T + V")
        .expect("a T + V curve");
    let drawn: Vec<f64> = total.1.iter().map(|&p| areas[1].unmap(p).1).collect();
    assert_eq!(drawn.len(), energy.len());
    let span = areas[1].y_range.1 - areas[1].y_range.0;
    for (d, e) in drawn.iter().zip(&energy) {
        assert!((d - e).abs() < 1e-3 * span, "{d} against {e}");
    }
}

#[test]
fn legends_sit_outside_every_plotting_area() {
    for (file, args) in [
        (
            "friction_joint.vib",
            &["--t-end", "5", "--every", "0.005"][..],
        ),
        ("double_pendulum.vib", &["--t-end", "3"][..]),
    ] {
        let (svg, _) = simulate_plot("legend", &example(file), args, "--plot");
        let boxes = elements(&svg, "<rect class=\"legend-box\"");
        assert!(!boxes.is_empty(), "{file}: a legend");
        for b in boxes {
            let (x, y, w, h) = (
                number(b, "x"),
                number(b, "y"),
                number(b, "width"),
                number(b, "height"),
            );
            assert!(x + w <= 800.0, "{file}: the legend fits the width");
            for a in areas(&svg) {
                let apart = x >= a.x + a.w || x + w <= a.x || y >= a.y + a.h || y + h <= a.y;
                assert!(apart, "{file}: legend {b} overlaps the data area {a:?}");
            }
        }
    }
}

#[test]
fn curves_are_drawn_at_sub_pixel_precision() {
    let (svg, _) = simulate_plot(
        "subpixel",
        &example("friction_joint.vib"),
        &["--t-end", "5", "--every", "0.005"],
        "--plot",
    );
    let curves = curves(&svg);
    let (_, points) = curves.first().expect("a curve");
    let fractional = points
        .iter()
        .filter(|(x, y)| x.fract() != 0.0 || y.fract() != 0.0)
        .count();
    assert!(
        fractional > points.len() / 2,
        "{fractional} of {}",
        points.len()
    );
    assert!(
        !svg.contains(
            "<polyline fill=\"none\" opacity=\"1\" stroke=\"#1F77B4\" stroke-width=\"2\""
        )
    );
}

#[test]
fn sparse_samples_are_marked() {
    let (svg, _) = simulate_plot(
        "markers",
        &example("pendulum.vib"),
        &["--t-end", "2", "--every", "0.1"],
        "--plot",
    );
    assert!(
        svg.contains("<g class=\"markers\""),
        "21 samples on 600 px get markers"
    );
    let (dense, _) = simulate_plot(
        "dense",
        &example("pendulum.vib"),
        &["--t-end", "2", "--every", "0.001"],
        "--plot",
    );
    assert!(!dense.contains("<g class=\"markers\""));
}

#[test]
fn phase_plot_draws_each_velocity_against_its_coordinate() {
    let model = scratch_file("phase", "cart.vib", CART);
    let (svg, csv) = simulate_plot(
        "phase",
        &model,
        &["--t-end", "3", "--every", "0.01"],
        "--phase-plot",
    );
    let areas = areas(&svg);
    assert_eq!(areas.len(), 2, "one panel per coordinate");
    let texts = texts(&svg);
    for label in ["x [m]", "x&apos; [m/s]", "θ [rad]", "θ&apos; [rad/s]"] {
        assert!(texts.iter().any(|t| t == label), "no {label} in {texts:?}");
    }
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
        .collect();
    let curves = curves(&svg);
    assert_eq!(curves.len(), 2);
    // Columns: t, x, θ, x', θ', T, V, T+V.
    for (i, ((_, points), area)) in curves.iter().zip(&areas).enumerate() {
        assert_eq!(points.len(), rows.len());
        for (p, row) in points.iter().zip(&rows) {
            let (q, v) = area.unmap(*p);
            let (dq, dv) = (
                area.x_range.1 - area.x_range.0,
                area.y_range.1 - area.y_range.0,
            );
            assert!((q - row[1 + i]).abs() < 1e-3 * dq && (v - row[3 + i]).abs() < 1e-3 * dv);
        }
    }
}

#[test]
fn a_plot_name_not_ending_in_svg_is_a_usage_error() {
    for flag in ["--plot", "--phase-plot"] {
        let output = vib()
            .arg("simulate")
            .arg(example("pendulum.vib"))
            .args([flag, "x.png"])
            .output()
            .expect("vib runs");
        assert_eq!(output.status.code(), Some(2), "{flag}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(".svg"), "{stderr}");
        assert!(!std::path::Path::new("x.png").exists());
    }
}

#[test]
fn the_linear_plot_says_linearised_about_the_point() {
    let (svg, _) = simulate_plot(
        "linear",
        &example("pendulum_nonlinear.vib"),
        &["--linear", "--t-end", "5"],
        "--plot",
    );
    let texts = texts(&svg);
    assert!(
        texts.iter().any(|t| t.contains("linearised about θ = 0")),
        "{texts:?}"
    );
    let (nonlinear, _) = simulate_plot(
        "nonlinear",
        &example("pendulum_nonlinear.vib"),
        &["--t-end", "5"],
        "--plot",
    );
    assert!(!nonlinear.contains("linearised"));
}

#[test]
fn plots_have_no_literal_underscore_subscripts() {
    let model = scratch_file("underscore", "cart.vib", CART);
    let (svg, _) = simulate_plot("underscore", &model, &["--t-end", "2"], "--plot");
    let (phase, _) = simulate_plot(
        "underscore-phase",
        &model,
        &["--t-end", "2"],
        "--phase-plot",
    );
    for text in texts(&svg).into_iter().chain(texts(&phase)) {
        assert!(!text.contains("ω_"), "{text}");
    }
}

#[test]
fn plots_are_deterministic() {
    let model = scratch_file("determinism", "cart.vib", CART);
    let (a, _) = simulate_plot("determinism-a", &model, &["--t-end", "2"], "--plot");
    let (b, _) = simulate_plot("determinism-b", &model, &["--t-end", "2"], "--plot");
    assert_eq!(a, b);
}

#[test]
fn bode_phase_is_continuous_on_the_tuned_absorber() {
    let dir = std::env::temp_dir().join(format!("vib-plots-{}-bode", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("bode.svg");
    let output = vib()
        .arg("frf")
        .arg(example("tuned_absorber.vib"))
        .args(["--param", "w=10:30:0.5", "--plot"])
        .arg(&path)
        .output()
        .expect("vib runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let svg = std::fs::read_to_string(&path).expect("the plot is written");
    let areas = areas(&svg);
    assert_eq!(areas.len(), 2, "amplitude over phase");
    assert!(areas[0].log_y && !areas[1].log_y);
    let lags: Vec<(String, Vec<(f64, f64)>)> = curves(&svg)
        .into_iter()
        .filter(|c| c.0.starts_with("lag "))
        .collect();
    assert_eq!(lags.len(), 2);
    for (name, points) in &lags {
        assert_eq!(points.len(), 41, "{name}: one point per ω");
        let degrees: Vec<f64> = points.iter().map(|&p| areas[1].unmap(p).1).collect();
        for w in degrees.windows(2) {
            assert!((w[1] - w[0]).abs() <= 181.0, "{name}: {} → {}", w[0], w[1]);
        }
        // Both resonances crossed add half a turn each for x2 (no zero).
        if name == "lag x2" {
            let last = degrees.last().copied().unwrap_or(0.0);
            assert!((last - 360.0).abs() < 2.0, "{name} ends at {last}");
        }
    }
    // The Hz axis on top, peaks marked.
    assert!(texts(&svg).iter().any(|t| t == "f [Hz]"));
    assert!(
        texts(&svg)
            .iter()
            .any(|t| t.ends_with("rad/s") && t.starts_with("17.086"))
    );
}
