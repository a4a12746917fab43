//! A reader for the printed text form, so printed expressions can be read
//! back (print → parse round-trips) and tests can state expected results in
//! the notation users see.

use super::number::Num;
use super::store::{Fun, Id, Store};

/// Why a text could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// Byte offset.
    pub at: usize,
    /// What went wrong.
    pub message: String,
}

const MAX_DEPTH: usize = 256;

struct Reader<'a> {
    text: &'a str,
    pos: usize,
    depth: usize,
}

impl Store {
    /// Reads an expression in the text form; names must be symbols of this store.
    pub fn parse(&mut self, text: &str) -> Result<Id, ParseError> {
        let mut r = Reader {
            text,
            pos: 0,
            depth: 0,
        };
        let e = r.sum(self)?;
        r.skip_space();
        if r.pos != text.len() {
            return Err(r.error("unexpected text"));
        }
        Ok(e)
    }
}

impl Reader<'_> {
    fn error(&self, message: &str) -> ParseError {
        ParseError {
            at: self.pos,
            message: message.to_string(),
        }
    }

    fn skip_space(&mut self) {
        while let Some(c) = self.peek() {
            if c.is_whitespace() {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
    }

    fn peek(&self) -> Option<char> {
        self.text[self.pos..].chars().next()
    }

    fn eat(&mut self, c: char) -> bool {
        self.skip_space();
        if self.peek() == Some(c) {
            self.pos += c.len_utf8();
            true
        } else {
            false
        }
    }

    fn enter(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            Err(self.error("expression nested too deeply"))
        } else {
            Ok(())
        }
    }

    fn sum(&mut self, s: &mut Store) -> Result<Id, ParseError> {
        self.enter()?;
        let mut terms = vec![self.product(s)?];
        loop {
            if self.eat('+') {
                terms.push(self.product(s)?);
            } else if self.eat('-') {
                let t = self.product(s)?;
                terms.push(s.neg(t));
            } else {
                break;
            }
        }
        self.depth -= 1;
        Ok(s.add(&terms))
    }

    /// A chain of factors, multiplied in one step so that the canonical form
    /// does not depend on the order the factors were read (`2*(a - 1)*a`).
    fn product(&mut self, s: &mut Store) -> Result<Id, ParseError> {
        let mut factors = Vec::new();
        self.signed_factor(s, &mut factors, false)?;
        loop {
            if self.eat('*') {
                self.signed_factor(s, &mut factors, false)?;
            } else if self.eat('/') {
                self.signed_factor(s, &mut factors, true)?;
            } else {
                break;
            }
        }
        Ok(s.mul(&factors))
    }

    fn signed_factor(
        &mut self,
        s: &mut Store,
        factors: &mut Vec<Id>,
        divide: bool,
    ) -> Result<(), ParseError> {
        let mut depth = 0;
        while self.eat('-') {
            factors.push(s.minus_one());
            depth += 1;
            if depth > MAX_DEPTH {
                return Err(self.error("too many signs"));
            }
        }
        let f = self.power(s)?;
        factors.push(if divide { s.powi(f, -1) } else { f });
        Ok(())
    }

    fn unary(&mut self, s: &mut Store) -> Result<Id, ParseError> {
        if self.eat('-') {
            self.enter()?;
            let u = self.unary(s)?;
            self.depth -= 1;
            return Ok(s.neg(u));
        }
        self.power(s)
    }

    fn power(&mut self, s: &mut Store) -> Result<Id, ParseError> {
        let base = self.atom(s)?;
        if self.eat('^') {
            self.enter()?;
            let e = self.unary(s)?;
            self.depth -= 1;
            return Ok(s.pow(base, e));
        }
        Ok(base)
    }

    fn atom(&mut self, s: &mut Store) -> Result<Id, ParseError> {
        self.skip_space();
        let Some(c) = self.peek() else {
            return Err(self.error("expected an expression"));
        };
        if c == '(' {
            self.pos += 1;
            let e = self.sum(s)?;
            if !self.eat(')') {
                return Err(self.error("expected ')'"));
            }
            return Ok(e);
        }
        if c.is_ascii_digit() || c == '.' {
            return self.number(s);
        }
        if crate::syntax::is_ident_start(c) {
            let start = self.pos;
            while let Some(c) = self.peek() {
                if crate::syntax::is_ident_continue(c) {
                    self.pos += c.len_utf8();
                } else {
                    break;
                }
            }
            let name = &self.text[start..self.pos];
            if self.peek() == Some('(') {
                self.pos += 1;
                let arg = self.sum(s)?;
                if !self.eat(')') {
                    return Err(self.error("expected ')'"));
                }
                if name == "sqrt" {
                    return Ok(s.sqrt(arg));
                }
                let Some(f) = Fun::ALL.iter().find(|f| f.name() == name) else {
                    return Err(ParseError {
                        at: start,
                        message: format!("unknown function '{name}'"),
                    });
                };
                return Ok(s.call(*f, arg));
            }
            let mut primes = 0;
            while self.peek() == Some('\'') {
                self.pos += 1;
                primes += 1;
            }
            let printed = format!("{name}{}", "'".repeat(primes));
            if name == "pi" && primes == 0 {
                return Ok(s.pi());
            }
            if name == "t" && primes == 0 {
                let t = s.time();
                return Ok(s.sym(t));
            }
            return match s.find_symbol(&printed) {
                Some(sym) => Ok(s.sym(sym)),
                None => Err(ParseError {
                    at: start,
                    message: format!("unknown name '{printed}'"),
                }),
            };
        }
        Err(self.error("unexpected character"))
    }

    fn number(&mut self, s: &mut Store) -> Result<Id, ParseError> {
        let start = self.pos;
        let bytes = self.text.as_bytes();
        let mut end = self.pos;
        while end < bytes.len() && (bytes[end].is_ascii_digit() || bytes[end] == b'.') {
            end += 1;
        }
        if end < bytes.len() && (bytes[end] == b'e' || bytes[end] == b'E') {
            let mut k = end + 1;
            if k < bytes.len() && (bytes[k] == b'+' || bytes[k] == b'-') {
                k += 1;
            }
            if k < bytes.len() && bytes[k].is_ascii_digit() {
                while k < bytes.len() && bytes[k].is_ascii_digit() {
                    k += 1;
                }
                end = k;
            }
        }
        let text = &self.text[start..end];
        self.pos = end;
        if !text.contains(['.', 'e', 'E'])
            && let Ok(n) = text.parse::<i64>()
        {
            return Ok(s.int(n));
        }
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(s.num(Num::Float(x))),
            _ => Err(ParseError {
                at: start,
                message: format!("bad number '{text}'"),
            }),
        }
    }
}
