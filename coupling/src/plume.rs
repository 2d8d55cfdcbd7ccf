//! The spray cloud as a plume: its mass, how high it has risen, how far it has spread and how
//! fast the air moves (issue 12's measures of "a cloud that rises from the basin").
//!
//! The cloud is a density field on the grid's cells (kg/m³): `waterfall run` measures the mist
//! density where `cloud.mist` is on (the visible cloud; issue 12 defines the top on it) and the
//! spray vapour of Eq. (16) otherwise. A cell belongs to the plume when its density
//! is at least [`Plume::THRESHOLD`] of the field's peak; the plume's **top** is the upper face of
//! the highest such cell above the basin surface (m), its **spread** the largest horizontal
//! distance (m) of such a cell's centre from the plume's mass centre, and the **air speeds** are
//! the largest |u| (m/s) at cell centres, over the whole grid and in the plunge zone (the cells
//! whose centres are within [`Plume::PLUNGE_ZONE_HEIGHT`] of the basin surface).

use nalgebra::Vector3;
use waterfall_stable_fluids::StableFluids;

/// One frame's measures of the cloud.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Plume {
    /// Time of the frame (s).
    pub time: f64,
    /// Cloud mass Σ ρ h³ (kg).
    pub mass: f64,
    /// Largest cell density (kg/m³).
    pub peak_density: f64,
    /// Top of the plume above the basin surface (m); 0 without a cloud.
    pub top: f64,
    /// Horizontal radius of the plume around its mass centre (m); 0 without a cloud.
    pub spread: f64,
    /// Largest air speed at a cell centre anywhere in the grid (m/s).
    pub peak_air_speed: f64,
    /// Largest air speed at a cell centre within the plunge zone (m/s).
    pub plunge_air_speed: f64,
}

impl Plume {
    /// Share of the peak density from which a cell belongs to the plume (issue 12: 1 %).
    pub const THRESHOLD: f64 = 0.01;
    /// Height above the basin surface of the plunge zone's air (m).
    pub const PLUNGE_ZONE_HEIGHT: f64 = 10.0;
    /// Header of `cloud.csv` (one row per frame).
    pub const CSV_HEADER: &'static str = "time_s,cloud_kg,peak_density_kg_m3,top_m,spread_m,\
peak_air_speed_m_s,plunge_air_speed_m_s";

    /// Measures the cloud `density` (kg/m³, one value per cell of `fluid`'s grid, x fastest)
    /// of `fluid` at `time` (s) above the basin surface `basin_z` (m).
    ///
    /// # Panics
    /// Never for a `density` of the grid's length; a shorter slice is measured as far as it
    /// goes (the rest counts as empty).
    pub fn measure(fluid: &StableFluids, density: &[f64], basin_z: f64, time: f64) -> Plume {
        let g = fluid.grid();
        let [nx, ny, nz] = g.dims;
        let h = g.cell_size;
        let idx = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
        let at = |i, j, k| density.get(idx(i, j, k)).copied().unwrap_or(0.0);
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        let mut mass = 0.0;
        let mut peak = 0.0f64;
        let mut centre = Vector3::zeros();
        let mut peak_air = 0.0f64;
        let mut plunge_air = 0.0f64;
        // Every cell (i, j, k), x fastest.
        let cells = || {
            (0..nz).flat_map(move |k| (0..ny).flat_map(move |j| (0..nx).map(move |i| (i, j, k))))
        };
        for (i, j, k) in cells() {
            let rho = finite(at(i, j, k)).max(0.0);
            let c = g.cell_centre(i, j, k);
            mass += rho * h * h * h;
            peak = peak.max(rho);
            centre += c * rho;
            let u = finite(fluid.sample_velocity(&c).norm());
            peak_air = peak_air.max(u);
            if c.z - basin_z <= Self::PLUNGE_ZONE_HEIGHT {
                plunge_air = plunge_air.max(u);
            }
        }
        let mut top = 0.0f64;
        let mut spread = 0.0f64;
        if peak > 0.0 && mass > 0.0 {
            let centre = centre * (h * h * h / mass);
            let cut = Self::THRESHOLD * peak;
            for (i, j, k) in cells().filter(|&(i, j, k)| finite(at(i, j, k)) >= cut) {
                let c = g.cell_centre(i, j, k);
                top = top.max(c.z + 0.5 * h - basin_z);
                spread = spread.max((c.x - centre.x).hypot(c.y - centre.y));
            }
        }
        Plume {
            time,
            mass,
            peak_density: peak,
            top,
            spread,
            peak_air_speed: peak_air,
            plunge_air_speed: plunge_air,
        }
    }

    /// A row of `cloud.csv` read back ([`Plume::csv_row`]); `None` if it is not seven numbers.
    pub fn parse_csv_row(row: &str) -> Option<Plume> {
        let v: Vec<f64> = row
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()?;
        let [
            time,
            mass,
            peak_density,
            top,
            spread,
            peak_air_speed,
            plunge_air_speed,
        ] = <[f64; 7]>::try_from(v).ok()?;
        Some(Plume {
            time,
            mass,
            peak_density,
            top,
            spread,
            peak_air_speed,
            plunge_air_speed,
        })
    }

    /// The frame's row of `cloud.csv` (round-trip precision).
    pub fn csv_row(&self) -> String {
        format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            self.time,
            self.mass,
            self.peak_density,
            self.top,
            self.spread,
            self.peak_air_speed,
            self.plunge_air_speed
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use waterfall_stable_fluids::{FluidConfig, GridSpec};

    fn fluid() -> StableFluids {
        let g = GridSpec::new([6, 5, 8], 0.5, Vector3::new(-1.5, 0.0, 0.0)).unwrap();
        StableFluids::new(FluidConfig::new(g)).unwrap()
    }

    /// A box of known density: mass, top, spread and the threshold as defined.
    #[test]
    fn a_known_cloud_is_measured_as_defined() {
        let f = fluid();
        let [nx, ny, nz] = f.grid().dims;
        let mut rho = vec![0.0; nx * ny * nz];
        let idx = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
        // Two cells at the peak (k = 0, 1) and one at 2 % of it at k = 5; one below 1 % at k = 7.
        rho[idx(2, 2, 0)] = 1.0;
        rho[idx(2, 2, 1)] = 1.0;
        rho[idx(5, 2, 5)] = 0.02;
        rho[idx(2, 2, 7)] = 0.005;
        let p = Plume::measure(&f, &rho, 0.0, 3.0);
        let v = 0.125;
        assert!((p.mass - 2.025 * v).abs() < 1e-15, "{p:?}");
        assert_eq!(p.peak_density, 1.0);
        // Top: upper face of k = 5 is 3.0 m; the k = 7 cell is below the 1 % cut.
        assert!((p.top - 3.0).abs() < 1e-12, "{p:?}");
        // Mass centre x ≈ cell 2's centre -0.25 plus a little of cell 5 (1.25); the spread is
        // the distance of cell 5 from it.
        let cx = (2.0 * -0.25 + 0.02 * 1.25 + 0.005 * -0.25) / 2.025;
        assert!((p.spread - (1.25 - cx)).abs() < 1e-12, "{p:?}");
        assert_eq!(p.peak_air_speed, 0.0);
        let row = p.csv_row();
        assert_eq!(row.split(',').count(), Plume::CSV_HEADER.split(',').count());
        assert!(row.starts_with("3e0,"), "{row}");
        assert_eq!(Plume::parse_csv_row(&row), Some(p));
        assert_eq!(Plume::parse_csv_row("1,2,3"), None);
    }

    #[test]
    fn no_cloud_is_zero_and_nan_counts_as_empty() {
        let f = fluid();
        let n = 6 * 5 * 8;
        let p = Plume::measure(&f, &vec![0.0; n], 0.0, 0.0);
        assert_eq!((p.mass, p.top, p.spread), (0.0, 0.0, 0.0));
        let mut rho = vec![0.0; n];
        rho[0] = f64::NAN;
        rho[1] = 0.5;
        let p = Plume::measure(&f, &rho, 0.0, 0.0);
        assert!(
            p.mass.is_finite() && (p.mass - 0.5 * 0.125).abs() < 1e-15,
            "{p:?}"
        );
        // A short slice is measured as far as it goes.
        let p = Plume::measure(&f, &rho[..2], 0.0, 0.0);
        assert!((p.top - 0.5).abs() < 1e-12, "{p:?}");
    }
}
