//! Engine-level checks: kernel agreement, thread independence, momentum, critical-stretch vectors.

mod common;

use icepd_core::geometry::lattice::lattice;
use icepd_core::geometry::shape::Shape;
use icepd_core::material::failure::Criterion;
use icepd_core::material::{self, pmb, BondParams, Kernel, Model};
use icepd_core::observe;
use icepd_core::solver::simulation::{BodyParams, Simulation};

fn block(n: usize, s0: f64) -> Simulation {
    block_with(n, common::pmb_body(7e9, 900.0, 1e-3, s0))
}

/// A cube of n³ particles 1 mm apart, of body `bp`, at half the stable step.
fn block_with(n: usize, bp: BodyParams) -> Simulation {
    let dx = 1e-3;
    let pts = lattice(&Shape::Box { min: [0.0; 3], max: [n as f64 * dx; 3] }, dx);
    let mut sim = Simulation::new(&pts, &vec![dx * dx * dx; pts.len()], &vec![0; pts.len()], &[bp]).unwrap();
    sim.set_dt(0.5 * sim.stable_dt());
    sim
}

/// A pseudo-random but reproducible velocity field.
fn shake(sim: &mut Simulation, amp: f64) {
    let mut state = 0x2545F4914F6CDD1Du64;
    let mut vel = vec![[0.0; 3]; sim.len()];
    for v in vel.iter_mut() {
        for c in v.iter_mut() {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            *c = amp * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
    }
    sim.set_velocities(vel).unwrap();
}

#[test]
fn simd_and_portable_kernels_agree() {
    // a processor with AVX2 and FMA compares at least the AVX2 kernel with the portable one (the
    // AVX-512 ones only run where the processor has AVX-512F)
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        assert!(Kernel::available().contains(&Kernel::Avx2));
    }
    kernels_agree(block(14, 3e-4));
    // off the lattice: per-bond f32 lengths instead of length classes (neighbors.rs)
    let dx = 1e-3;
    let mut pts = lattice(&Shape::Box { min: [0.0; 3], max: [14.0 * dx; 3] }, dx);
    for (k, p) in pts.iter_mut().enumerate() {
        p[1] += 0.02 * dx * ((k * 7919 % 17) as f64 / 17.0 - 0.5);
    }
    let mut sim = Simulation::new(
        &pts,
        &vec![dx * dx * dx; pts.len()],
        &vec![0; pts.len()],
        &[common::pmb_body(7e9, 900.0, dx, 3e-4)],
    )
    .unwrap();
    sim.set_dt(0.5 * sim.stable_dt());
    assert!(
        !sim.fam().len.is_empty()
            && sim.fam().class.iter().all(|&c| c == icepd_core::discretization::neighbors::UNCODED)
    );
    kernels_agree(sim);
    // 52³ particles: 4.5 MB of records, above avx512::lanes::PREFETCH_ABOVE, so the AVX-512 kernel's
    // prefetching path runs (the other kernels have none)
    #[cfg(target_arch = "x86_64")]
    if Kernel::available().contains(&Kernel::Avx512) {
        assert!(52usize.pow(3) * 32 > icepd_core::material::avx512::lanes::PREFETCH_ABOVE);
        kernels_agree(block(52, 3e-4));
    }
}

fn kernels_agree(mut sim: Simulation) {
    shake(&mut sim, 2.0);
    sim.advance(20).unwrap(); // deform and break some bonds
    let n = sim.len();
    let (mut a, mut b) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    let sc = sim.root_lambda();
    // the tensile criterion alone, with a compressive one, and the energy criterion alone
    let p = sim.bodies()[0].bond;
    let (f, wc) = (p.failure, 0.5 * p.c * p.failure.s0 * p.failure.s0 * 1e-3);
    for (k, bond) in [
        p,
        BondParams { failure: Criterion { s0c: 0.5 * f.s0, ..f }, ..p },
        BondParams { failure: Criterion { s0: f64::INFINITY, wc, ..f }, ..p },
    ]
    .into_iter()
    .enumerate()
    {
        let mut fa = sim.fam().clone();
        material::forces_with(sim.cur(), sc, None, &mut fa, sim.body(), &[bond], &mut a, Kernel::Portable);
        assert!(fa.alive_bonds() < sim.fam().bonds, "some bonds should have broken");
        // the compressive and the energy criterion break more in this call
        assert!(k == 0 || fa.alive_bonds() < sim.fam().alive_bonds(), "variant {k}: no bond broke");
        let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(scale > 0.0);
        // every wider kernel this processor runs gives the portable forces and broken bonds
        for kernel in Kernel::available().into_iter().skip(1) {
            let mut fb = sim.fam().clone();
            b.iter_mut().for_each(|f| *f = [0.0; 3]);
            material::forces_with(sim.cur(), sc, None, &mut fb, sim.body(), &[bond], &mut b, kernel);
            for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                assert!((x - y).abs() <= 1e-12 * scale, "{kernel:?}: {x} vs {y}");
            }
            assert_eq!(fa.alive, fb.alive, "{kernel:?}");
        }
    }
}

#[test]
fn thread_count_does_not_change_results() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = block(12, 4e-4);
            shake(&mut sim, 2.0);
            sim.advance(30).unwrap();
            (sim.cur().to_vec(), sim.fam().alive.clone(), observe::strain_energy(&sim), observe::kinetic_energy(&sim))
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.0 == b.0 && a.1 == b.1);
    assert_eq!(a.2.to_bits(), b.2.to_bits());
    assert_eq!(a.3.to_bits(), b.3.to_bits());
}

/// LPS too (the dilatation pass before the force pass): 1 and 2 threads give bit-identical
/// positions, broken bonds and energies, with bonds breaking.
#[test]
fn thread_count_does_not_change_lps_results() {
    let bond = common::lps_bond(1e-3, 4e-4, false);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = block_with(
                12,
                BodyParams {
                    density: 900.0,
                    bond,
                    surface_correction: false,
                    thin: false,
                    flexural: false,
                    at_surface: false,
                },
            );
            shake(&mut sim, 2.0);
            sim.advance(30).unwrap();
            (
                sim.cur().to_vec(),
                sim.fam().alive.clone(),
                observe::strain_energy(&sim),
                observe::kinetic_energy(&sim),
                sim.fam().alive_bonds() < sim.fam().bonds,
            )
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.4, "no bond broke: the test would not see a thread-dependent failure order");
    assert!(a.0 == b.0 && a.1 == b.1);
    assert_eq!(a.2.to_bits(), b.2.to_bits());
    assert_eq!(a.3.to_bits(), b.3.to_bits());
}

#[test]
fn momentum_is_conserved_with_fracture() {
    let mut sim = block(10, 2e-4);
    shake(&mut sim, 3.0);
    let p0 = observe::momentum(&sim);
    sim.advance(200).unwrap();
    let p1 = observe::momentum(&sim);
    assert!(sim.fam().alive_bonds() < sim.fam().bonds);
    let m = 900.0 * 1e-9 * sim.len() as f64 * 3.0;
    for k in 0..3 {
        assert!((p1[k] - p0[k]).abs() < 1e-12 * m, "{:?} vs {:?}", p0, p1);
    }
}

/// Gives every particle the velocity that carries every bond to stretch `s` within one step (a
/// homogeneous dilatation about the centre; negative `s` compresses).
fn dilate(sim: &mut Simulation, s: f64) {
    let c =
        sim.x0().iter().fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]).map(|x| x / sim.len() as f64);
    let dt = sim.dt();
    let vel = sim.x0().iter().map(|x| [0, 1, 2].map(|k| s / dt * (x[k] - c[k]))).collect();
    sim.set_velocities(vel).unwrap();
}

#[test]
fn critical_stretch_vectors() {
    // a homogeneous dilatation that brings every bond to f·s0 in one step breaks them iff f > 1
    for (f, expect_all) in [(0.99, false), (1.01, true)] {
        let s0 = 5.0e-4;
        let mut sim = block(8, s0);
        dilate(&mut sim, f * s0);
        sim.advance(1).unwrap();
        let alive = sim.fam().alive_bonds();
        if expect_all {
            assert_eq!(alive, 0);
        } else {
            assert_eq!(alive, sim.fam().bonds);
        }
    }
}

/// The compressive criterion (docs/physics.md §2, `s < −s0c`): a homogeneous compression to f·s0c in one
/// step breaks every bond iff f > 1; the tensile s0 is out of reach.
#[test]
fn compressive_critical_stretch_vectors() {
    for (f, expect_all) in [(0.99, false), (1.01, true)] {
        let s0c = 2.0e-3;
        let mut bp = common::pmb_body(7e9, 900.0, 1e-3, 1.0);
        bp.bond.failure.s0c = s0c;
        let mut sim = block_with(8, bp);
        dilate(&mut sim, -f * s0c);
        sim.advance(1).unwrap();
        assert_eq!(sim.fam().alive_bonds(), if expect_all { 0 } else { sim.fam().bonds }, "f = {f}");
    }
}

/// The energy criterion (failure.rs: a stretched bond breaks when `½ c s² |ξ| > w_c`): under one
/// homogeneous stretch s the long bonds break and the short ones hold, the cut at
/// `|ξ| = 2 w_c/(c s²)`, put at 1.9 Δx (between the √3 Δx and 2 Δx shells); compressed bonds never
/// break by energy.
#[test]
fn energy_criterion_cuts_at_the_bond_length_it_implies() {
    let (dx, s) = (1e-3, 1.0e-3);
    let mut bp = common::pmb_body(7e9, 900.0, dx, 1.0);
    bp.bond.failure.wc = 0.5 * bp.bond.c * s * s * 1.9 * dx;
    for sign in [1.0, -1.0] {
        let mut sim = block_with(8, bp);
        dilate(&mut sim, sign * s);
        sim.advance(1).unwrap();
        let (mut held, mut real) = (0u64, 0u64);
        for i in 0..sim.len() {
            let first = sim.fam().group_start[i] as usize * icepd_core::discretization::neighbors::GROUP;
            for slot in first..first + sim.fam().real_len(i) {
                let short = sim.fam().length(slot) < 1.9 * dx;
                let expect = sign < 0.0 || short;
                assert_eq!(sim.fam().is_alive(slot), expect, "bond of length {} (sign {sign})", sim.fam().length(slot));
                held += expect as u64;
                real += 1;
            }
        }
        assert_eq!(real, sim.fam().bonds);
        // the cut falls inside the family: some bonds of each kind
        assert!(held > 0 && (sign < 0.0 || held < real), "{held} of {real}");
    }
}

#[test]
fn runaway_is_reported() {
    let mut sim = block(6, 1.0);
    sim.set_speed_limit(10.0);
    sim.set_velocity(&[5], [100.0, 0.0, 0.0]).unwrap();
    let e = sim.advance(1).unwrap_err();
    assert!(e.to_string().contains("unstable at step 1"), "{e}");
}

/// LPS with ν = 1/4 and ω = δ/|ξ| is PMB in the bulk, with the micromodulus `18k/Σ|ξ|βV` of the
/// discrete family (docs/theory.md §8): interior force densities of a non-affine deformation agree
/// to rounding, the bond lengths being exact (length classes, neighbors.rs; with the f32 lengths
/// before them the two differed by about 1e-8 of the largest force).
#[test]
fn lps_at_quarter_with_inverse_length_influence_is_pmb_in_the_bulk() {
    let (n, dx) = (16usize, 1e-3);
    let pts = lattice(&Shape::Box { min: [0.0; 3], max: [n as f64 * dx; 3] }, dx);
    let k = pmb::bulk_modulus(7e9, 0.25);
    let g = 0.6 * k;
    let d = 3.015 * dx;
    let c_iso = 18.0 * k / icepd_core::discretization::surface::bulk_moment(3.015, dx);
    let base = BondParams {
        model: Model::Pmb,
        c: c_iso,
        bulk: k,
        shear: g,
        inverse_length: true,
        horizon: d,
        spacing: dx,
        failure: Criterion {
            s0: 1.0,
            s0c: f64::INFINITY,
            wc: f64::INFINITY,
            rate: None,
            alpha: 0.0,
            surface: f64::INFINITY,
        },
    };
    let forces = |model: Model| {
        let bp = BodyParams {
            density: 900.0,
            bond: BondParams { model, ..base },
            surface_correction: false,
            thin: false,
            flexural: false,
            at_surface: false,
        };
        let mut sim = Simulation::new(&pts, &vec![dx * dx * dx; pts.len()], &vec![0; pts.len()], &[bp]).unwrap();
        sim.set_dt(1e-9);
        let c = 0.5 * n as f64 * dx;
        let dt = sim.dt();
        let vel = sim
            .x0()
            .iter()
            .map(|x| {
                let (a, b) = (x[0] - c, x[1] - c);
                [1e-2 * a * a / dt, 1e-2 * a * b / dt, 3e-3 * b * b / dt]
            })
            .collect();
        sim.set_velocities(vel).unwrap();
        sim.advance(1).unwrap();
        let inner: Vec<usize> = (0..sim.len())
            .filter(|&i| sim.x0()[i].iter().all(|&x| x > 2.0 * d + dx && x < n as f64 * dx - 2.0 * d - dx))
            .collect();
        (inner.iter().map(|&i| sim.force()[i]).collect::<Vec<_>>(), inner.len())
    };
    let (fp, np) = forces(Model::Pmb);
    let (fl, nl) = forces(Model::Lps);
    assert_eq!(np, nl);
    assert!(np > 0);
    let scale = fp.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 1e6);
    for (a, b) in fp.iter().flatten().zip(fl.iter().flatten()) {
        assert!((a - b).abs() <= 1e-11 * scale, "{a} vs {b}");
    }
}

#[test]
fn lps_simd_and_portable_kernels_agree() {
    use icepd_core::material::lps;
    // on the lattice (length classes) and off it (per-bond lengths, neighbors.rs)
    for (inverse_length, jitter) in [(false, false), (true, false), (false, true)] {
        let (n, dx) = (12usize, 1e-3);
        let mut pts = lattice(&Shape::Box { min: [0.0; 3], max: [n as f64 * dx; 3] }, dx);
        if jitter {
            for (k, p) in pts.iter_mut().enumerate() {
                p[2] += 0.02 * dx * ((k * 7919 % 17) as f64 / 17.0 - 0.5);
            }
        }
        let bond = common::lps_bond(dx, 3e-4, inverse_length);
        let bp = BodyParams {
            density: 900.0,
            bond,
            surface_correction: false,
            thin: false,
            flexural: false,
            at_surface: false,
        };
        let mut sim = Simulation::new(&pts, &vec![dx * dx * dx; pts.len()], &vec![0; pts.len()], &[bp]).unwrap();
        assert_eq!(sim.fam().len.is_empty(), !jitter);
        sim.set_dt(0.5 * sim.stable_dt());
        shake(&mut sim, 2.0);
        sim.advance(20).unwrap();
        let np = sim.len();
        // the tensile criterion alone (as run), with a compressive one, and the energy one alone
        let (f, wc) = (bond.failure, 0.5 * bond.c * bond.failure.s0 * bond.failure.s0 * dx);
        let variants = [
            bond,
            BondParams { failure: Criterion { s0c: 0.5 * f.s0, ..f }, ..bond },
            BondParams { failure: Criterion { s0: f64::INFINITY, wc, ..f }, ..bond },
        ];
        for (v, bond) in variants.into_iter().enumerate() {
            let mut out = Vec::new();
            // every kernel this processor runs, the portable one first
            for kernel in Kernel::available() {
                let mut pb = vec![[0.0; 2]; np];
                lps::dilatation_with(sim.cur(), sim.fam(), sim.body(), &[bond], sim.lps_m(), &mut pb, kernel);
                let mut fam = sim.fam().clone();
                let mut f = vec![[0.0; 3]; np];
                material::forces_with(
                    sim.cur(),
                    sim.root_lambda(),
                    Some(&pb),
                    &mut fam,
                    sim.body(),
                    &[bond],
                    &mut f,
                    kernel,
                );
                out.push((pb, f, fam.alive));
            }
            let scale = out[0].1.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(scale > 0.0);
            for o in &out[1..] {
                for (a, b) in out[0].1.iter().flatten().zip(o.1.iter().flatten()) {
                    assert!((a - b).abs() <= 1e-10 * scale, "{a} vs {b}");
                }
                assert_eq!(out[0].2, o.2, "variant {v}");
            }
            let left = out[0].2.iter().map(|m| m.count_ones() as u64).sum::<u64>();
            assert!(left < sim.fam().bonds, "some bonds broke");
            assert!(v == 0 || left < sim.fam().alive_bonds(), "variant {v}: no bond broke in this call");
        }
    }
}
