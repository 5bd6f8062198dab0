//! External loads: a total force spread over a region's particles by volume (force density
//! `b = F φ(t) / V_region`).

use crate::forces::time_fn::TimeFn;

#[derive(Clone, Debug)]
pub struct Load {
    pub indices: Vec<u32>,
    /// Force density (N/m³) at factor 1.
    pub density: [f64; 3],
    pub time: TimeFn,
}

impl Load {
    pub fn new(indices: Vec<u32>, total_force: [f64; 3], region_volume: f64, time: TimeFn) -> Load {
        let d = total_force.map(|f| f / region_volume);
        Load { indices, density: d, time }
    }

    pub fn density_at(&self, t: f64) -> [f64; 3] {
        let a = self.time.value(t);
        self.density.map(|b| b * a)
    }
}
