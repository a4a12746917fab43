//! The plots of `vib simulate`: `--plot` draws the coordinates against
//! time, one panel per unit (m and rad never share an axis), with the
//! energies T, V and T + V on a panel of their own below (V less its
//! minimum over the run when its constant part would flatten the curves); `--phase-plot`
//! draws each velocity against its coordinate, one panel per coordinate.

use super::{Figure, Layout, Panel, PlotError, Series, figure};
use crate::model::Model;

/// What a run leaves for its plots, in SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recorded {
    /// (t, q) per coordinate.
    pub coordinates: Vec<Vec<(f64, f64)>>,
    /// (t, λ_k) per constraint (empty without constraints).
    pub multipliers: Vec<Vec<(f64, f64)>>,
    /// (t, T), (t, V) and (t, T + V).
    pub energies: [Vec<(f64, f64)>; 3],
    /// (q, q') per coordinate.
    pub phase: Vec<Vec<(f64, f64)>>,
}

/// The title of a run's plots: the model's title (else the file's name),
/// with `, linearised about …` for a run of the linearised model.
pub fn title(model: &Model, file_name: &str, linearised_about: Option<&str>) -> String {
    let name = model.title.clone().unwrap_or_else(|| file_name.to_owned());
    match linearised_about {
        Some(point) => format!("{name}, linearised about {point}"),
        None => name,
    }
}

fn with_unit(text: &str, unit: &str) -> String {
    if unit.is_empty() {
        text.to_owned()
    } else {
        format!("{text} [{unit}]")
    }
}

/// The unit a coordinate is drawn in: the one it was declared with (`mm`,
/// `deg`), its SI unit where it has none (spec §4, "Units in the output").
fn declared_unit(c: &crate::model::Coord) -> &str {
    if c.unit.is_empty() {
        &c.si_unit
    } else {
        &c.unit
    }
}

/// The points of a coordinate (SI) in its declared unit: each value
/// divided by the unit's factor, on the axes in `which` (x, y).
fn in_declared(points: &[(f64, f64)], scale: f64, which: (bool, bool)) -> Vec<(f64, f64)> {
    let to = |v: f64, on: bool| if on && scale != 0.0 { v / scale } else { v };
    points
        .iter()
        .map(|&(a, b)| (to(a, which.0), to(b, which.1)))
        .collect()
}

/// The unit of a coordinate's velocity.
fn per_second(unit: &str) -> String {
    if unit.is_empty() {
        "1/s".to_owned()
    } else if unit.contains(['/', '*', '·']) {
        format!("({unit})/s")
    } else {
        format!("{unit}/s")
    }
}

/// `simulate --plot`: the coordinates against time, a panel per unit in
/// the order the units first appear, then the energy panel.
pub fn time_plot(model: &Model, title: &str, recorded: &Recorded) -> Result<String, PlotError> {
    let mut units: Vec<&str> = Vec::new();
    for c in &model.coords {
        if !units.contains(&declared_unit(c)) {
            units.push(declared_unit(c));
        }
    }
    let mut panels: Vec<Panel> = units
        .iter()
        .map(|&unit| {
            let members: Vec<usize> = (0..model.coords.len())
                .filter(|&i| {
                    model
                        .coords
                        .get(i)
                        .is_some_and(|c| declared_unit(c) == unit)
                })
                .collect();
            let names: Vec<&str> = members
                .iter()
                .filter_map(|&i| model.coords.get(i).map(|c| c.name.as_str()))
                .collect();
            Panel {
                x_label: "t [s]".to_owned(),
                y_label: with_unit(&names.join(", "), unit),
                series: members
                    .iter()
                    .filter_map(|&i| {
                        let c = model.coords.get(i)?;
                        let points = recorded.coordinates.get(i).map(Vec::as_slice);
                        Some(Series {
                            name: c.name.clone(),
                            points: in_declared(points.unwrap_or(&[]), c.unit_scale, (false, true)),
                        })
                    })
                    .collect(),
            }
        })
        .collect();
    // A constrained model: each multiplier on a panel of its own, in its unit.
    for (c, points) in model.constraints.iter().zip(&recorded.multipliers) {
        let unit = crate::units::Dimension::ENERGY / c.dimension;
        let unit = if unit.is_dimensionless() {
            String::new()
        } else {
            crate::units::describe(unit)
        };
        panels.push(Panel {
            x_label: "t [s]".to_owned(),
            y_label: with_unit(&c.multiplier(), &unit),
            series: vec![Series {
                name: c.multiplier(),
                points: points.clone(),
            }],
        });
    }
    let dimensioned = model.coords.iter().all(|c| !c.si_unit.is_empty());
    panels.push(Panel {
        x_label: "t [s]".to_owned(),
        y_label: if dimensioned {
            "energy [J]".to_owned()
        } else {
            "energy".to_owned()
        },
        series: energy_series(&recorded.energies),
    });
    figure(&Figure {
        title: title.to_owned(),
        panels,
        layout: Layout::SharedX,
    })
}

/// The series T, V and T + V. A potential whose constant part dwarfs what
/// changes (a pendulum's −m·g·l·cos θ near −m·g·l) would squash every curve
/// flat against the frame: then V and T + V are drawn less their smallest
/// value over the run, and named so.
fn energy_series(energies: &[Vec<(f64, f64)>; 3]) -> Vec<Series> {
    let [kinetic, potential, total] = energies;
    let range = |points: &[(f64, f64)]| {
        let low = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let high = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        (low, high)
    };
    let (t_low, t_high) = range(kinetic);
    let (v_low, v_high) = range(potential);
    let span = (t_high - t_low).max(v_high - v_low);
    let shift = v_low.is_finite() && span.is_finite() && v_low.abs() > span;
    let shifted = |points: &[(f64, f64)]| -> Vec<(f64, f64)> {
        if shift {
            points.iter().map(|&(t, e)| (t, e - v_low)).collect()
        } else {
            points.to_vec()
        }
    };
    let (v_name, total_name) = if shift {
        ("V − min V", "T + V − min V")
    } else {
        ("V", "T + V")
    };
    vec![
        Series {
            name: "T".to_owned(),
            points: kinetic.clone(),
        },
        Series {
            name: v_name.to_owned(),
            points: shifted(potential),
        },
        Series {
            name: total_name.to_owned(),
            points: shifted(total),
        },
    ]
}

/// `simulate --phase-plot`: each coordinate's velocity against it.
pub fn phase_plot(model: &Model, title: &str, recorded: &Recorded) -> Result<String, PlotError> {
    let panels = model
        .coords
        .iter()
        .enumerate()
        .map(|(i, c)| Panel {
            x_label: with_unit(&c.name, declared_unit(c)),
            y_label: with_unit(&format!("{}'", c.name), &per_second(declared_unit(c))),
            series: vec![Series {
                name: format!("{}' against {}", c.name, c.name),
                points: in_declared(
                    recorded.phase.get(i).map_or(&[], Vec::as_slice),
                    c.unit_scale,
                    (true, true),
                ),
            }],
        })
        .collect();
    figure(&Figure {
        title: format!("{title}: phase portrait"),
        panels,
        layout: Layout::Separate,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_large_constant_potential_is_drawn_less_its_minimum() {
        let t = |v: f64| vec![(0.0, v), (1.0, v + 0.5)];
        let pendulum = energy_series(&[t(0.0), t(-30.0), t(-30.0)]);
        assert_eq!(pendulum[1].name, "V − min V");
        assert_eq!(pendulum[1].points, t(0.0));
        assert_eq!(pendulum[2].name, "T + V − min V");
        let spring = energy_series(&[t(0.0), t(0.1), t(0.1)]);
        assert_eq!(spring[1].name, "V");
        assert_eq!(spring[1].points, t(0.1));
    }

    #[test]
    fn velocity_units() {
        assert_eq!(per_second("m"), "m/s");
        assert_eq!(per_second("rad"), "rad/s");
        assert_eq!(per_second(""), "1/s");
        assert_eq!(per_second("N*m"), "(N*m)/s");
    }
}
