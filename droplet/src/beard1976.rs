//! Beard (1976): empirical terminal velocity of water drops in air, regimes 2 and 3.
//!
//! Not a drag law but a published fit of measured fall speeds (chiefly Gunn & Kinzer 1949),
//! used here as a reference for drops that flatten (D > 1 mm). Beard K.V. (1976) "Terminal
//! velocity and shape of cloud and precipitation drops aloft", J. Atmos. Sci. 33:851–864,
//! Table 1; Pruppacher & Klett, Eqs. 10-142 to 10-145.

use crate::air::{Air, Liquid};
use crate::error::DropletError;

const B: [f64; 7] = [
    -3.18657,
    0.992696,
    -1.53193e-3,
    -9.87059e-4,
    -5.78878e-4,
    8.55176e-5,
    -3.27815e-6,
];
const C: [f64; 6] = [
    -5.00015, 5.23778, -2.04914, 0.475294, -0.0542819, 0.00238449,
];

fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ci| acc * x + ci)
}

/// Terminal fall speed (m/s) of a water drop of diameter `d` (m), 19 µm ≤ d ≤ 7 mm, in `air`
/// under gravity `g` (m/s²), after Beard (1976).
///
/// Regime 2 (19 µm ≤ d < 1.07 mm): N_Da = 4 ρ_a (ρ_w − ρ_a) g d³ / (3 μ²), X = ln N_Da,
/// Re = C_sc exp(Σ b_i X^i), with the slip correction C_sc = 1 + 2.51 λ/d (mean free path
/// λ = 6.62·10⁻⁸ m scaled by (μ/1.818·10⁻⁵)(1.204/ρ_a)). Regime 3 (1.07 mm ≤ d ≤ 7 mm):
/// Bo = 4 (ρ_w − ρ_a) g d² / (3σ), N_P = σ³ ρ_a² / (μ⁴ (ρ_w − ρ_a) g),
/// X = ln(Bo N_P^(1/6)), Re = N_P^(1/6) exp(Σ c_i X^i). Then v = μ Re / (ρ_a d).
///
/// # Errors
/// [`DropletError::InvalidParameter`] for `d` outside 19 µm–7 mm, `g` not > 0, or air not
/// lighter than the liquid.
pub fn beard_1976_terminal_velocity(
    d: f64,
    air: &Air<f64>,
    liquid: &Liquid<f64>,
    g: f64,
) -> Result<f64, DropletError> {
    if !(19.0e-6..=7.0e-3).contains(&d) {
        return Err(DropletError::InvalidParameter {
            field: "diameter (m)",
            value: d,
            allowed: "19e-6 to 7e-3 (Beard 1976 regimes 2 and 3)".into(),
        });
    }
    crate::error::positive("gravity (m/s^2)", g)?;
    liquid.check_air("air density (kg/m^3)", air.density())?;
    let (rho_a, mu) = (air.density(), air.viscosity());
    let (rho_w, sigma) = (liquid.density(), liquid.surface_tension());
    let dr = rho_w - rho_a;
    let re = if d < 1.07e-3 {
        let nda = 4.0 * rho_a * dr * g * d.powi(3) / (3.0 * mu * mu);
        let lambda = 6.62e-8 * (mu / 1.818e-5) * (1.204 / rho_a);
        let csc = 1.0 + 2.51 * lambda / d;
        csc * poly(&B, nda.ln()).exp()
    } else {
        let bo = 4.0 * dr * g * d * d / (3.0 * sigma);
        let np = sigma.powi(3) * rho_a * rho_a / (mu.powi(4) * dr * g);
        let np6 = np.powf(1.0 / 6.0);
        np6 * poly(&C, (bo * np6).ln()).exp()
    };
    Ok(mu * re / (rho_a * d))
}
