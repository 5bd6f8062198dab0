//! Fragments: the connected pieces of intact bonds (union–find over the families), for the
//! fragment-size statistics of a run (docs/theory.md §13).

use crate::discretization::neighbors::Families;

/// Root of `i` with path halving.
fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[parent[i as usize] as usize];
        parent[i as usize] = p;
        i = p;
    }
    i
}

/// A fragment label per particle: particles joined by a chain of intact bonds share a label.
/// Labels run 0, 1, 2, … in order of each fragment's first particle, so they are deterministic.
pub fn labels(fam: &Families, n: usize) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for i in 0..n {
        fam.each_bond(i, |slot, j| {
            if fam.is_alive(slot) {
                let (a, b) = (find(&mut parent, i as u32), find(&mut parent, j as u32));
                if a != b {
                    // the smaller index becomes the root, so roots are first particles
                    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                    parent[hi as usize] = lo;
                }
            }
        });
    }
    let mut label = vec![u32::MAX; n];
    let mut next = 0u32;
    for i in 0..n {
        let r = find(&mut parent, i as u32) as usize;
        if label[r] == u32::MAX {
            label[r] = next;
            next += 1;
        }
        label[i] = label[r];
    }
    label
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretization::neighbors::{survey, BodyRange};

    fn chain_families(n: usize) -> Families {
        // particles on a line one spacing apart, horizon 1.5 spacings: each bonds its neighbours
        let pts: Vec<[f64; 3]> = (0..n).map(|i| [i as f64, 0.0, 0.0]).collect();
        let vols = vec![1.0; n];
        let ranges = [BodyRange { range: 0..n, horizon: 1.5, spacing: 1.0 }];
        let sv = survey(&pts, &vols, None, &ranges);
        Families::build(&pts, &sv.counts, &sv.coded, &ranges)
    }

    fn cut(fam: &mut Families, i: usize, j: usize) {
        for (a, b) in [(i, j), (j, i)] {
            let s = fam.slot_of(a, b).unwrap();
            fam.alive[s / crate::discretization::neighbors::GROUP] &=
                !(1 << (s % crate::discretization::neighbors::GROUP));
        }
    }

    #[test]
    fn intact_chain_is_one_fragment_and_cuts_split_it() {
        let mut fam = chain_families(10);
        assert!(labels(&fam, 10).iter().all(|&l| l == 0));
        cut(&mut fam, 3, 4);
        cut(&mut fam, 6, 7);
        assert_eq!(labels(&fam, 10), vec![0, 0, 0, 0, 1, 1, 1, 2, 2, 2]);
    }

    #[test]
    fn an_isolated_particle_is_its_own_fragment() {
        let mut fam = chain_families(5);
        cut(&mut fam, 1, 2);
        cut(&mut fam, 2, 3);
        assert_eq!(labels(&fam, 5), vec![0, 0, 1, 2, 2]);
    }
}
