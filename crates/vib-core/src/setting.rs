//! The settings a run is given (a step, an end time, a point, a parameter
//! range…), named as values, so that the library's errors and notes say
//! which setting they are about without knowing how it was given. The
//! library calls each by its own name ([`Setting::name`], e.g. `dt`);
//! `cli` spells it as its flag (`--dt`). Depends on nothing.

/// One setting of a simulation, a linearisation or a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Setting {
    /// The fixed step (or first rk45 step), `numeric::Options::dt`.
    Dt,
    /// The row interval, `numeric::Options::every`.
    Every,
    /// The rk45 relative tolerance.
    Rtol,
    /// The rk45 absolute tolerance.
    Atol,
    /// The end time of a run.
    TEnd,
    /// The integration method.
    Method,
    /// A point to linearise about.
    At,
    /// Simulating the linearised model.
    Linear,
    /// The forcing input of a frequency response.
    Input,
    /// The range of forcing frequencies.
    Omega,
    /// The swept parameter and its range.
    Param,
}

impl Setting {
    /// The library's name of the setting (no dashes): `dt`, `every`,
    /// `rtol`, `atol`, `t_end`, `method`, `at`, `linear`, `input`,
    /// `omega`, `param`.
    pub fn name(self) -> &'static str {
        match self {
            Setting::Dt => "dt",
            Setting::Every => "every",
            Setting::Rtol => "rtol",
            Setting::Atol => "atol",
            Setting::TEnd => "t_end",
            Setting::Method => "method",
            Setting::At => "at",
            Setting::Linear => "linear",
            Setting::Input => "input",
            Setting::Omega => "omega",
            Setting::Param => "param",
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How a message names a setting: [`Setting::name`] in the library's own
/// `Display`, the flag in `cli`.
pub type Naming = fn(Setting) -> &'static str;
