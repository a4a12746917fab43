//! Draws the Strutt diagram of README.md: `vib sweep` of `d` (δ) over
//! examples/mathieu.vib at 41 values of `eps` (ε), stacked by
//! `report::strutt`. Run with
//! `cargo run --release --example strutt -- docs/strutt.svg`.

use vib::analysis::sweep::{SweepParameter, sweep};
use vib::model::parse_override;
use vib::report::strutt::{StackedSweeps, label_row, stacked_sweeps_svg};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/strutt.svg".to_string());
    let source = std::fs::read_to_string("examples/mathieu.vib").expect("examples/mathieu.vib");
    let values: Vec<f64> = (0..=160).map(|i| -1.5 + 0.05 * f64::from(i)).collect();
    let mut rows = Vec::new();
    for j in 0..=40 {
        let eps = 0.1 * f64::from(j);
        let overrides = [parse_override(&format!("eps={eps}")).expect("eps")];
        let parameter = SweepParameter {
            name: "d".to_string(),
            values: values.clone(),
            unit: None,
            text: "d=-1.5:6.5:0.05".to_string(),
        };
        let result = vib::stack::with_large_stack(|| {
            sweep(&source, &overrides, &parameter, &|| {}).map_err(|e| e.to_string())
        })
        .expect("the sweep runs");
        rows.push(label_row(&result, eps));
        eprintln!("eps = {eps:.1}: {} transitions", result.transitions.len());
    }
    let svg = stacked_sweeps_svg(&StackedSweeps {
        title: "Strutt diagram: x'' + (δ + ε cos 2t) x = 0 (examples/mathieu.vib)".to_string(),
        x_label: "δ = d [N/m] (m = 1 kg)".to_string(),
        y_label: "ε = eps [N/m]".to_string(),
        rows,
    });
    std::fs::write(&path, svg).expect("writes the SVG");
}
