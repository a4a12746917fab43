//! Coulomb contacts (spec §3.4): which `sign(·)` terms of the forces are
//! dry-friction contacts. A contact is a `sign(w)` whose argument is a
//! relative velocity w = c·q' + b, a linear combination of the velocities
//! with constant coefficients c and a constant offset b (a belt speed), and
//! whose forces are affine in that sign (friction force times the sign).
//! Every other `sign(·)` (of a position, of a nonlinear function of the
//! velocities) stays a plain discontinuous function, and a note says so.
//!
//! The terms are found on the symbolic mass-matrix form; the integrator
//! gets each contact's numeric (c, b) and the forces with each contact's
//! sign made an input (see [`super::system::CompiledSystem`]).

use crate::symbolic::{Fun, FxMap, Id, Node, Store, SymId, SymKind};

/// Two offsets or coefficient ratios closer than this (relative) are equal.
const SAME: f64 = 1e-12;

pub use crate::numeric::Contact;

/// One `sign(·)` node of the forces that belongs to a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactTerm {
    /// The `sign(·)` node.
    pub node: Id,
    /// The contact it belongs to.
    pub contact: usize,
    /// sign(node argument) = factor · sign(w_contact): ±1.
    pub factor: f64,
}

/// The contacts of a system and the sign terms that are not contacts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Contacts {
    /// The contacts, in the order their first sign term is met.
    pub contacts: Vec<Contact>,
    /// The sign nodes of each contact.
    pub terms: Vec<ContactTerm>,
    /// One note per sign term left as a plain discontinuous function.
    pub notes: Vec<String>,
}

/// Every `sign(·)` node in `roots`, in a deterministic order (depth-first,
/// children in their stored order, each node once).
fn sign_nodes(store: &Store, roots: &[Id]) -> Vec<Id> {
    let mut seen: FxMap<Id, ()> = FxMap::default();
    let mut found = Vec::new();
    let mut stack: Vec<Id> = roots.iter().rev().copied().collect();
    while let Some(x) = stack.pop() {
        if store.mask(x) == 0 || seen.insert(x, ()).is_some() {
            continue;
        }
        match store.node(x) {
            Node::Num(_) | Node::Sym(_) => {}
            Node::Add(xs) | Node::Mul(xs) => stack.extend(xs.iter().rev().copied()),
            Node::Pow(b, e) => {
                stack.push(*e);
                stack.push(*b);
            }
            Node::Call(f, a) => {
                if *f == Fun::Sign {
                    found.push(x);
                }
                stack.push(*a);
            }
        }
    }
    found
}

/// The relative velocity `argument` as (c, b) when it is c·q' + b with
/// constant c and b and some c_j ≠ 0; `velocities[j]` is q_j'.
fn velocity_combination(
    store: &mut Store,
    argument: Id,
    velocities: &[SymId],
) -> Option<(Vec<f64>, f64)> {
    let symbols = store.free_symbols(argument);
    let moving = symbols
        .iter()
        .any(|&s| !matches!(store.symbol(s).kind, SymKind::Constant | SymKind::Pi));
    if !moving
        || symbols.iter().any(|&s| {
            !matches!(
                store.symbol(s).kind,
                SymKind::Constant | SymKind::Pi | SymKind::Velocity(_)
            )
        })
    {
        return None;
    }
    let no_values = FxMap::default();
    let mut direction = Vec::with_capacity(velocities.len());
    let mut at_rest = FxMap::default();
    for &v in velocities {
        let coefficient = store.diff(argument, v);
        if !store.is_constant(coefficient) {
            return None;
        }
        let value = store.eval(coefficient, &no_values);
        if !value.is_finite() {
            return None;
        }
        direction.push(value);
        let zero = store.zero();
        at_rest.insert(v, zero);
    }
    let rest = store.substitute(argument, &at_rest);
    let offset = store.eval(rest, &no_values);
    (offset.is_finite() && direction.iter().any(|&c| c != 0.0)).then_some((direction, offset))
}

/// The factor α with (c, b) = α·(c0, b0), if there is one.
fn proportional(direction: &[f64], offset: f64, to: &Contact) -> Option<f64> {
    let pivot = to
        .direction
        .iter()
        .zip(direction)
        .find(|(c0, _)| **c0 != 0.0)?;
    let alpha = pivot.1 / pivot.0;
    if alpha == 0.0 || !alpha.is_finite() {
        return None;
    }
    let close =
        |a: f64, b: f64| (a - b).abs() <= SAME * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
    let same_direction = to
        .direction
        .iter()
        .zip(direction)
        .all(|(c0, c)| close(alpha * c0, *c));
    (same_direction && close(alpha * to.offset, offset)).then_some(alpha)
}

/// Finds the contacts among the `sign(·)` terms of `forces`;
/// `coordinates[i]` is `[q_i, q_i', q_i'']`. Terms of one relative velocity
/// (up to a constant factor) are one contact.
pub fn find_contacts(store: &mut Store, forces: &[Id], coordinates: &[[SymId; 3]]) -> Contacts {
    let velocities: Vec<SymId> = coordinates.iter().map(|c| c[1]).collect();
    let mut found = Contacts::default();
    for node in sign_nodes(store, forces) {
        let Node::Call(_, &argument) = store.node(node) else {
            continue;
        };
        let Some((mut direction, mut offset)) = velocity_combination(store, argument, &velocities)
        else {
            found.notes.push(format!(
                "sign({}) is not a linear combination of velocities with constant coefficients: \
                 it is integrated as a plain discontinuous function, not as a Coulomb contact",
                store.text(argument)
            ));
            continue;
        };
        // Oriented so that the first velocity counts positive (`x' - v0`,
        // not `-x' + v0`); the term's factor carries the sign.
        let mut orientation = 1.0;
        if direction
            .iter()
            .find(|&&c| c != 0.0)
            .is_some_and(|&c| c < 0.0)
        {
            orientation = -1.0;
            direction.iter_mut().for_each(|c| *c = -*c);
            offset = -offset;
        }
        let existing = found
            .contacts
            .iter()
            .enumerate()
            .find_map(|(k, c)| proportional(&direction, offset, c).map(|alpha| (k, alpha)));
        let (contact, factor) = match existing {
            Some((k, alpha)) => (k, alpha.signum()),
            None => {
                let oriented = if orientation < 0.0 {
                    store.neg(argument)
                } else {
                    argument
                };
                found.contacts.push(Contact {
                    direction,
                    offset,
                    label: store.text(oriented),
                });
                (found.contacts.len() - 1, 1.0)
            }
        };
        found.terms.push(ContactTerm {
            node,
            contact,
            factor: factor * orientation,
        });
    }
    found
}

/// Replaces each contact's sign terms in `forces` by `factor·σ_k`
/// (`sigmas[k]` the input symbol of contact k), then keeps only the
/// contacts in whose sign the forces are affine (∂f/∂σ_k free of every σ);
/// the others go back to plain sign terms with a note. Returns the new
/// forces; `contacts` and `sigmas` are left with the kept contacts.
pub fn substitute_contacts(
    store: &mut Store,
    forces: &[Id],
    contacts: &mut Contacts,
    sigmas: &mut Vec<SymId>,
) -> Vec<Id> {
    loop {
        let mut replaced = forces.to_vec();
        for term in &contacts.terms {
            let Some(&sigma) = sigmas.get(term.contact) else {
                continue;
            };
            let symbol = store.sym(sigma);
            let to = if term.factor < 0.0 {
                store.neg(symbol)
            } else {
                symbol
            };
            for f in replaced.iter_mut() {
                *f = store.replace(*f, term.node, to);
            }
        }
        let non_affine = (0..sigmas.len()).find(|&k| {
            replaced.iter().any(|&f| {
                let slope = store.diff(f, sigmas[k]);
                sigmas.iter().any(|&s| store.depends_on(slope, s))
            })
        });
        let Some(dropped) = non_affine else {
            return replaced;
        };
        let label = contacts.contacts[dropped].label.clone();
        contacts.notes.push(format!(
            "sign({label}) enters the forces other than as a friction force times the sign: \
             it is integrated as a plain discontinuous function, not as a Coulomb contact"
        ));
        contacts.contacts.remove(dropped);
        sigmas.remove(dropped);
        contacts.terms.retain(|t| t.contact != dropped);
        for term in contacts.terms.iter_mut() {
            if term.contact > dropped {
                term.contact -= 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Store, Vec<[SymId; 3]>) {
        let mut store = Store::new();
        let a = store.coordinate("x1");
        let b = store.coordinate("x2");
        (store, vec![a, b])
    }

    #[test]
    fn velocity_differences_and_belts_are_contacts_and_positions_are_not() {
        let (mut store, coordinates) = setup();
        store.constant("F", 2.0);
        store.constant("G", 3.0);
        let forces = [
            store
                .parse("-F*sign(x1' - x2') + sign(x1) + sign(x1'*x2')")
                .expect("parses"),
            store
                .parse("F*sign(2*x1' - 2*x2') - G*sign(x2' - 3)")
                .expect("parses"),
        ];
        let found = find_contacts(&mut store, &forces, &coordinates);
        assert_eq!(found.contacts.len(), 2, "{found:?}");
        let joint = &found.contacts[0];
        assert_eq!(joint.direction.len(), 2);
        assert_eq!(joint.direction, vec![1.0, -1.0]);
        assert_eq!(joint.label, "x1' - x2'");
        assert_eq!(joint.offset, 0.0);
        let belt = &found.contacts[1];
        assert_eq!(belt.direction, vec![0.0, 1.0]);
        assert_eq!(belt.offset, -3.0);
        assert_eq!(belt.label, "x2' - 3");
        assert_eq!(belt.single_coordinate(), Some(1));
        assert_eq!(joint.single_coordinate(), None);
        assert_eq!(belt.velocity(&[5.0, 4.0]), 1.0);
        assert_eq!(found.notes.len(), 2, "{:?}", found.notes);
        assert!(found.notes.iter().any(|n| n.starts_with("sign(x1)")));
    }

    #[test]
    fn a_sign_inside_a_nonlinear_function_is_no_contact() {
        let (mut store, coordinates) = setup();
        store.constant("F", 2.0);
        let forces = [
            store.parse("-F*sign(x1')^2 - F*sign(x2')").expect("parses"),
            store.zero(),
        ];
        let mut found = find_contacts(&mut store, &forces, &coordinates);
        assert_eq!(found.contacts.len(), 2);
        let mut sigmas: Vec<SymId> = (0..found.contacts.len())
            .map(|k| store.constant(&format!("sigma{k}"), 0.0))
            .collect();
        let replaced = substitute_contacts(&mut store, &forces, &mut found, &mut sigmas);
        assert_eq!(found.contacts.len(), 1);
        assert_eq!(found.contacts[0].label, "x2'");
        assert_eq!(sigmas.len(), 1);
        assert!(store.depends_on(replaced[0], sigmas[0]));
        assert!(found.notes.iter().any(|n| n.starts_with("sign(x1')")));
    }
}
