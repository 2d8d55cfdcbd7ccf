//! The air's unresolved eddies, seen by the drops (issue 11 item 3, issue 12): a sub-grid
//! turbulence estimate from the cloud grid's resolved velocity, and the turbulent dispersion
//! of the spray and curtain parcels by it (`cloud.subgrid_dispersion`).
//!
//! **Why.** The cloud grid (1.2 m cells in the default scene) resolves the curtain's downdraft
//! and the plunge-pool wind but none of the eddies of the shear layers around them, which are
//! what spreads a falling curtain's fragments sideways and keeps fine spray aloft over the
//! basin. Without them a parcel feels the grid's smooth interpolated air only: the curtain
//! fell as a column of constant width (6.1–6.7 m at every height, session 6) and tracked
//! spray was pressed into the basin by the resolved downdraft.
//!
//! **Model.** Per cell, from the resolved strain rate |S| = √(2 S_ij S_ij) (cell-centred
//! differences of the MAC velocity), the Smagorinsky (1963) eddy viscosity ν_t = (C_s Δ)²|S|
//! with C_s = 0.17 (Lilly 1967), and with Yoshizawa's (1986, Phys. Fluids 29:2152) relations
//! ν_t = C_k Δ √k, ε = C_ε k^{3/2}/Δ (C_k = 0.094, C_ε = 1.048) the sub-grid kinetic energy
//! `k = (C_s² Δ |S| / C_k)²` and its dissipation ε (then ε = ν_t |S|², the equilibrium of
//! production and dissipation, within 5.4 %: Yoshizawa's constants give C_s = (C_k³/C_ε)^{1/4}
//! = 0.168). The parcels see the fluctuation of
//! `waterfall_droplet::dispersion` (a Langevin process, σ² = 2k/3, T_L = (½ + ¾C₀)⁻¹ k/ε,
//! crossing trajectories after Csanady 1963) with the well-mixed drift of inhomogeneous
//! Gaussian turbulence (Thomson 1987), `½ ∂σ²/∂x_i + u′_i (u′·∇σ²)/(2σ²)`, so tracers do not
//! gather where the eddies are weak; each parcel responds by its own linearised drag rate,
//! and with two-way coupling its impulse goes back to the air like the rest of its drag.
//!
//! **Limits.** Smagorinsky's estimate belongs to resolved turbulence; at this grid the shear
//! layers are thinner than a cell, so |S| is itself the coarse grid's and k is an estimate, not
//! a measurement (docs/stream.md, "Spread by the air's eddies"). Drops see the eddies of their
//! cell (piecewise constant, gradient by central differences of the cells).

use nalgebra::Vector3;
use waterfall_droplet::Eddies;
use waterfall_stable_fluids::{GridSpec, MacVelocity};

/// Smagorinsky constant C_s (Lilly 1967).
pub const SMAGORINSKY: f64 = 0.17;
/// Yoshizawa's C_k of ν_t = C_k Δ √k (1986).
pub const YOSHIZAWA_CK: f64 = 0.094;
/// Yoshizawa's C_ε of ε = C_ε k^{3/2}/Δ (1986).
pub const YOSHIZAWA_CEPS: f64 = 1.048;

/// Sub-grid eddies per cell of the cloud grid.
#[derive(Debug, Clone)]
pub struct Subgrid {
    grid: GridSpec,
    /// σ² per cell (m²/s²).
    sigma2: Vec<f64>,
    /// T_L per cell (s).
    time: Vec<f64>,
    /// Scratch of [`Subgrid::update`], kept between steps: cell-centred velocity (m/s) and
    /// the diagonal of its gradient (1/s).
    centred: Vec<[f64; 3]>,
    diagonal: Vec<[f64; 3]>,
}

impl Subgrid {
    /// No eddies yet on `grid`.
    pub fn new(grid: &GridSpec) -> Self {
        let n = grid.cell_count();
        Self {
            grid: grid.clone(),
            sigma2: vec![0.0; n],
            time: vec![1.0; n],
            centred: vec![[0.0; 3]; n],
            diagonal: vec![[0.0; 3]; n],
        }
    }

    /// The sub-grid kinetic energy (m²/s²) of the resolved strain rate `strain` (1/s) on cells
    /// of edge `delta` (m): `(C_s² Δ |S| / C_k)²`.
    pub fn energy(strain: f64, delta: f64) -> f64 {
        let r = SMAGORINSKY * SMAGORINSKY / YOSHIZAWA_CK * delta * strain;
        r * r
    }

    /// Recomputes the eddies from the resolved velocity `vel`.
    pub fn update(&mut self, vel: &MacVelocity) {
        let [nx, ny, nz] = self.grid.dims;
        let h = self.grid.cell_size;
        // Cell-centred velocity.
        let idx = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
        let (c, diag) = (&mut self.centred, &mut self.diagonal);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let (u0, u1) = (vel.u.at(i, j, k), vel.u.at(i + 1, j, k));
                    let (v0, v1) = (vel.v.at(i, j, k), vel.v.at(i, j + 1, k));
                    let (w0, w1) = (vel.w.at(i, j, k), vel.w.at(i, j, k + 1));
                    let m = idx(i, j, k);
                    c[m] = [0.5 * (u0 + u1), 0.5 * (v0 + v1), 0.5 * (w0 + w1)];
                    diag[m] = [(u1 - u0) / h, (v1 - v0) / h, (w1 - w0) / h];
                }
            }
        }
        let dims = [nx, ny, nz];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = [i, j, k];
                    let m = idx(i, j, k);
                    // grad[a][b] = ∂u_a/∂x_b.
                    let mut grad = [[0.0f64; 3]; 3];
                    for b in 0..3 {
                        let (mut lo, mut hi) = (p, p);
                        if p[b] > 0 {
                            lo[b] -= 1;
                        }
                        if p[b] + 1 < dims[b] {
                            hi[b] += 1;
                        }
                        let span = (hi[b] - lo[b]) as f64 * h;
                        if span == 0.0 {
                            continue;
                        }
                        let (a0, a1) = (c[idx(lo[0], lo[1], lo[2])], c[idx(hi[0], hi[1], hi[2])]);
                        for a in 0..3 {
                            grad[a][b] = if a == b {
                                diag[m][a]
                            } else {
                                (a1[a] - a0[a]) / span
                            };
                        }
                    }
                    let mut s2 = 0.0;
                    for a in 0..3 {
                        for b in 0..3 {
                            let s = 0.5 * (grad[a][b] + grad[b][a]);
                            s2 += s * s;
                        }
                    }
                    let strain = (2.0 * s2).sqrt();
                    let energy = Self::energy(strain, h);
                    let eps = YOSHIZAWA_CEPS * energy.powf(1.5) / h;
                    let e = Eddies::from_energy(energy, eps);
                    self.sigma2[m] = e.sigma * e.sigma;
                    self.time[m] = e.time_scale;
                }
            }
        }
    }

    /// The eddies at `x` (m) and the gradient of σ² there (m/s²), or `None` outside the grid.
    pub fn at(&self, x: &Vector3<f64>) -> Option<(Eddies<f64>, Vector3<f64>)> {
        let p = self.grid.cell_of(x)?;
        let [nx, ny, _] = self.grid.dims;
        let idx = |q: [usize; 3]| q[0] + nx * (q[1] + ny * q[2]);
        let m = idx(p);
        let mut grad = Vector3::zeros();
        for b in 0..3 {
            let (mut lo, mut hi) = (p, p);
            if p[b] > 0 {
                lo[b] -= 1;
            }
            if p[b] + 1 < self.grid.dims[b] {
                hi[b] += 1;
            }
            let span = (hi[b] - lo[b]) as f64 * self.grid.cell_size;
            if span > 0.0 {
                grad[b] = (self.sigma2[idx(hi)] - self.sigma2[idx(lo)]) / span;
            }
        }
        Some((
            Eddies {
                sigma: self.sigma2[m].sqrt(),
                time_scale: self.time[m],
            },
            grad,
        ))
    }

    /// Largest σ (m/s) over the grid.
    pub fn max_sigma(&self) -> f64 {
        self.sigma2.iter().fold(0.0f64, |a, &s| a.max(s)).sqrt()
    }
}

/// Thomson's (1987) well-mixed drift (m/s²) of a seen fluctuation `u` (m/s) in Gaussian
/// isotropic turbulence of variance `sigma2` (m²/s²) with gradient `grad` (m/s²):
/// `½ ∇σ² + u (u·∇σ²)/(2σ²)`; zero where σ² vanishes.
pub fn well_mixed_drift(u: &Vector3<f64>, sigma2: f64, grad: &Vector3<f64>) -> Vector3<f64> {
    if sigma2.is_nan() || sigma2 <= 1e-12 {
        return Vector3::zeros();
    }
    grad * 0.5 + u * (u.dot(grad) / (2.0 * sigma2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use waterfall_stable_fluids::{FluidConfig, StableFluids};

    fn grid(n: usize, h: f64) -> GridSpec {
        GridSpec::new([n, n, n], h, Vector3::zeros()).unwrap()
    }

    #[test]
    fn a_uniform_flow_has_no_eddies_and_a_shear_has_smagorinskys() {
        let g = grid(8, 0.5);
        let mut fluid = StableFluids::new(FluidConfig::new(g.clone())).unwrap();
        let mut sub = Subgrid::new(&g);
        // Uniform: no strain.
        fluid.edit_velocity(|[_, _, w]| w.iter_mut().for_each(|x| *x = 3.0));
        sub.update(fluid.velocity());
        let inside = Vector3::new(2.1, 2.1, 2.1);
        assert_eq!(sub.at(&inside).unwrap().0.sigma, 0.0);
        // Simple shear u = γ z: |S| = γ in the interior; k = (C_s² Δ γ / C_k)².
        let gamma = 2.0;
        fluid.edit_velocity(|[u, _, _]| {
            for k in 0..8 {
                for j in 0..8 {
                    for i in 0..9 {
                        u[i + 9 * (j + 8 * k)] = gamma * (k as f64 + 0.5) * 0.5;
                    }
                }
            }
        });
        sub.update(fluid.velocity());
        let (e, grad) = sub.at(&inside).unwrap();
        let k = Subgrid::energy(gamma, 0.5);
        assert!((e.sigma * e.sigma / (2.0 * k / 3.0) - 1.0).abs() < 1e-12);
        let eps = YOSHIZAWA_CEPS * k.powf(1.5) / 0.5;
        // ε = ν_t |S|² (production = dissipation) within C_ε C_s⁴/C_k³ − 1 = 5.4 %.
        let nu_t = (SMAGORINSKY * 0.5).powi(2) * gamma;
        let ratio = eps / (nu_t * gamma * gamma);
        let expected = YOSHIZAWA_CEPS * SMAGORINSKY.powi(4) / YOSHIZAWA_CK.powi(3);
        assert!(
            (ratio / expected - 1.0).abs() < 1e-12,
            "{ratio} vs {expected}"
        );
        assert!((ratio - 1.0).abs() < 0.06, "{ratio}");
        assert!(grad.norm() < 1e-12);
        assert!(sub.at(&Vector3::new(-1.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn the_well_mixed_drift_pushes_toward_stronger_eddies_and_vanishes_in_still_air() {
        let grad = Vector3::new(0.0, 0.0, 2.0);
        let d = well_mixed_drift(&Vector3::zeros(), 1.0, &grad);
        assert_eq!(d, Vector3::new(0.0, 0.0, 1.0));
        assert_eq!(
            well_mixed_drift(&Vector3::new(1.0, 0.0, 0.0), 0.0, &grad),
            Vector3::zeros()
        );
    }
}
