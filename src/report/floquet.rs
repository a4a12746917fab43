//! The text of a periodic model's equilibrium (spec §3.7): the period, the
//! Floquet multipliers with |μ|, the Floquet exponent σ, the characteristic
//! exponents, the label and the resonance. `report::text` calls it in
//! place of the modes; the JSON is serde's (`analysis::floquet::Floquet`).

use std::fmt::Write;

use super::text::complex;
use crate::analysis::driver::Equilibrium;
use crate::analysis::floquet::Floquet;
use crate::analysis::format_number;

/// The lines after M, C, K of an equilibrium with periodic coefficients.
pub(crate) fn floquet_text(out: &mut String, e: &Equilibrium, floquet: &Floquet) {
    let _ = writeln!(
        out,
        "  periodic coefficients: period T = {} s (M, C, K above at t = 0)",
        format_number(floquet.period)
    );
    let multipliers = floquet
        .multipliers
        .iter()
        .map(|m| {
            format!(
                "{} (|μ| = {})",
                complex(m.re, m.im),
                format_number(m.re.hypot(m.im))
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(out, "  Floquet multipliers: {multipliers}");
    let _ = writeln!(
        out,
        "  Floquet exponent: σ = ln(max |μ|)/T = {} 1/s",
        format_number(floquet.exponent)
    );
    let exponents = floquet
        .characteristic_exponents
        .iter()
        .map(|r| complex(r.re, r.im))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        out,
        "  characteristic exponents ρ = ln(μ)/T: {exponents} 1/s (Im ρ modulo {} rad/s)",
        format_number(std::f64::consts::TAU / floquet.period)
    );
    let _ = writeln!(out, "  stability: {}", e.stability.describe());
    if let Some(resonance) = floquet.resonance {
        let _ = writeln!(out, "  resonance: {}", resonance.describe());
    }
}
