//! What an expression depends on: coordinates, velocities, time.

use crate::model::types::Span;

/// A set of coordinate indices, iterated in increasing order. The first
/// [`IndexSet::INLINE`] indices are bits of a mask, so the sets of most
/// models never allocate; larger indices go to a sorted vector.
#[derive(Debug, Clone, Default)]
pub(super) struct IndexSet {
    low: u128,
    high: Vec<usize>,
}

impl IndexSet {
    const INLINE: usize = 128;

    pub(super) fn is_empty(&self) -> bool {
        self.low == 0 && self.high.is_empty()
    }

    pub(super) fn insert(&mut self, index: usize) {
        if index < Self::INLINE {
            self.low |= 1u128 << index;
        } else if let Err(at) = self.high.binary_search(&index) {
            self.high.insert(at, index);
        }
    }

    pub(super) fn union_with(&mut self, other: &IndexSet) {
        self.low |= other.low;
        for &index in &other.high {
            self.insert(index);
        }
    }

    pub(super) fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        let mut bits = self.low;
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let index = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            Some(index)
        })
        .chain(self.high.iter().copied())
    }
}

/// What an expression depends on.
#[derive(Debug, Clone, Default)]
pub(super) struct Deps {
    pub(super) coords: IndexSet,
    pub(super) velocities: IndexSet,
    pub(super) time: bool,
    /// Where a velocity first appears (directly or through a let).
    pub(super) velocity_span: Option<Span>,
}

impl Deps {
    pub(super) fn is_constant(&self) -> bool {
        self.coords.is_empty() && self.velocities.is_empty() && !self.time
    }

    pub(super) fn merge(&mut self, other: &Deps) {
        self.coords.union_with(&other.coords);
        self.velocities.union_with(&other.velocities);
        self.time |= other.time;
        if self.velocity_span.is_none() {
            self.velocity_span = other.velocity_span;
        }
    }
}
