//! The plots of `vib simulate`: `--plot` draws the coordinates against
//! time, one panel per unit (m and rad never share an axis), with the
//! energies T, V and T + V on a panel of their own below; `--phase-plot`
//! draws each velocity against its coordinate, one panel per coordinate.

use super::{Figure, Layout, Panel, PlotError, Series, figure};
use crate::model::Model;

/// What a run leaves for its plots, in SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recorded {
    /// (t, q) per coordinate.
    pub coordinates: Vec<Vec<(f64, f64)>>,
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
        if !units.contains(&c.si_unit.as_str()) {
            units.push(c.si_unit.as_str());
        }
    }
    let mut panels: Vec<Panel> = units
        .iter()
        .map(|&unit| {
            let members: Vec<usize> = (0..model.coords.len())
                .filter(|&i| model.coords.get(i).is_some_and(|c| c.si_unit == unit))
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
                        Some(Series {
                            name: model.coords.get(i)?.name.clone(),
                            points: recorded.coordinates.get(i).cloned().unwrap_or_default(),
                        })
                    })
                    .collect(),
            }
        })
        .collect();
    let dimensioned = model.coords.iter().all(|c| !c.si_unit.is_empty());
    panels.push(Panel {
        x_label: "t [s]".to_owned(),
        y_label: if dimensioned {
            "energy [J]".to_owned()
        } else {
            "energy".to_owned()
        },
        series: ["T", "V", "T + V"]
            .into_iter()
            .zip(&recorded.energies)
            .map(|(name, points)| Series {
                name: name.to_owned(),
                points: points.clone(),
            })
            .collect(),
    });
    figure(&Figure {
        title: title.to_owned(),
        panels,
        layout: Layout::SharedX,
    })
}

/// `simulate --phase-plot`: each coordinate's velocity against it.
pub fn phase_plot(model: &Model, title: &str, recorded: &Recorded) -> Result<String, PlotError> {
    let panels = model
        .coords
        .iter()
        .enumerate()
        .map(|(i, c)| Panel {
            x_label: with_unit(&c.name, &c.si_unit),
            y_label: with_unit(&format!("{}'", c.name), &per_second(&c.si_unit)),
            series: vec![Series {
                name: format!("{}' against {}", c.name, c.name),
                points: recorded.phase.get(i).cloned().unwrap_or_default(),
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
    fn velocity_units() {
        assert_eq!(per_second("m"), "m/s");
        assert_eq!(per_second("rad"), "rad/s");
        assert_eq!(per_second(""), "1/s");
        assert_eq!(per_second("N*m"), "(N*m)/s");
    }
}
