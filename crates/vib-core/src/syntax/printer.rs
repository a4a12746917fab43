//! AST → source text. Parsing the printed text gives back the same AST
//! (spans aside); parentheses are written exactly where the grammar needs them.

use super::ast::*;

/// Prints a whole file, one statement a line.
pub fn print_file(file: &File) -> String {
    let mut out = String::new();
    for statement in &file.statements {
        out.push_str(&print_statement(statement));
        out.push('\n');
    }
    out
}

/// Prints one statement.
pub fn print_statement(statement: &Statement) -> String {
    match &statement.kind {
        StatementKind::Model { title } => format!("model \"{title}\""),
        StatementKind::Param {
            name,
            negative,
            number,
            unit,
            ..
        } => {
            let sign = if *negative { "-" } else { "" };
            let mut out = format!("param {} = {sign}{}", name.text, print_number(number));
            if let Some(unit) = unit {
                out.push(' ');
                out.push_str(&print_unit(unit));
            }
            out
        }
        StatementKind::Let { name, expr } => format!("let {} = {}", name.text, print_expr(expr)),
        StatementKind::Coord { name, unit, range } => {
            let mut out = format!("coord {}", name.text);
            if let Some(unit) = unit {
                out.push(' ');
                out.push_str(&print_unit(unit));
            }
            if let Some((lo, hi)) = range {
                out.push_str(&format!(
                    " in [{}, {}]",
                    print_quantity(lo),
                    print_quantity(hi)
                ));
            }
            out
        }
        StatementKind::Kinetic(expr) => format!("kinetic {}", print_expr(expr)),
        StatementKind::Potential(expr) => format!("potential {}", print_expr(expr)),
        StatementKind::Dissipation(expr) => format!("dissipation {}", print_expr(expr)),
        StatementKind::Force { coord, expr } => {
            format!("force {} = {}", coord.text, print_expr(expr))
        }
        StatementKind::Constraint { name, lhs, rhs } => {
            format!(
                "constraint {}: {} = {}",
                name.text,
                print_expr(lhs),
                print_expr(rhs)
            )
        }
        StatementKind::Init(items) => {
            let parts: Vec<String> = items
                .iter()
                .map(|item| {
                    let prime = if item.velocity { "'" } else { "" };
                    format!(
                        "{}{prime} = {}",
                        item.name.text,
                        print_quantity(&item.value)
                    )
                })
                .collect();
            format!("init {}", parts.join(", "))
        }
    }
}

fn print_quantity(quantity: &Quantity) -> String {
    let mut out = print_expr(&quantity.expr);
    if let Some(unit) = &quantity.unit {
        out.push(' ');
        out.push_str(&print_unit(unit));
    }
    out
}

/// Prints a number literal exactly (`492e-1`).
pub fn print_number(number: &NumberLit) -> String {
    if number.exponent == 0 {
        number.digits.to_string()
    } else {
        format!("{}e{}", number.digits, number.exponent)
    }
}

/// Prints a unit (`N*s/m`).
pub fn print_unit(unit: &Unit) -> String {
    let mut out = String::new();
    for (i, factor) in unit.factors.iter().enumerate() {
        if i > 0 {
            out.push(if factor.divide { '/' } else { '*' });
        }
        out.push_str(factor.name);
        if factor.power != 1 {
            out.push_str(&format!("^{}", factor.power));
        }
    }
    out
}

/// How tightly a node binds, for deciding where parentheses go.
fn is_atom(expr: &Expr) -> bool {
    matches!(
        expr.kind,
        ExprKind::Number(_) | ExprKind::Ident(_) | ExprKind::Primed(_) | ExprKind::Call(..)
    )
}

/// Prints an expression. Recursion follows the AST, whose depth the parser bounds.
pub fn print_expr(expr: &Expr) -> String {
    let mut out = String::new();
    write_expr(expr, &mut out);
    out
}

fn write_paren(expr: &Expr, out: &mut String) {
    out.push('(');
    write_expr(expr, out);
    out.push(')');
}

fn write_expr(expr: &Expr, out: &mut String) {
    match &expr.kind {
        ExprKind::Number(number) => out.push_str(&print_number(number)),
        ExprKind::Ident(name) => out.push_str(name),
        ExprKind::Primed(name) => {
            out.push_str(name);
            out.push('\'');
        }
        ExprKind::Neg(operand) => {
            out.push('-');
            match operand.kind {
                // `--x` would fold away in the parser; `-(-x)` keeps both.
                ExprKind::Sum(..) | ExprKind::Product(..) | ExprKind::Neg(_) => {
                    write_paren(operand, out)
                }
                _ => write_expr(operand, out),
            }
        }
        ExprKind::Sum(first, rest) => {
            write_sum_operand(first, out);
            for (op, term) in rest {
                out.push_str(match op {
                    AddOp::Add => " + ",
                    AddOp::Sub => " - ",
                });
                write_sum_operand(term, out);
            }
        }
        ExprKind::Product(first, rest) => {
            write_product_operand(first, out);
            for (op, factor) in rest {
                out.push(match op {
                    MulOp::Mul => '*',
                    MulOp::Div => '/',
                });
                write_product_operand(factor, out);
            }
        }
        ExprKind::Pow(base, exponent) => {
            if is_atom(base) {
                write_expr(base, out);
            } else {
                write_paren(base, out);
            }
            out.push('^');
            if is_atom(exponent) {
                write_expr(exponent, out);
            } else {
                write_paren(exponent, out);
            }
        }
        ExprKind::Call(name, arg) => {
            out.push_str(name.text);
            write_paren(arg, out);
        }
    }
}

fn write_sum_operand(expr: &Expr, out: &mut String) {
    if matches!(expr.kind, ExprKind::Sum(..)) {
        write_paren(expr, out);
    } else {
        write_expr(expr, out);
    }
}

fn write_product_operand(expr: &Expr, out: &mut String) {
    if matches!(expr.kind, ExprKind::Sum(..) | ExprKind::Product(..)) {
        write_paren(expr, out);
    } else {
        write_expr(expr, out);
    }
}
