//! The elementary functions of expressions: their names, f64 values and
//! parity (what the store's canonical forms use to pull signs out).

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
            Fun::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// f(−x) = −f(x).
    pub(crate) fn is_odd(self) -> bool {
        matches!(
            self,
            Fun::Sin | Fun::Tan | Fun::Asin | Fun::Atan | Fun::Sinh | Fun::Tanh | Fun::Sign
        )
    }

    /// f(−x) = f(x).
    pub(crate) fn is_even(self) -> bool {
        matches!(self, Fun::Cos | Fun::Cosh | Fun::Abs)
    }
}
