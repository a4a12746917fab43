//! The built-in functions of the language, defined once: their names,
//! f64 values and parity. [`Fun`] is an elementary function as the symbolic
//! store keeps it; [`Func`] is a function as written in a model, which is an
//! elementary function or `sqrt` (the store keeps a square root as the power
//! x^(1/2)). Depends on nothing.

/// Elementary functions (square roots are powers `x^(1/2)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Fun {
    /// sin
    Sin,
    /// cos
    Cos,
    /// tan
    Tan,
    /// asin
    Asin,
    /// acos
    Acos,
    /// atan
    Atan,
    /// sinh
    Sinh,
    /// cosh
    Cosh,
    /// tanh
    Tanh,
    /// exp
    Exp,
    /// natural logarithm
    Ln,
    /// absolute value
    Abs,
    /// sign, with sign(0) = 0
    Sign,
}

impl Fun {
    /// The name as printed and parsed.
    pub fn name(self) -> &'static str {
        match self {
            Fun::Sin => "sin",
            Fun::Cos => "cos",
            Fun::Tan => "tan",
            Fun::Asin => "asin",
            Fun::Acos => "acos",
            Fun::Atan => "atan",
            Fun::Sinh => "sinh",
            Fun::Cosh => "cosh",
            Fun::Tanh => "tanh",
            Fun::Exp => "exp",
            Fun::Ln => "ln",
            Fun::Abs => "abs",
            Fun::Sign => "sign",
        }
    }

    /// All functions, for parsing.
    pub const ALL: [Fun; 13] = [
        Fun::Sin,
        Fun::Cos,
        Fun::Tan,
        Fun::Asin,
        Fun::Acos,
        Fun::Atan,
        Fun::Sinh,
        Fun::Cosh,
        Fun::Tanh,
        Fun::Exp,
        Fun::Ln,
        Fun::Abs,
        Fun::Sign,
    ];

    /// f64 value.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Fun::Sin => x.sin(),
            Fun::Cos => x.cos(),
            Fun::Tan => x.tan(),
            Fun::Asin => x.asin(),
            Fun::Acos => x.acos(),
            Fun::Atan => x.atan(),
            Fun::Sinh => x.sinh(),
            Fun::Cosh => x.cosh(),
            Fun::Tanh => x.tanh(),
            Fun::Exp => x.exp(),
            Fun::Ln => x.ln(),
            Fun::Abs => x.abs(),
            Fun::Sign => sign(x),
        }
    }

    /// f(−x) = −f(x).
    pub fn is_odd(self) -> bool {
        matches!(
            self,
            Fun::Sin | Fun::Tan | Fun::Asin | Fun::Atan | Fun::Sinh | Fun::Tanh | Fun::Sign
        )
    }

    /// f(−x) = f(x).
    pub fn is_even(self) -> bool {
        matches!(self, Fun::Cos | Fun::Cosh | Fun::Abs)
    }
}

/// `sign(0)` is 0 (spec §3.2), unlike `f64::signum`.
pub fn sign(value: f64) -> f64 {
    if value > 0.0 {
        1.0
    } else if value < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// A function as written in a model: an elementary function or the square
/// root.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    /// One of the elementary functions.
    Elementary(Fun),
    /// sqrt (a power x^(1/2) in the symbolic store).
    Sqrt,
}

impl Func {
    /// Every built-in function of the language, in the order the reference
    /// lists them.
    pub const ALL: [Func; 14] = [
        Func::Elementary(Fun::Sin),
        Func::Elementary(Fun::Cos),
        Func::Elementary(Fun::Tan),
        Func::Elementary(Fun::Asin),
        Func::Elementary(Fun::Acos),
        Func::Elementary(Fun::Atan),
        Func::Elementary(Fun::Sinh),
        Func::Elementary(Fun::Cosh),
        Func::Elementary(Fun::Tanh),
        Func::Elementary(Fun::Exp),
        Func::Elementary(Fun::Ln),
        Func::Sqrt,
        Func::Elementary(Fun::Abs),
        Func::Elementary(Fun::Sign),
    ];

    /// The name as written.
    pub fn name(self) -> &'static str {
        match self {
            Func::Elementary(fun) => fun.name(),
            Func::Sqrt => "sqrt",
        }
    }

    /// The function called `name`, if it is one.
    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The store's function: `None` for `sqrt`, which the store keeps as
    /// the power x^(1/2).
    pub fn elementary(self) -> Option<Fun> {
        match self {
            Func::Elementary(fun) => Some(fun),
            Func::Sqrt => None,
        }
    }

    /// f64 value.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Elementary(fun) => fun.apply(x),
            Func::Sqrt => x.sqrt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_round_trip() {
        for f in Func::ALL {
            assert_eq!(Func::from_name(f.name()), Some(f));
        }
        for fun in Fun::ALL {
            assert!(Func::ALL.contains(&Func::Elementary(fun)));
        }
        assert_eq!(Func::ALL.len(), Fun::ALL.len() + 1);
        assert_eq!(Func::from_name("sqr"), None);
    }
}
