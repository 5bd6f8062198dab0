//! Space-filling-curve ordering (docs/performance.md, "Design notes" item 1): particles sorted along a Morton
//! (Z-order) curve keep neighbours close in memory.

fn spread(mut v: u64) -> u64 {
    // interleave the low 21 bits of v with two zero bits each
    v &= 0x1f_ffff;
    v = (v | v << 32) & 0x1f00000000ffff;
    v = (v | v << 16) & 0x1f0000ff0000ff;
    v = (v | v << 8) & 0x100f00f00f00f00f;
    v = (v | v << 4) & 0x10c30c30c30c30c3;
    v = (v | v << 2) & 0x1249249249249249;
    v
}

/// Morton code of a point on a grid of cell size `h` anchored at `origin`.
pub fn code(p: [f64; 3], origin: [f64; 3], h: f64) -> u64 {
    let c = |k: usize| (((p[k] - origin[k]) / h).floor().max(0.0) as u64).min(0x1f_ffff);
    spread(c(0)) | spread(c(1)) << 1 | spread(c(2)) << 2
}

/// The permutation that sorts particles by (group key, Morton code, original index).
pub fn order(points: &[[f64; 3]], group: &[u16], h: f64) -> Vec<u32> {
    let mut origin = [f64::INFINITY; 3];
    for p in points {
        for k in 0..3 {
            origin[k] = origin[k].min(p[k]);
        }
    }
    let mut keys: Vec<(u16, u64, u32)> =
        points.iter().zip(group).enumerate().map(|(i, (p, &g))| (g, code(*p, origin, h), i as u32)).collect();
    keys.sort_unstable();
    keys.into_iter().map(|k| k.2).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaves_bits() {
        assert_eq!(spread(0b11), 0b1001);
        assert_eq!(code([1.5, 0.5, 0.5], [0.0; 3], 1.0), 1);
        assert_eq!(code([0.5, 1.5, 0.5], [0.0; 3], 1.0), 2);
        assert_eq!(code([0.5, 0.5, 1.5], [0.0; 3], 1.0), 4);
    }

    #[test]
    fn order_is_a_permutation_grouped_first() {
        let pts: Vec<[f64; 3]> = (0..100).map(|i| [(i % 7) as f64, (i % 5) as f64, (i % 3) as f64]).collect();
        let grp: Vec<u16> = (0..100).map(|i| (i % 2) as u16).collect();
        let o = order(&pts, &grp, 1.0);
        let mut seen = o.clone();
        seen.sort();
        assert_eq!(seen, (0..100).collect::<Vec<u32>>());
        assert!(o[..50].iter().all(|&i| grp[i as usize] == 0));
    }
}
