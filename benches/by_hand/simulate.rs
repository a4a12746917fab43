//! The whole `vib simulate` job of the 5-link pendulum written by hand: the
//! hand-written equations integrated by the library's Dormand–Prince 5(4)
//! (0–10 s, rtol 1e-8, atol 1e-10, a row every 0.01 s) and the CSV (t,
//! coordinates, velocities, kinetic, potential, energy) to stdout in the
//! same format. The evaluate bench runs it as a process of its own.

use std::io::Write;

use super::Chain;
use vib::numeric::{Options, integrate};
use vib::report::csv::CsvWriter;

/// Masses (kg) of the 5-link pendulum of the benches.
pub const MASSES: [f64; 5] = [1.0, 0.8, 1.2, 0.6, 0.9];
/// Lengths (m) of the 5-link pendulum of the benches.
pub const LENGTHS: [f64; 5] = [1.0, 0.7, 0.9, 0.5, 0.8];
/// Initial angles in degrees (velocities zero).
pub const INITIAL_DEGREES: [f64; 5] = [30.0, -20.0, 45.0, 10.0, -35.0];

/// Runs the job; the process's exit status says whether it succeeded.
pub fn run() -> std::process::ExitCode {
    let mut chain = Chain::new(&MASSES, &LENGTHS);
    let mut y0 = [0.0; 10];
    for (q, degrees) in y0.iter_mut().zip(INITIAL_DEGREES) {
        *q = degrees * (std::f64::consts::PI / 180.0);
    }
    let mut options = Options::new(10.0);
    options.every = Some(0.01);
    let stdout = std::io::stdout().lock();
    let mut csv = CsvWriter::new(
        std::io::BufWriter::with_capacity(1 << 16, stdout),
        Some(0.01),
    );
    let mut header = vec!["t".to_string()];
    header.extend((1..=5).map(|i| format!("q{i}")));
    header.extend((1..=5).map(|i| format!("q{i}'")));
    header.extend(["kinetic", "potential", "energy"].map(String::from));
    let mut failed = csv.header(&header).is_err();
    let energies = Chain::new(&MASSES, &LENGTHS);
    let mut row = [0.0; 14];
    let result = integrate(&mut chain, 0.0, &y0, &options, &mut |t, y| {
        let (kinetic, potential) = energies.energies(y);
        row[0] = t;
        row[1..11].copy_from_slice(y);
        row[11] = kinetic;
        row[12] = potential;
        row[13] = kinetic + potential;
        failed |= csv.row(&row).is_err();
    });
    let flushed = csv.finish().map(|mut out| out.flush());
    if result.is_err() || failed || !matches!(flushed, Ok(Ok(()))) {
        return std::process::ExitCode::FAILURE;
    }
    std::process::ExitCode::SUCCESS
}
