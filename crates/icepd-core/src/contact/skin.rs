//! Verlet skins: contact candidate lists are built with a margin (the skin) and stay valid until
//! particles (and structures) have moved far enough to close it. The lists are supersets of the
//! pairs in contact, and candidates out of range contribute exactly nothing, so results never
//! depend on when a list was rebuilt (checkpoints resume bit-identically).

use crate::discretization::record::Rec;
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

    /// Positions at the last build.
    pub fn reference(&self) -> &[[f64; 3]] {
        &self.reference
    }

    pub fn reset(&mut self, cur: &[Rec]) {
        self.reference.clear();
        self.reference.extend(cur.iter().map(|c| [c[0], c[1], c[2]]));
        self.max_displacement = 0.0;
    }

    /// Update the largest displacement from the current positions (an exact max reduction, so
    /// thread-independent).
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

    /// Whether every particle's displacement plus `travel` is still below its margin.
    pub fn fits(&self, cur: &[Rec], margin: &[f32], travel: f64) -> bool {
        cur.par_iter().zip(&self.reference).zip(margin).with_min_len(4096).all(|((c, r), &m)| {
            let room = m as f64 - travel;
            let d2 = (c[0] - r[0]).powi(2) + (c[1] - r[1]).powi(2) + (c[2] - r[2]).powi(2);
            room > 0.0 && d2 < room * room
        })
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
