//! Floating ice: weight and hydrostatic buoyancy of a body resting on still water (docs/theory.md
//! §13). The reference configuration floats in equilibrium with draught `d0 = ρ_i/ρ_w H`; a particle
//! displaced by `u_z` carries its column's share of the net vertical force,
//! `b_z = g (ρ_w clamp((d0 − u_z)/H, 0, 1) − ρ_i)` (N/m³): zero at rest, a Winkler restoring force
//! `−ρ_w g u_z / H` while the column is partly submerged, the bare weight once lifted clear, full
//! buoyancy once pushed under. No added mass, drag or waves.

#[derive(Clone, Debug)]
pub struct Buoyancy {
    pub range: std::ops::Range<usize>,
    pub water_density: f64,
    pub ice_density: f64,
    pub gravity: f64,
    /// Column height H: the body's reference extent along z.
    pub thickness: f64,
}

impl Buoyancy {
    /// Net vertical force density on a particle displaced `uz` upward from its reference position.
    #[inline]
    pub fn density(&self, uz: f64) -> f64 {
        let d0 = self.ice_density / self.water_density * self.thickness;
        let wet = ((d0 - uz) / self.thickness).clamp(0.0, 1.0);
        self.gravity * (self.water_density * wet - self.ice_density)
    }

    /// Add the force densities of this body's particles (`cur`, `x0` current and reference positions).
    pub fn add(&self, z: impl Fn(usize) -> f64, x0: &[[f64; 3]], force: &mut [[f64; 3]]) {
        for i in self.range.clone() {
            force[i][2] += self.density(z(i) - x0[i][2]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sheet() -> Buoyancy {
        Buoyancy { range: 0..1, water_density: 1025.0, ice_density: 900.0, gravity: 9.81, thickness: 0.5 }
    }

    #[test]
    fn floats_at_rest_and_restores_like_a_winkler_foundation() {
        let b = sheet();
        assert_eq!(b.density(0.0), 0.0);
        let k = 1025.0 * 9.81 / 0.5; // ρ_w g / H
        assert!((b.density(-0.01) - 0.01 * k).abs() < 1e-9 * k);
        assert!((b.density(0.01) + 0.01 * k).abs() < 1e-9 * k);
    }

    #[test]
    fn lifted_clear_weighs_and_pushed_under_floats_up() {
        let b = sheet();
        assert!((b.density(0.45) + 900.0 * 9.81).abs() < 1e-9); // d0 = 0.439 m
        assert!((b.density(-0.25) - 125.0 * 9.81).abs() < 1e-9);
        // half lifted out of its draught: half the Winkler force of the whole draught
        assert!((b.density(0.5 * 0.439_024_390_243_9) + 0.5 * 900.0 * 9.81).abs() < 1e-6);
    }
}
