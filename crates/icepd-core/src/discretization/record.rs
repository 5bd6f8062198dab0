//! The particle record the force kernels gather: current position and volume, `[x, y, z, V]`,
//! aligned to 32 bytes so that one record never straddles a cache line (docs/performance.md, "Design notes" item 2).

use std::ops::{Deref, DerefMut};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct Rec(pub [f64; 4]);

impl Deref for Rec {
    type Target = [f64; 4];
    fn deref(&self) -> &[f64; 4] {
        &self.0
    }
}

impl DerefMut for Rec {
    fn deref_mut(&mut self) -> &mut [f64; 4] {
        &mut self.0
    }
}
