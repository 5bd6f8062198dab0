//! Verlet skins: contact candidate lists are built with a margin (the skin) and stay valid until
//! particles (and structures) have moved far enough to close it. The lists are supersets of the
//! pairs in contact, and candidates out of range contribute exactly nothing, so results never
//! depend on when a list was rebuilt (checkpoints resume bit-identically).

use crate::record::Rec;
use rayon::prelude::*;

pub struct Skin {
    /// Positions when the lists were last built.
    reference: Vec<[f64; 3]>,
    /// Largest particle displacement since then, updated each step.
    pub max_displacement: f64,
}

impl Skin {
    pub fn new() -> Skin {
        Skin { reference: Vec::new(), max_displacement: f64::INFINITY }
    }

    /// Whether the lists must be rebuilt before use.
    pub fn stale(&self) -> bool {
        self.reference.is_empty()
    }

    pub fn invalidate(&mut self) {
        self.reference.clear();
        self.max_displacement = f64::INFINITY;
    }

    pub fn reset(&mut self, cur: &[Rec]) {
        self.reference.clear();
        self.reference.extend(cur.iter().map(|c| [c[0], c[1], c[2]]));
        self.max_displacement = 0.0;
    }

    /// Update `max_displacement` from the current positions (the exact maximum, thread-independent).
    pub fn measure(&mut self, cur: &[Rec]) {
        if self.reference.is_empty() {
            return;
        }
        let m2 = cur
            .par_iter()
            .zip(&self.reference)
            .with_min_len(4096)
            .map(|(c, r)| (c[0] - r[0]).powi(2) + (c[1] - r[1]).powi(2) + (c[2] - r[2]).powi(2))
            .reduce(|| 0.0, f64::max);
        self.max_displacement = m2.sqrt();
    }

    pub fn bytes(&self) -> usize {
        self.reference.capacity() * 24
    }
}

impl Default for Skin {
    fn default() -> Self {
        Skin::new()
    }
}
